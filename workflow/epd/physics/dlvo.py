"""DLVO pair interactions: van der Waals (paper Eq. 5) and screened electrostatics (Eqs. 6-7).

All functions are vectorised over numpy broadcasting and use SI units:
``h`` surface-surface separation (m), radii ``a1, a2`` (m), surface (zeta) potentials
``psi`` (V), Debye parameter ``kappa_per_m`` (1/m), Hamaker constant (J).
Forces follow ``F = -dV/dh`` (positive = repulsive) and are analytic derivatives.

Contact singularity. The van der Waals energy diverges as -H a/(12 h) at contact. Below the
minimum separation ``h_min`` (default 0.4 nm) the vdW *force is held at its value at h_min*
and the energy continues linearly (so F = -dV/dh still holds). Holding rather than zeroing
keeps coagulated particles bound in the primary minimum, where Hertz contact balances it.
``dlvo_energy``/``dlvo_force`` hold the electrostatic force at h_min too, so the total DLVO
force has a single kink, at h_min (tables put a knot there).

Electrostatics. Eq. 6-7 in SI with the effective charge Q_eff = Q e^{kappa a}/(1 + kappa a),
Q = 4 pi eps0 eps_r a (1 + kappa a) psi, give

    V = Q1eff Q2eff e^{-kappa r} / (4 pi eps0 eps_r r) = 4 pi eps0 eps_r a1 a2 psi1 psi2 e^{-kappa h} / r,

r = h + a1 + a2. The second form is used: e^{kappa a} is never evaluated (kappa a reaches
several hundred and e^{2 kappa a} overflows). Below ``h_hold`` (default 0: overlap) the
electrostatic force is held at its h_hold value, as for the vdW hold.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..constants import EPS0, H_MIN_DEFAULT, K_B, TEMPERATURE, WATER_EPS_R, ZRO2_HAMAKER
from ..errors import InputError

# Terms of the large-separation series of the vdW bracket (see _vdw_bracket_series)
_SERIES_TERMS = 30


def _check_h_min(h_min):
    if not np.all(np.asarray(h_min) > 0):
        raise InputError("h_min", h_min, "must be > 0 m (default 0.4e-9)")


def _vdw_bracket(u):
    """B(u) = u + u/(1+2u) - ln(1+2u), u = 2 a1 a2/(h^2 + 2h(a1+a2)).

    Eq. 5 reads V = -(H/6) B. For small u the three terms cancel to (4/3)u^3, so a power
    series is used there: B = sum_{m>=3} (-2)^{m-1} (m-2)/m u^m.
    """
    u = np.asarray(u, dtype=float)
    small = u < 0.05
    us = np.where(small, u, 0.0)
    series = np.zeros_like(us)
    power = us**3
    for m in range(3, 3 + _SERIES_TERMS):
        series = series + ((-2.0) ** (m - 1) * (m - 2) / m) * power
        power = power * us
    ul = np.where(small, 1.0, u)
    direct = ul + ul / (1.0 + 2.0 * ul) - np.log1p(2.0 * ul)
    return np.where(small, series, direct)


def _vdw_energy_raw(h, a1, a2, hamaker_J):
    s = h * (h + 2.0 * (a1 + a2))
    u = 2.0 * a1 * a2 / s
    return -(hamaker_J / 6.0) * _vdw_bracket(u)


def _vdw_force_raw(h, a1, a2, hamaker_J):
    # -dV/dh of Eq. 5 in closed form: F = -(16/3) H a1^3 a2^3 s' / (s^2 t^2)
    s = h * (h + 2.0 * (a1 + a2))
    t = s + 4.0 * a1 * a2
    ds = 2.0 * h + 2.0 * (a1 + a2)
    return -(16.0 / 3.0) * hamaker_J * (a1 * a2) ** 3 * ds / (s * t) ** 2


def _held_below(h, h_floor, energy_raw, force_raw):
    """Energy/force with the force held constant below h_floor (energy continued linearly)."""
    h = np.asarray(h, dtype=float)
    hc = np.maximum(h, h_floor)
    e = energy_raw(hc)
    f = force_raw(hc)
    e = np.where(h < h_floor, e + f * (hc - h), e)
    return e, f


def vdw_energy(h, a1, a2, hamaker_J=ZRO2_HAMAKER, h_min=H_MIN_DEFAULT):
    """Van der Waals energy of two spheres (J), paper Eq. 5, unequal radii allowed::

        V = -(H/6) [2a1a2/(h^2+2h(a1+a2)) + 2a1a2/(h^2+2h(a1+a2)+4a1a2)
                    + ln((h^2+2h(a1+a2))/(h^2+2h(a1+a2)+4a1a2))].

    Computed without cancellation at large h (series), held-force continuation below h_min.
    """
    _check_h_min(h_min)
    e, _ = _held_below(h, h_min, lambda x: _vdw_energy_raw(x, a1, a2, hamaker_J),
                       lambda x: _vdw_force_raw(x, a1, a2, hamaker_J))
    return e


def vdw_force(h, a1, a2, hamaker_J=ZRO2_HAMAKER, h_min=H_MIN_DEFAULT):
    """Van der Waals force of two spheres (N, negative = attractive), -dV/dh of Eq. 5.

    Near contact F -> -H a1 a2 / (6 (a1+a2) h^2); held at its h_min value below h_min.
    """
    _check_h_min(h_min)
    hc = np.maximum(np.asarray(h, dtype=float), h_min)
    return _vdw_force_raw(hc, a1, a2, hamaker_J)


def _edl_energy_raw(h, a1, a2, psi1_V, psi2_V, kappa_per_m, eps_r):
    r = h + a1 + a2
    return 4.0 * np.pi * EPS0 * eps_r * a1 * a2 * psi1_V * psi2_V * np.exp(-kappa_per_m * h) / r


def _edl_force_raw(h, a1, a2, psi1_V, psi2_V, kappa_per_m, eps_r):
    r = h + a1 + a2
    return _edl_energy_raw(h, a1, a2, psi1_V, psi2_V, kappa_per_m, eps_r) * (kappa_per_m + 1.0 / r)


def edl_energy(h, a1, a2, psi1_V, psi2_V, kappa_per_m, eps_r=WATER_EPS_R, h_hold=0.0):
    """Screened electrostatic (Yukawa) energy of two spheres (J), paper Eqs. 6-7 in SI.

    V = 4 pi eps0 eps_r a1 a2 psi1 psi2 exp(-kappa h) / (h + a1 + a2). Force held below h_hold.
    """
    e, _ = _held_below(h, h_hold,
                       lambda x: _edl_energy_raw(x, a1, a2, psi1_V, psi2_V, kappa_per_m, eps_r),
                       lambda x: _edl_force_raw(x, a1, a2, psi1_V, psi2_V, kappa_per_m, eps_r))
    return e


def edl_force(h, a1, a2, psi1_V, psi2_V, kappa_per_m, eps_r=WATER_EPS_R, h_hold=0.0):
    """Screened electrostatic force of two spheres (N), -dV/dh = V (kappa + 1/r); held below h_hold."""
    hc = np.maximum(np.asarray(h, dtype=float), h_hold)
    return _edl_force_raw(hc, a1, a2, psi1_V, psi2_V, kappa_per_m, eps_r)


def dlvo_energy(h, a1, a2, psi1_V, psi2_V, kappa_per_m, hamaker_J=ZRO2_HAMAKER,
                eps_r=WATER_EPS_R, h_min=H_MIN_DEFAULT):
    """Total DLVO energy (J), paper Eq. 4: V_vdW (Eq. 5) + V_elec (Eqs. 6-7); force held below h_min."""
    return (vdw_energy(h, a1, a2, hamaker_J, h_min)
            + edl_energy(h, a1, a2, psi1_V, psi2_V, kappa_per_m, eps_r, h_hold=h_min))


def dlvo_force(h, a1, a2, psi1_V, psi2_V, kappa_per_m, hamaker_J=ZRO2_HAMAKER,
               eps_r=WATER_EPS_R, h_min=H_MIN_DEFAULT):
    """Total DLVO force (N), paper Eq. 4: F = -d(V_vdW + V_elec)/dh; held at its h_min value below h_min."""
    return (vdw_force(h, a1, a2, hamaker_J, h_min)
            + edl_force(h, a1, a2, psi1_V, psi2_V, kappa_per_m, eps_r, h_hold=h_min))


# --- sphere-plate (the cathode wall) ------------------------------------------------------

def vdw_energy_sphere_plate(h, a, hamaker_J=ZRO2_HAMAKER, h_min=H_MIN_DEFAULT):
    """Van der Waals energy of a sphere and a half-space (J): the a2 -> infinity limit of Eq. 5.

    V = -(H/6) [a/h + a/(h + 2a) + ln(h/(h + 2a))]; far field -2 H a^3/(9 h^3).
    """
    _check_h_min(h_min)
    e, _ = _held_below(h, h_min,
                       # the sphere-sphere bracket at u = a/h is exactly the a2 -> inf limit
                       lambda x: -(hamaker_J / 6.0) * _vdw_bracket(a / x),
                       lambda x: _vdw_force_plate_raw(x, a, hamaker_J))
    return e


def _vdw_force_plate_raw(h, a, hamaker_J):
    return -(2.0 / 3.0) * hamaker_J * a**3 / (h**2 * (h + 2.0 * a) ** 2)


def vdw_force_sphere_plate(h, a, hamaker_J=ZRO2_HAMAKER, h_min=H_MIN_DEFAULT):
    """Van der Waals force sphere-plate (N): F = -(2/3) H a^3 / (h^2 (h + 2a)^2), held below h_min."""
    _check_h_min(h_min)
    hc = np.maximum(np.asarray(h, dtype=float), h_min)
    return _vdw_force_plate_raw(hc, a, hamaker_J)


def edl_energy_sphere_plate(h, a, psi_particle_V, psi_wall_V, kappa_per_m, eps_r=WATER_EPS_R, h_hold=0.0):
    """Screened electrostatic energy sphere-plate (J).

    V = 4 pi eps0 eps_r a psi_p psi_w exp(-kappa h): the a2 -> infinity limit of the
    sphere-sphere form above, which equals the linear-superposition (weak-overlap)
    approximation in its low-potential limit. Force held below h_hold (default 0).
    """
    def raw(x):
        return 4.0 * np.pi * EPS0 * eps_r * a * psi_particle_V * psi_wall_V * np.exp(-kappa_per_m * x)

    e, _ = _held_below(h, h_hold, raw, lambda x: kappa_per_m * raw(x))
    return e


def edl_force_sphere_plate(h, a, psi_particle_V, psi_wall_V, kappa_per_m, eps_r=WATER_EPS_R, h_hold=0.0):
    """Screened electrostatic force sphere-plate (N): F = kappa V; held below h_hold."""
    hc = np.maximum(np.asarray(h, dtype=float), h_hold)
    return kappa_per_m * 4.0 * np.pi * EPS0 * eps_r * a * psi_particle_V * psi_wall_V * np.exp(-kappa_per_m * hc)


def dlvo_energy_sphere_plate(h, a, psi_particle_V, psi_wall_V, kappa_per_m, hamaker_J=ZRO2_HAMAKER,
                             eps_r=WATER_EPS_R, h_min=H_MIN_DEFAULT):
    """Total sphere-plate DLVO energy (J); as :func:`dlvo_energy`, the force is held below h_min."""
    return (vdw_energy_sphere_plate(h, a, hamaker_J, h_min)
            + edl_energy_sphere_plate(h, a, psi_particle_V, psi_wall_V, kappa_per_m, eps_r, h_hold=h_min))


def dlvo_force_sphere_plate(h, a, psi_particle_V, psi_wall_V, kappa_per_m, hamaker_J=ZRO2_HAMAKER,
                            eps_r=WATER_EPS_R, h_min=H_MIN_DEFAULT):
    """Total sphere-plate DLVO force (N), held at its h_min value below h_min."""
    return (vdw_force_sphere_plate(h, a, hamaker_J, h_min)
            + edl_force_sphere_plate(h, a, psi_particle_V, psi_wall_V, kappa_per_m, eps_r, h_hold=h_min))


# --- landscape ---------------------------------------------------------------------------

@dataclass(frozen=True)
class Landscape:
    """Features of a DLVO energy curve V(h), in kT and metres (None where absent).

    barrier: the highest interior maximum of V for h > h_min; secondary minimum: the
    interior minimum beyond the barrier. ``regime`` classifies the pair:

    - ``coagulated``: no barrier, or barrier < 10 kT (crossed within the run's seconds);
    - ``flocculated``: a barrier of at least 10 kT and a secondary minimum at least 3 kT deep
      (a pair escapes such a well at a rate ~ e^-3, i.e. it outlives ~20 diffusion times);
    - ``stable``: a barrier of at least 10 kT and a secondary minimum shallower than 3 kT.

    Applied to the Nernst-layer surface after 2 s (pH 4, 0.2 mA/cm2, paper closure) these
    thresholds put the stable/flocculated boundary at 0.09 mM Mg(OH)2 and the loss of the
    barrier near 3 mM, the paper's Fig. 4a boundaries (0.1 and 2.7 mM); at pH 4 without
    electrolyte the barrier falls below 10 kT at 1.35 mA/cm2 (Fig. 4c: fast coagulation above
    1.3); the depth threshold lies between 2.2 kT (stable at 0.02 mM) and 3.9 kT (physics.md's
    flocculated 1/kappa = 10 nm case).
    """

    barrier_kT: float | None
    barrier_h_m: float | None
    secondary_minimum_kT: float | None
    secondary_minimum_h_m: float | None
    energy_at_h_min_kT: float
    regime: str

    BARRIER_MIN_KT = 10.0
    SECONDARY_MIN_KT = 3.0

    def to_dict(self) -> dict:
        return asdict(self)


def landscape_extrema(force, energy_kT, h):
    """(barrier_kT, barrier_h_m, secondary_kT, secondary_h_m, minima_h_m) of a pair energy: the first four None
    where none exists, the last every minimum of V on the grid (m).

    ``force`` (N, F = -dV/dh) and ``energy_kT`` are vectorised callables of h (m); ``h`` is an increasing grid
    from h_min. Maxima of V are where F turns from attractive to repulsive, minima the other way, refined with
    Brent's method. A force repulsive at h_min (an h_min past the barrier's peak) is held so down to contact,
    where V is highest: the barrier is then at h = 0. The secondary minimum is the deepest one beyond the barrier.
    """
    from scipy.optimize import brentq

    f = np.asarray(force(h), dtype=float)

    def at(fn, x):
        return float(np.asarray(fn(np.array([x])), dtype=float)[0])

    def refine(i):
        return brentq(lambda x: at(force, x), h[i], h[i + 1], xtol=1e-16, rtol=1e-12)

    sign = np.sign(f)
    maxima = [refine(i) for i in np.nonzero((sign[:-1] < 0) & (sign[1:] > 0))[0]]
    minima = [refine(i) for i in np.nonzero((sign[:-1] > 0) & (sign[1:] < 0))[0]]
    peaks = [(at(energy_kT, x), x) for x in maxima]
    if f[0] > 0:
        peaks.append((at(energy_kT, 0.0), 0.0))
    if not peaks:
        return None, None, None, None, minima
    barrier, barrier_h = max(peaks)
    wells = [(at(energy_kT, x), x) for x in minima if x > barrier_h]
    sec, sec_h = min(wells) if wells else (None, None)
    return barrier, barrier_h, sec, sec_h, minima


def dlvo_landscape(a1, a2, psi1_V, psi2_V, kappa_per_m, hamaker_J=ZRO2_HAMAKER, eps_r=WATER_EPS_R,
                   temperature_K=TEMPERATURE, h_min=H_MIN_DEFAULT, h_max=None):
    """Barrier and secondary minimum of the sphere-sphere DLVO energy (scalar inputs).

    Extrema are located as sign changes of the analytic force on a log-spaced grid from
    h_min to h_max (default: max(60/kappa, 2 um)) and refined with Brent's method. When the force
    is repulsive at h_min (an h_min beyond the barrier's peak), the held repulsion continues to contact:
    the energy is highest there, so the barrier is at h = 0 (its height V(h_min) + F(h_min) h_min) and
    no primary minimum is reachable; the secondary well is unchanged.
    """
    kT = K_B * temperature_K
    args = (a1, a2, psi1_V, psi2_V, kappa_per_m, hamaker_J, eps_r, h_min)
    if h_max is None:
        h_max = max(60.0 / kappa_per_m, 2e-6)
    h = np.geomspace(h_min, h_max, 4000)
    barrier, barrier_h, sec, sec_h, _ = landscape_extrema(lambda x: dlvo_force(x, *args),
                                                          lambda x: dlvo_energy(x, *args) / kT, h)
    if barrier is None or barrier < Landscape.BARRIER_MIN_KT:
        regime = "coagulated"
    elif sec is not None and sec <= -Landscape.SECONDARY_MIN_KT:
        regime = "flocculated"
    else:
        regime = "stable"
    return Landscape(barrier, barrier_h, sec, sec_h, float(dlvo_energy(h_min, *args)) / kT, regime)
