"""Classification of particle pairs by the well of the potential the dynamics felt (:mod:`epd.pair_potential`).

The potential is the one LAMMPS applied: the sum of the run's pair effects' terms (run.json
``interaction.pair_effects``), cut at the run's table cutoff (``interaction.cutoff_h_m``) and
integrated inward from it, the force held below h_min. For a dump without those keys (a foreign
dump, or one from before the cutoff rule) van_der_waals + double_layer, not cut, are used, and
:func:`potential_description` (also in the analysis JSON, ``interaction.potential``) says so.

For every pair with surface gap h <= ``search_gap_m`` (default half the mean radius) the felt
energy V(h) is evaluated with each particle's own state: psi (zeta) and kappa of its state bin
(its atom type, when run.json lists the bins: the state the tables used), else the per-atom
columns ``d_zeta_V``/``d_kappa_per_m``, else the bulk ``interaction`` values (the double layer
uses the mean kappa of the two particles). The
pair's felt landscape (``felt_landscape``) gives the barrier. A pair is *bound* when
V(h) <= -``bound_kT`` (default 1 kT), and then

- **primary** (coagulated contact) if the landscape has an effective barrier
  (>= ``pair_potential.BARRIER_MIN_KT`` = 10 kT) and h <= its position, or if it has none and the
  pair is in contact (h <= ``contact_gap_factor`` x (a_i + a_j)/2, as for the deposit);
- **secondary** (flocculated) if the barrier is effective, h is beyond it and the secondary well
  is a flocculating one (at least ``pair_potential.SECONDARY_MIN_KT`` = 3 kT deep: a shallower well holds
  pairs only transiently, so they count as unbound);
- **none** otherwise (also every unbound pair).

Landscapes are computed once per distinct parameter set, with psi rounded to
``psi_quantum_V`` (0.5 mV), kappa and the radii to ``rel_quantum`` (1 %) on a log scale, and
cached across frames; the energies themselves use the unrounded values.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..constants import K_B
from ..errors import InputError
from ..pair_potential import Medium, ParticleState, felt_landscape, pair_potential
from .dump import Frame, Interaction
from .neighbors import pairs_within_gap

#: the pair effects assumed when a dump's run.json does not name them
DEFAULT_PAIR_EFFECTS = (("van_der_waals", ()), ("double_layer", ()))

NONE, SECONDARY, PRIMARY = 0, 1, 2
KIND_NAMES = {NONE: "none", SECONDARY: "secondary", PRIMARY: "primary"}


@dataclass
class Bonds:
    """Classified pairs (i < j) of one frame: gap h (m), energy (kT), kind (0 none, 1 secondary, 2 primary)."""

    n: int
    i: np.ndarray
    j: np.ndarray
    h_m: np.ndarray
    energy_kT: np.ndarray
    kind: np.ndarray

    def of_kind(self, *kinds) -> np.ndarray:
        return np.isin(self.kind, kinds)

    def particle_kind(self) -> np.ndarray:
        """Strongest bond of each particle (N,): 2 if any primary bond, else 1 if any secondary, else 0."""
        out = np.zeros(self.n, dtype=np.int8)
        np.maximum.at(out, self.i, self.kind)
        np.maximum.at(out, self.j, self.kind)
        return out

    def counts(self) -> dict:
        return {KIND_NAMES[k]: int(np.sum(self.kind == k)) for k in (PRIMARY, SECONDARY, NONE)}


def pair_effects(interaction: Interaction) -> list:
    """The effect objects whose pair terms make the potential (epd.effects), from ``interaction.pair_effects``."""
    from ..effects import make_effect

    spec = interaction.pair_effects if interaction.pair_effects is not None else DEFAULT_PAIR_EFFECTS
    return [make_effect(name, dict(params)) for name, params in spec]


def medium(interaction: Interaction) -> Medium:
    return Medium(interaction.hamaker_J, interaction.eps_r, interaction.temperature_K, interaction.h_min_m)


def felt_potential(interaction: Interaction, s1: ParticleState, s2: ParticleState):
    """The pair potential the dynamics felt (epd.pair_potential.Potential); states may hold arrays."""
    return pair_potential(pair_effects(interaction), s1, s2, medium(interaction), interaction.cutoff_h_m)


def potential_description(interaction: Interaction) -> str:
    """Which potential the bond classes use, in words."""
    known = interaction.pair_effects is not None
    names = " + ".join(n for n, _ in (interaction.pair_effects if known else DEFAULT_PAIR_EFFECTS)) or "none"
    cut = (f"cut at the run's table cutoff h = {interaction.cutoff_h_m * 1e9:.4g} nm (as LAMMPS applied it)"
           if interaction.cutoff_h_m is not None else "not cut (no table cutoff known: the ideal formula)")
    src = "the run's pair effects" if known else f"assumed pair effects (interaction from {interaction.source})"
    return f"{names} ({src}), force held below h_min = {interaction.h_min_m * 1e9:.4g} nm, {cut}"


class BondClassifier:
    """Classifies pairs by DLVO well (see the module docstring). Settings are checked here."""

    def __init__(self, interaction: Interaction | None = None, bound_kT: float = 1.0,
                 search_gap_m: float | None = None, contact_gap_factor: float = 0.25,
                 psi_quantum_V: float = 0.5e-3, rel_quantum: float = 0.01,
                 zeta_column: str = "d_zeta_V", kappa_column: str = "d_kappa_per_m"):
        if not (np.isfinite(bound_kT) and bound_kT >= 0):
            raise InputError("bound_kT", bound_kT, "a finite energy >= 0 (in kT)")
        if search_gap_m is not None and not (np.isfinite(search_gap_m) and search_gap_m > 0):
            raise InputError("search_gap_m", search_gap_m, "None or a length > 0 m")
        if not (np.isfinite(contact_gap_factor) and contact_gap_factor >= 0):
            raise InputError("contact_gap_factor", contact_gap_factor, "a finite number >= 0")
        if not psi_quantum_V > 0 or not rel_quantum > 0:
            raise InputError("quantum", (psi_quantum_V, rel_quantum), "both > 0")
        self.interaction = interaction
        self.bound_kT = float(bound_kT)
        self.search_gap_m = search_gap_m
        self.contact_gap_factor = float(contact_gap_factor)
        self.psi_quantum_V = float(psi_quantum_V)
        self.rel_quantum = float(rel_quantum)
        self.zeta_column, self.kappa_column = zeta_column, kappa_column
        self._landscapes: dict = {}

    def __repr__(self) -> str:
        return (f"BondClassifier(bound_kT={self.bound_kT}, search_gap_m={self.search_gap_m}, "
                f"contact_gap_factor={self.contact_gap_factor})")

    def _inter(self, frame: Frame) -> Interaction:
        return self.interaction or frame.interaction

    def particle_parameters(self, frame: Frame):
        """psi (V) and kappa (1/m) per particle (N,): the state bin of its atom type when the run.json lists the
        bins (the state the pair tables used), else the per-atom columns, else the bulk values."""
        it = self._inter(frame)
        if it.state_bins is not None and frame.types is not None:
            b = (np.asarray(frame.types).astype(int) - 1) // max(it.n_size_classes, 1)
            if b.size and (b.min() < 0 or b.max() >= len(it.state_bins)):
                raise InputError("type", f"{b.min() + 1}..{b.max() + 1} (state bins)",
                                 f"atom types of the run's {len(it.state_bins)} state bins x {it.n_size_classes} "
                                 "size classes")
            sb = np.asarray(it.state_bins, dtype=float)
            return sb[b, 0], sb[b, 1]
        z = frame.column(self.zeta_column)
        k = frame.column(self.kappa_column)
        psi = np.full(frame.n, it.zeta_V) if z is None else np.asarray(z, dtype=float)
        kappa = np.full(frame.n, it.kappa_per_m) if k is None else np.asarray(k, dtype=float)
        return psi, kappa

    def landscape(self, a1, a2, psi1, psi2, kappa, interaction: Interaction):
        """The (cached) felt landscape of a quantised parameter set."""
        q = self.psi_quantum_V
        lr = np.log1p(self.rel_quantum)
        if a2 < a1:
            a1, a2, psi1, psi2 = a2, a1, psi2, psi1
        key = (round(np.log(a1) / lr), round(np.log(a2) / lr), round(psi1 / q), round(psi2 / q),
               round(np.log(kappa) / lr), interaction.hamaker_J, interaction.eps_r, interaction.temperature_K,
               interaction.h_min_m, interaction.pair_effects, interaction.cutoff_h_m)
        if key not in self._landscapes:
            kap = float(np.exp(key[4] * lr))
            pot = felt_potential(interaction, ParticleState(float(np.exp(key[0] * lr)), key[2] * q, kap),
                                 ParticleState(float(np.exp(key[1] * lr)), key[3] * q, kap))
            self._landscapes[key] = felt_landscape(pot, K_B * interaction.temperature_K)
        return self._landscapes[key]

    def classify(self, frame: Frame) -> Bonds:
        """Classified pairs of ``frame`` (cached per frame and classifier)."""
        key = ("bonds", self)
        if key in frame.cache:
            return frame.cache[key]
        it = self._inter(frame)
        gap = self.search_gap_m if self.search_gap_m is not None else 0.5 * frame.mean_radius_m
        i, j, _, h = pairs_within_gap(frame, gap)
        a = frame.radii_m
        psi, kap = self.particle_parameters(frame)
        kT = K_B * it.temperature_K
        ai, aj = a[i], a[j]
        kij = 0.5 * (kap[i] + kap[j])
        if np.any(~np.isfinite(kij)) or np.any(kij <= 0):
            raise InputError(self.kappa_column, "non-positive or non-finite", "kappa > 0 1/m for every particle")
        # each particle carries the pair's mean kappa: the double layer's mixed-pair rule gives kappa_ij
        pot = felt_potential(it, ParticleState(ai, psi[i], kij), ParticleState(aj, psi[j], kij))
        e = pot.energy(h) / kT
        bound = e <= -self.bound_kT
        kind = np.zeros(i.size, dtype=np.int8)
        contact = h <= self.contact_gap_factor * 0.5 * (ai + aj)
        idx = np.nonzero(bound)[0]
        if idx.size:
            # one landscape per distinct quantised parameter set among the bound pairs
            q = self.psi_quantum_V
            lr = np.log1p(self.rel_quantum)
            lo_a = np.minimum(ai[idx], aj[idx])
            swap = aj[idx] < ai[idx]
            p1 = np.where(swap, psi[j][idx], psi[i][idx])
            p2 = np.where(swap, psi[i][idx], psi[j][idx])
            hi_a = np.maximum(ai[idx], aj[idx])
            keys = np.column_stack([np.round(np.log(lo_a) / lr), np.round(np.log(hi_a) / lr), np.round(p1 / q),
                                    np.round(p2 / q), np.round(np.log(kij[idx]) / lr)])
            # distinct rows through a byte view (np.unique over axis 0 sorts row by row, many times slower)
            keys = np.ascontiguousarray(keys + 0.0)  # -0.0 -> 0.0: equal rows, equal bytes
            _, first, inv = np.unique(keys.view(np.dtype((np.void, keys.itemsize * keys.shape[1]))).ravel(),
                                      return_index=True, return_inverse=True)
            uniq = keys[first]
            inv = np.asarray(inv).ravel()
            barrier_h = np.empty(uniq.shape[0])
            floc_well = np.zeros(uniq.shape[0], dtype=bool)
            for u, row in enumerate(uniq):
                ls = self.landscape(float(np.exp(row[0] * lr)), float(np.exp(row[1] * lr)), row[2] * q, row[3] * q,
                                    float(np.exp(row[4] * lr)), it)
                barrier_h[u] = ls.barrier_h_m if ls.effective_barrier else np.nan
                floc_well[u] = ls.flocculating_well
            bh = barrier_h[inv]
            hb = h[idx]
            has_barrier = np.isfinite(bh)
            prim = np.where(has_barrier, hb <= np.nan_to_num(bh, nan=0.0), contact[idx])
            sec = has_barrier & (hb > np.nan_to_num(bh, nan=np.inf)) & floc_well[inv]
            kind[idx[prim]] = PRIMARY
            kind[idx[sec]] = SECONDARY
        bonds = Bonds(frame.n, i, j, h, e, kind)
        frame.cache[key] = bonds
        return bonds

    def regime(self, frame: Frame, mask: np.ndarray | None = None) -> str | None:
        """``Landscape.regime`` of the median particle parameters in ``mask`` (None if empty)."""
        psi, kap = self.particle_parameters(frame)
        sel = np.ones(frame.n, bool) if mask is None else mask
        if not sel.any():
            return None
        a = float(np.median(frame.radii_m[sel]))
        p = float(np.median(psi[sel]))
        return self.landscape(a, a, p, p, float(np.median(kap[sel])), self._inter(frame)).regime
