"""The committed decks of the shipped scenes equal what the generator writes today.

Regenerate with ``.venv/bin/python -m epd.deck`` after changing a scene or the generator.
"""

import json

import pytest

from epd.deck import shipped_files
from epd.scene import shipped_scenes


@pytest.mark.parametrize("name", shipped_scenes())
def test_shipped_deck_in_sync(repo_root, name):
    for rel, text in shipped_files(name).items():
        p = repo_root / rel
        assert p.is_file(), f"{rel} missing: run python -m epd.deck"
        if rel.endswith(".tables.json"):  # compare parameters and checksums
            assert json.loads(p.read_text()) == json.loads(text), f"{rel} out of date: run python -m epd.deck"
        else:
            assert p.read_text() == text, f"{rel} out of date: run python -m epd.deck"
    assert (repo_root / "lammps_inputs" / name / "in.lammps").is_file()
