"""State bins: the pH range a run can reach, in equal bins, merged where the felt potentials agree.

A bin carries (pH centre, zeta(centre), kappa at that pH along the model's own history); one atom type per
(bin, size class), one pair table per type pair. Neighbouring bins whose particles feel (nearly) the same
potential cost tables without changing the physics, so after the K = ``numerics.state_bins`` equal bins are
made, runs of neighbouring bins are merged into one bin (edges: the outer edges of the run; state: the
state at the merged centre) as long as, for every pair of original bins (i, j) and every pair of size
classes, the felt potential of the merged states differs from that of the original states by at most
``numerics.state_merge_tolerance_kT`` at every gap 0 <= h < h_cut (``epd.pair_potential.Potential.energy``:
the potential as LAMMPS applies it, cut at the table cutoff), and, with electrode tables, the felt
sphere-plate potential of every original bin likewise. A bin that merges with none is kept as it was, so
the physics is unchanged where no merge happens. When the whole range merges, K = 1.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..pair_potential import Medium, ParticleState, WallState, pair_potential, wall_potential


@dataclass(frozen=True)
class StateBin:
    index: int  # 0-based
    ph_lo: float
    ph_hi: float
    ph: float
    zeta_V: float
    kappa_per_m: float


@dataclass(frozen=True)
class MergeReport:
    """What the merge did: bins requested and used, the tolerance and the largest felt difference it allowed."""

    requested: int
    used: int
    tolerance_kT: float
    max_felt_difference_kT: float
    groups: tuple[tuple[int, ...], ...]  # original (equal) bins of each used bin

    def to_dict(self) -> dict:
        return {"requested": self.requested, "used": self.used, "merge_tolerance_kT": self.tolerance_kT,
                "max_felt_difference_kT": self.max_felt_difference_kT, "groups": [list(g) for g in self.groups]}

    def summary(self) -> str:
        if self.requested == self.used:
            return (f"state bins: {self.used} (none merged: neighbouring bins' felt potentials differ by more than "
                    f"numerics.state_merge_tolerance_kT = {self.tolerance_kT:g} kT)")
        return (f"state bins: {self.requested} equal bins merged into {self.used} where their felt potentials differ "
                f"by <= numerics.state_merge_tolerance_kT = {self.tolerance_kT:g} kT (largest difference "
                f"{self.max_felt_difference_kT:.3g} kT)")


def _gaps(h_min_m: float, h_cut_m: float) -> np.ndarray:
    """Gaps (m) at which felt potentials are compared: the held region below h_min and a log grid to the cutoff."""
    return np.concatenate([np.linspace(0.0, h_min_m, 8, endpoint=False), np.geomspace(h_min_m, h_cut_m, 400)])


def _col(values) -> np.ndarray:
    return np.asarray(values, dtype=float)[:, None]


def _pair_rows(orig: Sequence[StateBin], rep: Sequence[StateBin], rows: Sequence[int], radii: Sequence[float],
               effects, medium: Medium, h_cut_m: float) -> np.ndarray:
    """max_h |V_felt(rep_i, rep_j) - V_felt(orig_i, orig_j)| / kT for i in rows, every j, every pair of classes."""
    k = len(orig)
    i_idx = np.repeat(np.asarray(rows, dtype=int), k)
    j_idx = np.tile(np.arange(k), len(rows))
    h = _gaps(medium.h_min_m, h_cut_m)
    out = np.zeros(len(i_idx))
    zo, ko = np.array([b.zeta_V for b in orig]), np.array([b.kappa_per_m for b in orig])
    zr, kr = np.array([b.zeta_V for b in rep]), np.array([b.kappa_per_m for b in rep])
    for a1 in radii:
        for a2 in radii:
            v_o = pair_potential(effects, ParticleState(a1, _col(zo[i_idx]), _col(ko[i_idx])),
                                 ParticleState(a2, _col(zo[j_idx]), _col(ko[j_idx])), medium, h_cut_m).energy(h)
            v_r = pair_potential(effects, ParticleState(a1, _col(zr[i_idx]), _col(kr[i_idx])),
                                 ParticleState(a2, _col(zr[j_idx]), _col(kr[j_idx])), medium, h_cut_m).energy(h)
            out = np.maximum(out, np.max(np.abs(np.broadcast_to(v_r - v_o, (len(i_idx), h.size))), axis=1))
    return out.reshape(len(rows), k) / medium.kT


def _wall_rows(orig, rep, rows, radii, effects, medium: Medium, wall: WallState, h_cut_m: float) -> np.ndarray:
    """max_h |V_wall(rep_i) - V_wall(orig_i)| / kT for i in rows, every size class."""
    rows = np.asarray(rows, dtype=int)
    h = _gaps(medium.h_min_m, h_cut_m)
    out = np.zeros(len(rows))
    for a in radii:
        def felt(bins, a=a):
            s = ParticleState(a, _col([bins[i].zeta_V for i in rows]), _col([bins[i].kappa_per_m for i in rows]))
            return wall_potential(effects, s, wall, medium, h_cut_m).energy(h)

        out = np.maximum(out, np.max(np.abs(np.broadcast_to(felt(rep) - felt(orig), (len(rows), h.size))), axis=1))
    return out / medium.kT


def merge_state_bins(bins: Sequence[StateBin], make_bin: Callable[[float, float], StateBin], radii: Sequence[float],
                     effects, medium: Medium, tolerance_kT: float, h_cut_m: float | None,
                     wall: WallState | None = None, wall_h_cut_m: float | None = None,
                     ) -> tuple[list[StateBin], MergeReport]:
    """Merge runs of neighbouring bins while every felt potential stays within ``tolerance_kT`` (module docstring).

    ``make_bin(ph_lo, ph_hi)``: the bin spanning that range (state at its centre). ``effects``: the effects with
    pair terms; ``h_cut_m``: the table cutoff of the unmerged bins (None: no pair tables). Greedy from the lowest
    pH: a run grows while the largest difference over all pairs (with the runs made so far) stays in tolerance.
    """
    k = len(bins)
    if k < 2 or tolerance_kT <= 0:
        return list(bins), MergeReport(k, k, tolerance_kT, 0.0, tuple((i,) for i in range(k)))
    pair_err = np.zeros((k, k))
    wall_err = np.zeros(k)
    rep = list(bins)
    groups: list[list[int]] = []
    cur = [0]
    for b in range(1, k):
        trial_group = cur + [b]
        merged = make_bin(bins[trial_group[0]].ph_lo, bins[trial_group[-1]].ph_hi)
        trial = list(rep)
        for i in trial_group:
            trial[i] = merged
        p2, w2 = pair_err.copy(), wall_err.copy()
        if effects and h_cut_m is not None:
            rows = _pair_rows(bins, trial, trial_group, radii, effects, medium, h_cut_m)
            p2[trial_group, :] = rows
            p2[:, trial_group] = rows.T
        if effects and wall is not None and wall_h_cut_m is not None:
            w2[trial_group] = _wall_rows(bins, trial, trial_group, radii, effects, medium, wall, wall_h_cut_m)
        if max(float(p2.max()), float(w2.max())) <= tolerance_kT:
            rep, pair_err, wall_err, cur = trial, p2, w2, trial_group
        else:
            groups.append(cur)
            cur = [b]
    groups.append(cur)
    out = []
    for n, g in enumerate(groups):
        src = bins[g[0]] if len(g) == 1 else rep[g[0]]
        out.append(StateBin(n, src.ph_lo if len(g) == 1 else bins[g[0]].ph_lo,
                            src.ph_hi if len(g) == 1 else bins[g[-1]].ph_hi, src.ph, src.zeta_V, src.kappa_per_m))
    worst = max(float(pair_err.max()), float(wall_err.max()))
    return out, MergeReport(k, len(out), tolerance_kT, worst, tuple(tuple(g) for g in groups))
