"""The pair (and wall) potential as LAMMPS applies it: the sum of the effects' terms, cut where the physics allows.

Shared by the deck (tables, cutoffs, the felt landscapes in the header) and the analysis (bond classes,
suspension state), so that both judge a pair with the same potential.

Terms. An effect with a pair interaction returns :class:`Term` objects from
``Effect.pair_terms(s1, s2, medium)`` (and ``Effect.wall_terms(s, wall, medium)`` for the cathode):
energy (J) and force (N, + = repulsive) of the surface gap h (m), vectorised over numpy broadcasting
(the states may hold arrays, one entry per pair). The terms already hold their force below h_min
(epd.physics.dlvo), so the total force has one kink, at h_min.

Cutoff rule (``cutoff_gap``). LAMMPS applies no force beyond a table's last point, so the particles feel
V_felt(h) = V(h) - V(h_cut) for h < h_cut and 0 beyond: the force integrated inward from the cutoff. The table
cutoff is the smallest gap h_cut beyond which the omitted work sum_terms int_h^inf ``|F_term|`` dh stays below
``numerics.cutoff_tolerance_kT`` (default 0.05 kT) for every pair of states. That bound covers ``|V|`` of every term
and of the total beyond h_cut and the shift V(h_cut) of the felt energy inside it, for van der Waals and double
layer alike. When ``numerics.max_cutoff_nm`` caps it, the energy still omitted at the cap is reported (the deck
warns).

Felt landscape (``felt_landscape``): barrier, secondary minimum, energy at h_min and at contact (h = 0: the
force below h_min is the held one) and the deepest well of V_felt over 0 <= h < h_cut, and whether the deepest well
is at contact (h <= h_min) or not.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass

import numpy as np

Fn = Callable[[np.ndarray], np.ndarray]

#: far end of the grid on which the omitted work is integrated (m); beyond it every term is negligible
H_FAR_M = 2e-4
#: landscape thresholds: the same as epd.physics.dlvo.Landscape
BARRIER_MIN_KT = 10.0
SECONDARY_MIN_KT = 3.0


@dataclass(frozen=True)
class ParticleState:
    """One particle of a pair: radius (m), surface potential (V), Debye parameter (1/m); floats or arrays."""

    radius_m: float | np.ndarray
    zeta_V: float | np.ndarray
    kappa_per_m: float | np.ndarray


@dataclass(frozen=True)
class Medium:
    """What every pair shares: Hamaker constant (J), relative permittivity, temperature (K), h_min (m)."""

    hamaker_J: float
    eps_r: float
    temperature_K: float
    h_min_m: float

    @property
    def kT(self) -> float:
        from .constants import K_B

        return K_B * self.temperature_K


@dataclass(frozen=True)
class WallState:
    """The cathode as one side of a sphere-plate interaction: zeta (V), Hamaker constant particle/water/wall (J)."""

    zeta_V: float
    hamaker_J: float


@dataclass(frozen=True)
class Term:
    """One contribution to a pair or wall interaction: ``energy(h)`` in J, ``force(h)`` in N, h in m."""

    name: str
    energy: Fn
    force: Fn


@dataclass(frozen=True)
class Potential:
    """The sum of ``terms``, cut at the gap ``h_cut_m`` (None: not cut, the ideal formula)."""

    terms: tuple[Term, ...]
    h_min_m: float
    h_cut_m: float | None = None

    def ideal_energy(self, h) -> np.ndarray:
        h = np.asarray(h, dtype=float)
        return sum((t.energy(h) for t in self.terms), np.zeros_like(h))

    def ideal_force(self, h) -> np.ndarray:
        h = np.asarray(h, dtype=float)
        return sum((t.force(h) for t in self.terms), np.zeros_like(h))

    def force(self, h) -> np.ndarray:
        """Force LAMMPS applies (N): the sum of the terms inside the cutoff, 0 beyond."""
        h = np.asarray(h, dtype=float)
        if self.h_cut_m is None:
            return self.ideal_force(h)
        return np.where(h < self.h_cut_m, self.ideal_force(np.minimum(h, self.h_cut_m)), 0.0)

    def energy(self, h) -> np.ndarray:
        """Energy the particles feel (J): the applied force integrated inward from the cutoff."""
        h = np.asarray(h, dtype=float)
        if self.h_cut_m is None:
            return self.ideal_energy(h)
        hc = np.minimum(h, self.h_cut_m)
        return np.where(h < self.h_cut_m, self.ideal_energy(hc) - self.ideal_energy(np.full_like(hc, self.h_cut_m)),
                        0.0)

    def describe(self) -> str:
        names = " + ".join(t.name for t in self.terms) or "no pair terms"
        cut = "not cut (ideal formula)" if self.h_cut_m is None else f"cut at h = {self.h_cut_m * 1e9:.4g} nm"
        return f"{names}, force held below h_min = {self.h_min_m * 1e9:.4g} nm, {cut}"


def omitted_work(terms: Sequence[Term], h_min_m: float, n: int = 4000) -> tuple[np.ndarray, np.ndarray]:
    """Gaps h (m, log grid from h_min to H_FAR_M) and sum_terms int_h^inf ``|F_term|`` dh (J) at each."""
    h = np.geomspace(h_min_m, H_FAR_M, n)
    total = np.zeros_like(h)
    for t in terms:
        g = np.abs(np.asarray(t.force(h), dtype=float)) * h  # integrand in ln h
        lnh = np.log(h)
        seg = 0.5 * (g[1:] + g[:-1]) * np.diff(lnh)
        total += np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]])
    return h, total


@dataclass(frozen=True)
class Cutoff:
    """Result of the cutoff rule: the gap used (m), the gap the rule wants (m), the work omitted at h_used (J)."""

    h_used_m: float
    h_wanted_m: float
    omitted_J: float
    capped: bool


def cutoff_gap(term_sets: Sequence[Sequence[Term]], h_min_m: float, tolerance_J: float, cap_m: float,
               round_m: float = 1e-9) -> Cutoff:
    """Smallest gap (rounded up to ``round_m``) beyond which every term set omits at most ``tolerance_J``.

    ``term_sets``: the terms of every pair (or wall) interaction that can occur. The gap is capped at ``cap_m``.
    """
    want = h_min_m
    for terms in term_sets:
        if not terms:
            continue
        h, tail = omitted_work(terms, h_min_m)
        ok = np.nonzero(tail <= tolerance_J)[0]
        i = int(ok[0]) if len(ok) else len(h) - 1
        if i > 0:  # interpolate the crossing in ln h
            t0, t1 = math.log(max(tail[i - 1], 1e-300)), math.log(max(tail[i], 1e-300))
            x = (math.log(tolerance_J) - t0) / (t1 - t0) if t1 != t0 else 1.0
            hi = math.exp(math.log(h[i - 1]) + min(max(x, 0.0), 1.0) * (math.log(h[i]) - math.log(h[i - 1])))
        else:
            hi = h[0]
        want = max(want, hi)
    want = math.ceil(want / round_m - 1e-9) * round_m
    used = min(want, cap_m)
    omitted = 0.0
    for terms in term_sets:
        if terms:
            omitted = max(omitted, omitted_work_at(terms, h_min_m, used))
    return Cutoff(float(used), float(want), float(omitted), want > cap_m * (1 + 1e-12))


def omitted_work_at(terms: Sequence[Term], h_min_m: float, h_m: float) -> float:
    """sum_terms int_{h_m}^inf ``|F_term|`` dh (J)."""
    h = np.geomspace(max(h_m, h_min_m), max(H_FAR_M, 10 * h_m), 4000)
    lnh = np.log(h)
    out = 0.0
    for t in terms:
        g = np.abs(np.asarray(t.force(h), dtype=float)) * h
        out += float(np.sum(0.5 * (g[1:] + g[:-1]) * np.diff(lnh)))
    return out


@dataclass(frozen=True)
class FeltLandscape:
    """Features of a felt energy V(h) in kT and m (None where absent); see the module docstring."""

    barrier_kT: float | None
    barrier_h_m: float | None
    secondary_minimum_kT: float | None
    secondary_minimum_h_m: float | None
    energy_at_h_min_kT: float
    energy_at_contact_kT: float
    deepest_well_kT: float | None
    deepest_well_h_m: float | None
    deepest_at_contact: bool
    cutoff_h_m: float | None
    regime: str

    @property
    def effective_barrier(self) -> bool:
        return self.barrier_kT is not None and self.barrier_kT >= BARRIER_MIN_KT

    @property
    def flocculating_well(self) -> bool:
        return self.secondary_minimum_kT is not None and self.secondary_minimum_kT <= -SECONDARY_MIN_KT

    def to_dict(self) -> dict:
        return asdict(self)

    def summary(self) -> str:
        """One line: barrier, secondary well, contact, deepest well (and whether it is at contact)."""
        def kt(x):
            return "none" if x is None else f"{x:.3g} kT"

        def nm(x):
            return float("nan") if x is None else x * 1e9

        b = "no barrier" if self.barrier_kT is None else f"barrier {self.barrier_kT:.4g} kT at {nm(self.barrier_h_m):.3g} nm"
        s = ("no secondary well" if self.secondary_minimum_kT is None else
             f"secondary well {self.secondary_minimum_kT:.3g} kT at {nm(self.secondary_minimum_h_m):.3g} nm")
        if self.deepest_well_kT is None:
            d = "no well"
        elif self.deepest_at_contact:
            d = f"deepest well {self.deepest_well_kT:.4g} kT at contact"
        else:
            d = (f"deepest well {self.deepest_well_kT:.4g} kT at {nm(self.deepest_well_h_m):.3g} nm, NOT at contact "
                 f"(contact {self.energy_at_contact_kT:.4g} kT)")
        return f"{b}; {s}; contact {kt(self.energy_at_contact_kT)}; {d}; {self.regime}"


def felt_landscape(pot: Potential, kT: float, h_max_m: float | None = None, n: int = 4000) -> FeltLandscape:
    """Landscape of ``pot`` (scalar states). Extrema: sign changes of the force on a log grid, refined by Brent."""
    from .physics.dlvo import landscape_extrema

    hmin = pot.h_min_m
    h_end = pot.h_cut_m if pot.h_cut_m is not None else (h_max_m or 2e-6)
    h = np.geomspace(hmin, h_end, n)[:-1] if pot.h_cut_m is not None else np.geomspace(hmin, h_end, n)

    def e_kt(x):
        return float(pot.energy(np.array([x]))[0]) / kT

    barrier, barrier_h, sec, sec_h, minima = landscape_extrema(pot.force, lambda x: pot.energy(x) / kT, h)
    e_hmin, e_contact = e_kt(hmin), e_kt(0.0)
    wells = [(e_kt(x), x) for x in minima]
    if float(pot.force(np.array([hmin]))[0]) < 0:  # attractive at h_min: the energy keeps falling to contact
        wells.append((e_contact, 0.0))
    wells = [w for w in wells if w[0] < 0]
    deep, deep_h = min(wells) if wells else (None, None)
    at_contact = deep_h is not None and deep_h <= hmin * (1 + 1e-9)
    if barrier is None or barrier < BARRIER_MIN_KT:
        regime = "coagulated"
    elif sec is not None and sec <= -SECONDARY_MIN_KT:
        regime = "flocculated"
    else:
        regime = "stable"
    return FeltLandscape(barrier, barrier_h, sec, sec_h, e_hmin, e_contact, deep, deep_h, bool(at_contact),
                         pot.h_cut_m, regime)


def sum_pair_terms(effects, s1: ParticleState, s2: ParticleState, medium: Medium) -> tuple[Term, ...]:
    """The pair terms of every effect in ``effects`` (objects with ``pair_terms``), in their order."""
    out: list[Term] = []
    for e in effects:
        out += list(e.pair_terms(s1, s2, medium))
    return tuple(out)


def sum_wall_terms(effects, s: ParticleState, wall: WallState, medium: Medium) -> tuple[Term, ...]:
    """The sphere-plate terms of every effect in ``effects`` (objects with ``wall_terms``)."""
    out: list[Term] = []
    for e in effects:
        out += list(e.wall_terms(s, wall, medium))
    return tuple(out)


def pair_potential(effects, s1: ParticleState, s2: ParticleState, medium: Medium,
                   h_cut_m: float | None) -> Potential:
    """The pair potential as LAMMPS applies it (see the module docstring)."""
    return Potential(sum_pair_terms(effects, s1, s2, medium), medium.h_min_m, h_cut_m)


def wall_potential(effects, s: ParticleState, wall: WallState, medium: Medium, h_cut_m: float | None) -> Potential:
    """The sphere-plate potential of the cathode as LAMMPS applies it."""
    return Potential(sum_wall_terms(effects, s, wall, medium), medium.h_min_m, h_cut_m)
