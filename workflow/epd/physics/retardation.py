"""Retarded van der Waals attraction (Gregory 1981, J. Colloid Interface Sci. 83:138).

The Hamaker (non-retarded) attraction overestimates the dispersion energy beyond a few nm because the
electromagnetic interaction between the surfaces is retarded over the propagation time of the field.
Gregory's closed form, Derjaguin (h << a) approximation, characteristic wavelength lambda (~100 nm) and
b = 5.32:

    sphere-sphere  V(h) = -(H R / (6 h)) [1 - (b h / lambda) ln(1 + lambda / (b h))],  R = a1 a2 / (a1 + a2)
    sphere-plate   V(h) = -(H a / (6 h)) [1 - (b h / lambda) ln(1 + lambda / (b h))]

(equal spheres: H a / (12 h)). The bracket g(h) tends to 1 as h -> 0 (Hamaker's near field) and to
lambda / (2 b h) far away, so V falls as 1/h^2 instead of 1/h. The force is the analytic -dV/dh; below h_min the
force is held at its h_min value and the energy continued linearly, as in :mod:`epd.physics.dlvo`. SI units
throughout (h, a, lambda in m; H in J; V in J; F in N, negative = attractive). Beyond h ~ a the Derjaguin form
overestimates the (then small) tail.
"""

from __future__ import annotations

import numpy as np

from ..constants import H_MIN_DEFAULT, ZRO2_HAMAKER

GREGORY_B = 5.32
WAVELENGTH_DEFAULT_M = 100e-9


def _bracket(h, wavelength_m):
    """g(h) = 1 - x ln(1 + 1/x), x = b h / lambda, and dg/dh."""
    x = GREGORY_B * h / wavelength_m
    lg = np.log1p(1.0 / x)
    g = 1.0 - x * lg
    dg = -(GREGORY_B / wavelength_m) * (lg - 1.0 / (1.0 + x))
    return g, dg


def _raw(h, radius_eff_m, hamaker_J, wavelength_m):
    g, dg = _bracket(h, wavelength_m)
    pre = hamaker_J * radius_eff_m / 6.0
    energy = -pre * g / h
    force = -(pre * g / h**2) + pre * dg / h  # -dV/dh
    return energy, force


def _held(h, radius_eff_m, hamaker_J, wavelength_m, h_min):
    h = np.asarray(h, dtype=float)
    if not np.all(np.asarray(h_min) > 0):
        raise ValueError("h_min must be > 0 m")
    hc = np.maximum(h, h_min)
    e, f = _raw(hc, radius_eff_m, hamaker_J, wavelength_m)
    return np.where(h < h_min, e + f * (hc - h), e), f


def retarded_vdw_energy(h, a1, a2, hamaker_J=ZRO2_HAMAKER, wavelength_m=WAVELENGTH_DEFAULT_M,
                        h_min=H_MIN_DEFAULT):
    """Retarded van der Waals energy of two spheres (J), Gregory 1981; force held below h_min."""
    return _held(h, a1 * a2 / (a1 + a2), hamaker_J, wavelength_m, h_min)[0]


def retarded_vdw_force(h, a1, a2, hamaker_J=ZRO2_HAMAKER, wavelength_m=WAVELENGTH_DEFAULT_M,
                       h_min=H_MIN_DEFAULT):
    """Retarded van der Waals force of two spheres (N, negative = attractive), -dV/dh; held below h_min."""
    return np.broadcast_to(_held(h, a1 * a2 / (a1 + a2), hamaker_J, wavelength_m, h_min)[1], np.shape(h)) * 1.0


def retarded_vdw_energy_sphere_plate(h, a, hamaker_J=ZRO2_HAMAKER, wavelength_m=WAVELENGTH_DEFAULT_M,
                                     h_min=H_MIN_DEFAULT):
    """Retarded van der Waals energy sphere-plate (J): the sphere-sphere form with R = a."""
    return _held(h, a, hamaker_J, wavelength_m, h_min)[0]


def retarded_vdw_force_sphere_plate(h, a, hamaker_J=ZRO2_HAMAKER, wavelength_m=WAVELENGTH_DEFAULT_M,
                                    h_min=H_MIN_DEFAULT):
    """Retarded van der Waals force sphere-plate (N), held below h_min."""
    return np.broadcast_to(_held(h, a, hamaker_J, wavelength_m, h_min)[1], np.shape(h)) * 1.0
