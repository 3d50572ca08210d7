"""``epd deck SCENE -o DIR``: write the LAMMPS deck (in.lammps), its data file and tables."""

from __future__ import annotations

from pathlib import Path


def register(subparsers) -> None:
    p = subparsers.add_parser("deck", help="write the LAMMPS deck of a scene (in.lammps, particles.data, tables)",
                              description=__doc__)
    p.add_argument("scene", help="scene YAML file or the name of a shipped scene (e.g. default)")
    p.add_argument("-o", "--output", required=True, help="folder to write into (created)")
    p.set_defaults(func=main)


def main(args) -> int:
    from ..deck import build_deck  # noqa: PLC0415 - keep `epd --help` fast
    from ..scene import load_scene  # noqa: PLC0415

    deck = build_deck(load_scene(args.scene))
    path = deck.write(Path(args.output))
    lim = f", limit {deck.dt_limit_s:.3g} s" if deck.dt_limit_s != float("inf") else ""
    print(f"{path}: scene {deck.scene.name}, {deck.n_steps} steps of {deck.dt_s:.3g} s{lim}; "
          f"files: {', '.join(sorted(deck.files))}")
    return 0
