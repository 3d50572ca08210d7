"""The decided-stop rule: a run may end before its duration once its state can no longer change.

``process.stop: decided`` (scene) asks the run driver to evaluate :func:`decide` at every chunk end on
the current positions, with the felt pair potential the dynamics used and the bonds and state criteria of
:mod:`.bonds` and :mod:`.state` (the same the analysis applies to the dump). The run stops when all of:

1. **the zone is coagulated by locked bonds alone**: at least ``StateCriteria.coagulated_fraction`` (0.5)
   of the zone's particles (at least ``min_particles``) hold a *locked* primary bond;
2. **the deposit cannot overturn it**: the deposit holds fewer than ``min_particles`` particles, or the
   same fraction of them holds a locked primary bond (the state falls back to the deposit's when the zone
   empties, :func:`.state.resolve_state`);
3. **no barrier protects the free particles**: the felt landscape of the zone's median parameters has no
   effective barrier (``Landscape.regime`` coagulated), so a free particle that meets another bonds too.

A primary bond is *locked* when its escape time (:mod:`epd.physics.escape`) exceeds ``margin`` (1000) times
the run's remaining time: tau = tau_D exp(dE/kT), dE the climb from the pair's energy at its gap (at
contact for an overlapping pair) to the well's exit (the barrier top where the landscape has an effective
barrier, else ``-bound_kT``, where the pair stops counting as bound), tau_D = (kT/F)^2 / D_rel with F the
largest attractive force of the felt potential between contact and the exit. Locked bonds do not break
within the run, so a population's primary fraction cannot fall below its locked fraction; with (3) free
particles only add bonds. What (1)-(3) do not exclude -- bound clusters depositing and leaving a zone of
free particles -- is what the validation (continued runs, docs/analysis.md) measures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import lammps_units as U
from ..constants import K_B
from ..errors import InputError
from ..pair_potential import ParticleState
from ..physics import escape
from .bonds import PRIMARY, BondClassifier, felt_potential
from .deposit import DepositSettings, find_deposit
from .dump import Frame, Interaction
from .state import StateCriteria, zone_mask

#: the values of ``process.stop``
STOP_RULES = ("duration", "decided")
#: the escape time of a locked bond exceeds this multiple of the run's remaining time
ESCAPE_MARGIN = 1000.0


@dataclass(frozen=True)
class Decision:
    """The rule's verdict at one step: ``decided``, a one-line ``reason`` and the ``evidence`` (numbers)."""

    decided: bool
    reason: str
    evidence: dict


def locked_particles(frame: Frame, classifier: BondClassifier, remaining_s: float, viscosity_Pa_s: float,
                     margin: float = ESCAPE_MARGIN):
    """(locked (N,) bool, shallowest locked depth in kT or None, smallest ln(tau/(margin x remaining)) or None).

    A particle is locked when it holds at least one primary bond whose escape time exceeds margin x remaining.
    """
    if not math.isfinite(remaining_s):
        raise InputError("remaining_s", remaining_s, "a finite time (s)")
    remaining_s = max(float(remaining_s), 0.0)
    bonds = classifier.classify(frame)
    it = classifier.interaction or frame.interaction
    locked = np.zeros(frame.n, dtype=bool)
    idx = np.nonzero(bonds.kind == PRIMARY)[0]
    if idx.size == 0:
        return locked, None, None
    kT = K_B * it.temperature_K
    a = frame.radii_m
    psi, kap = classifier.particle_parameters(frame)
    i, j = bonds.i[idx], bonds.j[idx]
    kij = 0.5 * (kap[i] + kap[j])
    # the climb's exit and steepest force per quantised parameter set (as the classifier's landscapes)
    q, lr = classifier.psi_quantum_V, np.log1p(classifier.rel_quantum)
    keys = np.column_stack([np.round(np.log(a[i]) / lr), np.round(np.log(a[j]) / lr), np.round(psi[i] / q),
                            np.round(psi[j] / q), np.round(np.log(kij) / lr)])
    uniq, inv = np.unique(keys, axis=0, return_inverse=True)
    inv = np.asarray(inv).ravel()
    cache = classifier.__dict__.setdefault("_escape_exits", {})
    exits = np.empty((uniq.shape[0], 2))
    for u, row in enumerate(uniq):
        key = (tuple(row), it)
        if key not in cache:
            cache[key] = _climb(classifier, it, float(np.exp(row[0] * lr)), float(np.exp(row[1] * lr)),
                                row[2] * q, row[3] * q, float(np.exp(row[4] * lr)))
        exits[u] = cache[key]
    exit_kT, f_max = exits[inv, 0], exits[inv, 1]
    pot = felt_potential(it, ParticleState(a[i], psi[i], kij), ParticleState(a[j], psi[j], kij))
    e_gap = pot.energy(np.maximum(bonds.h_m[idx], 0.0)) / kT  # an overlapping pair: its energy at contact
    depth = np.maximum(exit_kT - e_gap, 0.0)
    d_rel = escape.relative_diffusion_m2_s(a[i], a[j], frame_viscosity(viscosity_Pa_s), it.temperature_K)
    ln_tau = escape.log_escape_time(depth, escape.ramp_diffusion_time_s(f_max, it.temperature_K, d_rel))
    ln_need = math.log(margin * remaining_s) if remaining_s > 0 else -math.inf
    ok = ln_tau >= ln_need
    locked[i[ok]] = True
    locked[j[ok]] = True
    shallow = float(np.min(depth[ok])) if ok.any() else None
    slack = float(np.min(ln_tau[ok] - ln_need)) if ok.any() and remaining_s > 0 else None
    return locked, shallow, slack


def _climb(classifier: BondClassifier, it: Interaction, a1, a2, psi1, psi2, kappa) -> tuple[float, float]:
    """(exit energy in kT, largest attractive force in N between contact and the exit) of one parameter set."""
    kT = K_B * it.temperature_K
    pot = felt_potential(it, ParticleState(a1, psi1, kappa), ParticleState(a2, psi2, kappa))
    ls = classifier.landscape(a1, a2, psi1, psi2, kappa, it)
    if ls.effective_barrier:
        exit_kT, h_exit = float(ls.barrier_kT), float(ls.barrier_h_m)
    else:
        exit_kT = -classifier.bound_kT
        grid = np.geomspace(it.h_min_m * 1e-3, pot.h_cut_m or 2e-6, 2000)
        above = np.nonzero(pot.energy(grid) / kT >= exit_kT)[0]
        h_exit = float(grid[above[0]]) if above.size else float(grid[-1])
    hs = np.concatenate([[0.0], np.geomspace(it.h_min_m * 1e-3, max(h_exit, it.h_min_m), 400)])
    return exit_kT, max(float(np.max(-pot.force(hs))), 1e-30)


def frame_viscosity(v) -> float:
    if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
        raise InputError("suspension.viscosity_Pa_s", v, "a viscosity > 0 Pa s")
    return float(v)


def decide(frame: Frame, remaining_s: float, viscosity_Pa_s: float, classifier: BondClassifier | None = None,
           criteria: StateCriteria | None = None, settings: DepositSettings | None = None,
           margin: float = ESCAPE_MARGIN) -> Decision:
    """Whether the state of ``frame`` is final for the ``remaining_s`` left of its run (module docstring)."""
    classifier = classifier or BondClassifier()
    criteria = criteria or StateCriteria()
    settings = settings or DepositSettings(gap_factor=classifier.contact_gap_factor)
    it = classifier.interaction or frame.interaction
    if not it.known:
        return Decision(False, "interaction unknown", {})
    zone = zone_mask(frame, settings)
    dep = find_deposit(frame, settings).mask
    locked, shallow, slack = locked_particles(frame, classifier, remaining_s, viscosity_Pa_s, margin)
    nz, nd = int(zone.sum()), int(dep.sum())
    fz = float(locked[zone].mean()) if nz else float("nan")
    fd = float(locked[dep].mean()) if nd else float("nan")
    regime = classifier.regime(frame, zone) if nz else None
    thr, nmin = criteria.coagulated_fraction, criteria.min_particles
    ev = {"n_zone": nz, "zone_locked_fraction": fz, "n_deposit": nd, "deposit_locked_fraction": fd,
          "zone_regime": regime, "threshold": thr, "escape_margin": margin, "remaining_s": remaining_s,
          "shallowest_locked_depth_kT": shallow,
          "log10_escape_over_margin_remaining": None if slack is None else slack / math.log(10.0)}
    if nz < nmin:
        return Decision(False, f"zone holds {nz} < {nmin} particles", ev)
    if not fz >= thr:
        return Decision(False, f"zone locked fraction {fz:.3g} < {thr:g}", ev)
    if nd >= nmin and not fd >= thr:
        return Decision(False, f"deposit locked fraction {fd:.3g} < {thr:g}", ev)
    if regime != "coagulated":
        return Decision(False, f"zone landscape {regime} (a barrier protects free particles)", ev)
    dep_txt = (f"deposit {fd:.3g} of {nd}" if nd >= nmin else f"deposit of {nd} < {nmin} particles")
    reason = (f"zone coagulated by locked bonds: {fz:.3g} of {nz} zone particles hold a primary bond whose escape "
              f"time exceeds {margin:g} x the remaining {remaining_s:.4g} s ({dep_txt}); zone landscape without "
              "barrier")
    return Decision(True, reason, ev)


def frame_from_state(state: dict, box_lo, box_hi, periodic, *, dimension: int, interaction: dict,
                     has_cathode: bool, step: int, dt_s: float) -> Frame:
    """The frame of a running LAMMPS instance: ``state`` holds tag-sorted ``id``, ``x`` (N, 3), ``radius``
    and ``type`` in LAMMPS units (epd.run.driver.Driver.gathered_state), the box (3,) in LAMMPS units."""
    d = int(dimension)
    lo = np.asarray(U.length_from_lammps(np.asarray(box_lo, float)))[:d]
    hi = np.asarray(U.length_from_lammps(np.asarray(box_hi, float)))[:d]
    return Frame(positions_m=np.asarray(U.length_from_lammps(np.asarray(state["x"], float)))[:, :d],
                 radii_m=np.asarray(U.length_from_lammps(np.asarray(state["radius"], float))),
                 box_lo_m=lo, box_hi_m=hi, periodic=np.asarray(periodic, bool)[:d], step=int(step),
                 time_s=step * dt_s, ids=np.asarray(state["id"]),
                 types=np.asarray(state["type"]).astype(np.int64).astype(str) if "type" in state else None,
                 cathode_y_m=float(lo[1]), has_cathode=has_cathode,
                 interaction=Interaction.from_mapping(interaction, "run.json"))


class DecidedStop:
    """The rule as the run driver applies it: built from a deck (None unless ``process.stop: decided``)."""

    def __init__(self, deck):
        scene = deck.scene
        data = scene.to_dict()
        self.duration_s = float(deck.n_steps) * float(deck.dt_s)
        self.dt_s = float(deck.dt_s)
        self.viscosity_Pa_s = float(data["suspension"]["viscosity_Pa_s"])
        self.interaction = dict(deck.interaction)
        self.dimension = int(data["domain"]["dimension"])
        self.has_cathode = "electrode" in scene.effect_names
        self.classifier = BondClassifier()  # one per run: its landscapes are cached across chunk ends

    @classmethod
    def from_deck(cls, deck) -> DecidedStop | None:
        rule = (deck.scene.to_dict().get("process") or {}).get("stop", "duration")
        if rule == "duration" or not deck.interaction:
            return None
        return cls(deck)

    def check(self, state: dict, box, step: int) -> Decision:
        """The rule at ``step`` on the gathered ``state`` and ``box`` = (lo, hi, periodic) in LAMMPS units."""
        lo, hi, periodic = box
        frame = frame_from_state(state, lo, hi, periodic, dimension=self.dimension, interaction=self.interaction,
                                 has_cathode=self.has_cathode, step=step, dt_s=self.dt_s)
        return decide(frame, max(self.duration_s - step * self.dt_s, 0.0), self.viscosity_Pa_s, self.classifier)


__all__ = ["Decision", "DecidedStop", "ESCAPE_MARGIN", "STOP_RULES", "decide", "frame_from_state",
           "locked_particles"]
