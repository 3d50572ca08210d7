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


def setup_lammps(deck, folder, monkeypatch):
    """Write the deck into folder, run its setup in a new LAMMPS with cwd = folder for the rest of the test
    (LAMMPS opens the dump file at the first run); a no-op callback if the deck has one."""
    deck.write(folder)
    monkeypatch.chdir(folder)
    lmp = new_lammps()
    lmp.command(ARM_CALLBACK)  # as epd run: arms the deck's guarded fix external
    lmp.commands_string(deck.setup)
    if deck.callback is not None:
        def noop(_lmp, _step, _nlocal, _tag, _x, f):
            f[:] = 0.0
        lmp.set_fix_external_callback(deck.callback.fix_id, noop)
    return lmp
