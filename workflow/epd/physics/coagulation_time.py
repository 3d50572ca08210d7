"""Coagulation time predicted from the chemistry alone: when the zone's pair landscape loses its barrier.

Under constant current the cathode produces OH- (paper Eq. 9), so the base excess in the Nernst layer
grows with time (Eqs. 10-13): at a distance ``x`` from the cathode it is ``Delta(x, t)``, e.g. for the
linear profile (Eq. 13)

    Delta(x, t) = max(2 j sqrt(t) / (F sqrt(pi D)) - j x / (F D), 0).

A closure (epd.physics.electrochem) turns it into the local pH(x, t) and Debye parameter kappa(x, t)
(Eq. 8); the particles' surface potential follows the measured curve, zeta(t) = zeta(pH(x, t)) (paper
Fig. 1). Two particles of the zone then feel the pair energy V(h; zeta(t), kappa(t)) (Eqs. 4-8, by
default the sphere-sphere DLVO energy with the van der Waals force held below h_min), whose barrier is

    B(t) = max_h V(h; t) / kT   over  h_min <= h <= h_max   (none when V rises to the far end),

and the predicted coagulation time is the first time the barrier is no longer effective,

    t_c = min { t >= 0 : B(t) < B_min },   B_min = 10 kT (pair_potential.BARRIER_MIN_KT),

or +inf when that does not happen before ``horizon_s``. ``t_c`` = 0 when the suspension has no barrier at
its bulk state already. This is the chemistry's time only: the simulated t_c (analysis: half the zone
primary-bound) adds the time the particles take to meet once nothing holds them apart.

Search: B on a grid uniform in sqrt(t) (the excess is linear in sqrt(t)), the first grid interval where it
drops below B_min or zeta changes sign (zeta = 0 leaves only the van der Waals attraction: no barrier, however
briefly zeta passes the IEP), then bisection in sqrt(t) to ``rtol`` of t. A barrier that dips below B_min and
recovers within one grid interval (1/400 of sqrt(horizon)) without zeta changing sign is not seen.

SI throughout: t in s, x and h in m, zeta in V, kappa in 1/m, energies in J (kT for B).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..constants import H_MIN_DEFAULT, K_B, WATER_EPS_R, ZRO2_HAMAKER, ZRO2_RADIUS
from ..errors import InputError
from .dlvo import dlvo_energy
from .electrochem import CathodeConditions, local_state
from .zeta import ZetaCurve

__all__ = ["BARRIER_MIN_KT", "ZoneHistory", "barrier_kT", "dlvo_pair_energy", "predicted_coagulation_time_s",
           "zone_history"]

#: a barrier below this (kT) no longer holds particles apart (the same threshold as the felt landscapes')
BARRIER_MIN_KT = 10.0

#: pair energy (J) of the gap h (m) at surface potential zeta (V) and Debye parameter kappa (1/m), broadcasting
PairEnergy = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]

_N_GAPS = 1500
_N_TIMES = 400
_CHUNK = 2_000_000  # grid cells (states x gaps) evaluated at once


def dlvo_pair_energy(radius_m: float = ZRO2_RADIUS, hamaker_J: float = ZRO2_HAMAKER, h_min_m: float = H_MIN_DEFAULT,
                     eps_r: float = WATER_EPS_R) -> PairEnergy:
    """The sphere-sphere DLVO energy of two equal particles (paper Eqs. 4-8) as a :data:`PairEnergy`."""

    def energy(h, zeta_V, kappa_per_m):
        return dlvo_energy(h, radius_m, radius_m, zeta_V, zeta_V, kappa_per_m, hamaker_J, eps_r, h_min_m)

    return energy


def barrier_kT(energy: PairEnergy, zeta_V, kappa_per_m, kT: float, h_min_m: float, h_max_m: float | None = None,
               n: int = _N_GAPS) -> np.ndarray:
    """Barrier B (kT) of ``energy`` at each state (zeta_V, kappa_per_m broadcast): the largest V/kT on a log
    grid of gaps from h_min to h_max (default max(60/kappa_min, 2 um)); -inf where the largest is the far end
    (V rises all the way out: no barrier). A barrier at h_min (force repulsive there) counts as a barrier."""
    zeta, kappa = np.broadcast_arrays(np.asarray(zeta_V, dtype=float), np.asarray(kappa_per_m, dtype=float))
    shape = zeta.shape
    zeta, kappa = zeta.reshape(-1, 1), kappa.reshape(-1, 1)
    if h_max_m is None:
        h_max_m = max(60.0 / float(np.min(kappa)), 2e-6) if kappa.size else 2e-6
    h = np.geomspace(h_min_m, h_max_m, n)[None, :]
    out = np.empty(zeta.shape[0])
    step = max(1, _CHUNK // n)
    for i in range(0, zeta.shape[0], step):
        v = np.asarray(energy(h, zeta[i:i + step], kappa[i:i + step]), dtype=float) / kT
        k = np.argmax(v, axis=1)
        out[i:i + step] = np.where(k < n - 1, v[np.arange(v.shape[0]), k], -np.inf)
    return out.reshape(shape)


@dataclass(frozen=True)
class ZoneHistory:
    """The zone's state along a time grid (arrays of shape (len(x), len(t))): pH, zeta (V), kappa (1/m), B (kT)."""

    t_s: np.ndarray
    x_m: np.ndarray
    pH: np.ndarray
    zeta_V: np.ndarray
    kappa_per_m: np.ndarray
    barrier_kT: np.ndarray


def _zone_state(conditions, zeta_curve, x, t):
    st = local_state(conditions, x, t)
    return np.asarray(st.pH), np.asarray(zeta_curve(st.pH)), np.asarray(st.kappa_per_m)


def zone_history(conditions: CathodeConditions, zeta_curve: ZetaCurve, t_s, x_m=0.0, energy: PairEnergy | None = None,
                 temperature_K: float | None = None, h_min_m: float = H_MIN_DEFAULT) -> ZoneHistory:
    """pH(x, t), zeta(pH), kappa(x, t) and the barrier B(t) of the zone at distances ``x_m`` from the cathode
    (see the module docstring). ``energy`` defaults to :func:`dlvo_pair_energy` with the paper's ZrO2."""
    t = np.atleast_1d(np.asarray(t_s, dtype=float))
    x = np.atleast_1d(np.asarray(x_m, dtype=float))
    if np.any(t < 0) or np.any(x < 0) or not (np.all(np.isfinite(t)) and np.all(np.isfinite(x))):
        raise InputError("t_s / x_m", "negative or non-finite", "finite values >= 0 (s, m)")
    energy = energy or dlvo_pair_energy(h_min_m=h_min_m, eps_r=conditions.eps_r)
    kT = K_B * (temperature_K if temperature_K is not None else conditions.temperature_K)
    ph, zeta, kappa = _zone_state(conditions, zeta_curve, x[:, None], t[None, :])
    return ZoneHistory(t, x, ph, zeta, kappa, barrier_kT(energy, zeta, kappa, kT, h_min_m))


def predicted_coagulation_time_s(conditions: CathodeConditions, zeta_curve: ZetaCurve, x_m=0.0,
                                 horizon_s: float = 60.0, energy: PairEnergy | None = None,
                                 temperature_K: float | None = None, h_min_m: float = H_MIN_DEFAULT,
                                 barrier_min_kT: float = BARRIER_MIN_KT, rtol: float = 1e-6) -> np.ndarray:
    """Predicted coagulation time t_c (s) of the zone at each distance ``x_m`` (m) from the cathode.

    t_c = min{t >= 0 : B(t) < barrier_min_kT} with B(t) the barrier (kT) of ``energy`` at
    zeta(pH(x, t)) and kappa(x, t) (module docstring); +inf when the barrier holds up to ``horizon_s``.
    Same shape as ``x_m`` (a 0-d array for a scalar). ``energy`` defaults to the paper's DLVO of ZrO2
    (:func:`dlvo_pair_energy` with ``h_min_m`` and the conditions' eps_r); temperature from the conditions.
    """
    if not (np.isfinite(horizon_s) and horizon_s > 0):
        raise InputError("horizon_s", horizon_s, "a finite time > 0 (s)")
    x = np.asarray(x_m, dtype=float)
    energy = energy or dlvo_pair_energy(h_min_m=h_min_m, eps_r=conditions.eps_r)
    kT = K_B * (temperature_K if temperature_K is not None else conditions.temperature_K)
    s = np.sqrt(horizon_s) * np.linspace(0.0, 1.0, _N_TIMES + 1)
    hist = zone_history(conditions, zeta_curve, s**2, x.reshape(-1), energy, temperature_K, h_min_m)
    # zeta changing sign between two grid times passes 0, where nothing repels: the barrier vanishes in
    # that interval however briefly (the equilibrium closure sweeps through the IEP within milliseconds)
    flips = np.concatenate([np.zeros((hist.zeta_V.shape[0], 1), bool),
                            np.sign(hist.zeta_V[:, 1:]) != np.sign(hist.zeta_V[:, :-1])], axis=1)
    below = (hist.barrier_kT < barrier_min_kT) | flips
    first = np.where(below.any(axis=1), np.argmax(below, axis=1), -1)
    out = np.full(first.shape, np.inf)
    out[first == 0] = 0.0
    todo = np.nonzero(first > 0)[0]
    if todo.size:
        k = first[todo]
        lo, hi = s[k - 1], s[k]
        xs = hist.x_m[todo]
        flip = flips[todo, k] & (hist.barrier_kT[todo, k] >= barrier_min_kT)
        if np.any(flip):  # bracket the zero of zeta first: B(lo) >= B_min > B(zero of zeta)
            sign_lo = np.sign(hist.zeta_V[todo, k - 1])
            a, b = lo.copy(), hi.copy()
            while np.any(b - a > 0.5 * rtol * b):
                mid = 0.5 * (a + b)
                same = np.sign(_zone_state(conditions, zeta_curve, xs, mid**2)[1]) == sign_lo
                a, b = np.where(same, mid, a), np.where(same, b, mid)
            hi = np.where(flip, b, hi)
        # bisection in sqrt(t), all zones at once: B(lo) >= B_min > B(hi)
        while np.any(hi - lo > 0.5 * rtol * hi):
            mid = 0.5 * (lo + hi)
            _, zeta, kappa = _zone_state(conditions, zeta_curve, xs, mid**2)
            held = barrier_kT(energy, zeta, kappa, kT, h_min_m) >= barrier_min_kT
            lo, hi = np.where(held, mid, lo), np.where(held, hi, mid)
        out[todo] = hi**2
    return out.reshape(x.shape)
