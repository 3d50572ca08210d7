"""``epd deck SCENE -o DIR``: write the LAMMPS deck (in.lammps), its data file and tables.

DIR must be missing or empty; ``--overwrite`` replaces a deck written there before (its files only).
A run folder (with run.json) is never written into: its deck is what ``epd run --resume`` continues.
"""

from __future__ import annotations

from pathlib import Path


def register(subparsers) -> None:
    p = subparsers.add_parser("deck", help="write the LAMMPS deck of a scene (in.lammps, particles.data, tables)",
                              description=__doc__.splitlines()[0])
    p.add_argument("scene", help="scene YAML file or the name of a shipped scene (e.g. default)")
    p.add_argument("-o", "--output", required=True, help="folder to write into (created; must be empty)")
    p.add_argument("--overwrite", action="store_true", help="replace the deck files of a previous `epd deck`")
    p.set_defaults(func=main)


def main(args) -> int:
    from .. import contract as c
    from ..deck import build_deck
    from ..errors import UserError, short
    from ..run.folder import RunFolder
    from ..scene import load_scene

    deck = build_deck(load_scene(args.scene))
    folder = RunFolder(Path(args.output), option="-o")
    where = short(str(folder.path))
    folder.create()
    folder.lock()  # a run in progress holds it
    try:
        entries = {p.name for p in folder.entries()}
        if c.RUN_JSON in entries:
            raise UserError(f"-o {where}: is a run folder (it has {c.RUN_JSON}); its deck is what `epd run --resume` "
                            "continues: write the deck into another folder")
        ours = {c.DECK_FILE, c.DATA_FILE, c.TABLE_FILE, c.TABLE_FILE_FAR, c.WALL_TABLE_FILE, c.WALL_TABLE_FILE_FAR,
                *deck.files}
        if entries and not args.overwrite:
            raise UserError(f"-o {where}: is not empty ({len(entries)} entries); pass --overwrite to replace a deck "
                            "written there before, or choose another folder")
        if args.overwrite and entries - ours:
            raise UserError(f"-o {where}: --overwrite replaces only deck files, and this folder holds others "
                            f"({short(', '.join(sorted(entries - ours)))}); choose another folder")
        for stale in entries - {c.DECK_FILE, *deck.files}:  # deck files the new deck does not have
            (folder.path / stale).unlink()
    except BaseException:
        folder.abandon()  # refused: no lock file left in a folder this command did not write
        raise
    try:
        path = deck.write(folder.path)
    finally:
        folder.unlock()
    lim = f", limit {deck.dt_limit_s:.3g} s" if deck.dt_limit_s != float("inf") else ""
    print(f"{path}: scene {deck.scene.name}, {deck.n_steps} steps of {deck.dt_s:.3g} s{lim}; "
          f"files: {', '.join(sorted(deck.files))}")
    return 0
