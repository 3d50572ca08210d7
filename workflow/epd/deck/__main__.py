"""``python -m epd.deck``: regenerate the shipped decks into the repository."""

from pathlib import Path

from .shipped import write_shipped

if __name__ == "__main__":  # pragma: no cover
    for p in write_shipped(Path(__file__).resolve().parents[3]):
        print(p)
