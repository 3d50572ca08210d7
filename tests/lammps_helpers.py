"""Shared helpers of the deck tests: build a deck from a (modified) shipped scene and set it up in LAMMPS."""

from __future__ import annotations

import copy

import yaml

from epd.contract import ARM_CALLBACK
from epd.deck import build_deck
from epd.lammps_runtime import new_lammps
from epd.scene import SCENES_DIR, scene_from_dict


def scene_dict(name: str) -> dict:
    return yaml.safe_load((SCENES_DIR / f"{name}.yaml").read_text())


def deck_from(name: str, **changes):
    """Deck of shipped scene ``name`` with top-level sections updated (dicts merged one level deep)."""
    d = scene_dict(name)
    for k, v in changes.items():
        if isinstance(v, dict) and isinstance(d.get(k), dict):
            d[k] = {**d[k], **copy.deepcopy(v)}
        else:
            d[k] = copy.deepcopy(v)
    return build_deck(scene_from_dict(d, base_dir=SCENES_DIR))


def setup_lammps(deck, folder, monkeypatch, log=None):
    """Write the deck into folder, run its setup in a new LAMMPS with cwd = folder for the rest of the test
    (LAMMPS opens the dump file at the first run); a no-op callback if the deck has one. ``log``: its log file."""
    deck.write(folder)
    monkeypatch.chdir(folder)
    lmp = new_lammps(log=log)
    lmp.command(ARM_CALLBACK)  # as epd run: arms the deck's guarded fix external
    lmp.commands_string(deck.setup)
    if deck.callback is not None:
        def noop(_lmp, _step, _nlocal, _tag, _x, f):
            f[:] = 0.0
        lmp.set_fix_external_callback(deck.callback.fix_id, noop)
    return lmp


def setup_commands(deck, folder, periodic: bool = False) -> str:
    """The deck's setup with its files read from ``folder`` and without its dump; with ``periodic`` also in a
    fully periodic box without the domain walls (pairs and clusters away from any boundary)."""
    out = []
    for line in deck.setup.splitlines():
        if line.startswith("dump") or (periodic and line.startswith("fix domain_walls")):
            continue
        if periodic and line.startswith("boundary"):
            line = "boundary p p p"
        if line.startswith("read_data"):
            line = line.replace("read_data particles.data", f"read_data {folder}/particles.data", 1)
        for name in deck.files:
            line = line.replace(f" {name} ", f" {folder}/{name} ")
        out.append(line)
    return "\n".join(out)
