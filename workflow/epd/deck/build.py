"""The Deck (what the run driver gets) and build_deck."""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from ..contract import CALLBACK_FIX, DATA_FILE, DECK_FILE
from ..scene import Scene
from .model import Model, build_model
from .pair_tables import _table_files
from .placement import _data_file
from .render import _banner, _render, pair_reads_charge
from .wall_tables import _wall_table_files


@dataclass(frozen=True)
class CallbackSpec:
    """The Python part of the time loop: ``fix <fix_id> external pf/callback <every> 1`` and its handlers.

    ``ghost_charge``: a pair style reads ``q``, so the dispatcher copies changed charges to ghosts too.
    """

    fix_id: str
    every: int
    handlers: tuple[Callable, ...]
    ghost_charge: bool = True


@dataclass(frozen=True)
class Deck:
    """A generated deck. ``setup`` is every command before the first ``run``; see docs/deck_run_interface.md."""

    scene: Scene
    setup: str
    files: Mapping[str, str]
    n_steps: int
    dt_s: float
    dump_every: int
    restart_every: int
    thermo_every: int
    callback: CallbackSpec | None
    seed: int = 0
    dt_limit_s: float = math.inf
    dt_limits: Mapping[str, float] = field(default_factory=dict)
    interaction: Mapping[str, float] = field(default_factory=dict)
    table_report: Mapping[str, object] = field(default_factory=dict)
    warnings: tuple = ()  # one-line warnings (also in the deck header and run.json)
    wall_report: Mapping[str, object] = field(default_factory=dict)  # electrode sphere-plate tables
    model_choices: Mapping[str, object] = field(default_factory=dict)  # what the effects resolved (run.json)
    _model: Model | None = field(default=None, repr=False, compare=False)

    def text(self) -> str:
        """in.lammps: setup + the run section."""
        return self.setup + _banner("run") + "\n".join(
            ["# the run driver (epd run) runs the same steps in chunks, writing restart/restart.<step>.bin",
             "run ${n_steps}", ""])

    @property
    def sha256(self) -> str:
        """SHA-256 of the deck as LAMMPS runs it: its text and files without comments (epd.content.deck_sha256)."""
        from ..content import deck_sha256

        return deck_sha256(self.text(), self.files)

    def resume_setup(self, restart_file: str) -> str:
        """Commands that continue from ``restart_file`` (read_restart + everything a restart does not store)."""
        m = re.search(r"(\d+)", Path(restart_file).name)
        if self._model is None:
            raise ValueError("a Deck built without its model cannot resume")
        return _render(self._model, resume=restart_file, resume_step=int(m.group(1)) if m else 1)[0]

    def write(self, folder) -> Path:
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        for name, text in self.files.items():
            (folder / name).write_text(text)
        p = folder / DECK_FILE
        p.write_text(self.text())
        return p


def build_deck(scene: Scene) -> Deck:
    """Validate the physics of ``scene`` (time step, tables, placement) and generate its deck."""
    model = build_model(scene)
    setup, ctx = _render(model)
    handlers = [h for e in model.effects if (h := e.callback(ctx)) is not None]
    cb = CallbackSpec(CALLBACK_FIX, model.data["numerics"]["callback_interval"], tuple(handlers),
                      ghost_charge=pair_reads_charge(setup)) if handlers else None
    files = {DATA_FILE: _data_file(model), **_table_files(model), **_wall_table_files(model)}
    bb = model.bins[model.bulk_bin]
    d = model.data
    inter = {"radius_m": model.classes[0].radius_m, "hamaker_J": d["particles"]["hamaker_J"],
             "eps_r": d["suspension"]["eps_r"], "temperature_K": d["suspension"]["temperature_K"],
             "h_min_m": d["numerics"]["h_min_nm"] * 1e-9, "zeta_V": bb.zeta_V, "kappa_per_m": model.bulk_kappa,
             # what the analysis needs to judge bonds with the potential the dynamics felt (epd.pair_potential)
             "pair_effects": {e.name: dict(e.params) for e in model.pair_effects},
             "cutoff_h_m": model.pair_cutoff.h_used_m if model.pair_cutoff else None,
             "state_bins": [[b.zeta_V, b.kappa_per_m] for b in model.bins], "n_size_classes": len(model.classes)}
    return Deck(scene=scene, setup=setup, files=files, n_steps=model.n_steps, dt_s=model.dt_s,
                dump_every=model.every["dump"], restart_every=model.every["restart"],
                thermo_every=model.every["thermo"], callback=cb, seed=d["numerics"]["seed"],
                dt_limit_s=min(model.dt_limits.values()) if model.dt_limits else math.inf,
                dt_limits=dict(model.dt_limits), interaction=inter, table_report=dict(model.table_report),
                warnings=tuple(model.warnings), wall_report=dict(model.wall_report),
                model_choices=dict(model.model_choices), _model=model)
