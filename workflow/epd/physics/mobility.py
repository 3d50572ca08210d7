"""Stokes drag, Brownian diffusion and electrophoretic drift (paper Eqs. 1-3 forces).

Electrophoretic drift uses the electrophoretic mobility (Henry), not the bare DLVO
charge of Eq. 7: with Q from Eq. 7, Q E / gamma is about 100x too fast.
"""

from __future__ import annotations

import numpy as np

from ..constants import EPS0, K_B, TEMPERATURE, WATER_EPS_R, WATER_VISCOSITY


def stokes_drag(radius, viscosity=WATER_VISCOSITY):
    """Stokes translational drag coefficient gamma = 6 pi eta a (kg/s)."""
    return 6.0 * np.pi * viscosity * np.asarray(radius, dtype=float)


def diffusion_coefficient(radius, viscosity=WATER_VISCOSITY, temperature_K=TEMPERATURE):
    """Stokes-Einstein translational diffusion coefficient D = kT/gamma (m^2/s)."""
    return K_B * temperature_K / stokes_drag(radius, viscosity)


def henry_function(kappa_a):
    """Henry's function f(kappa a), Ohshima's closed form (J. Colloid Interface Sci. 168, 269, 1994).

    f = 1 + 1 / (2 (1 + 2.5/(kappa a (1 + 2 e^{-kappa a})))^3); f -> 1 (Hueckel) as kappa a -> 0
    and f -> 1.5 (Smoluchowski) as kappa a -> inf. Written as 1 + g^3/(2 (g + 2.5)^3),
    g = kappa a (1 + 2 e^{-kappa a}), which has no division by zero at kappa a = 0.
    """
    ka = np.asarray(kappa_a, dtype=float)
    g = ka * (1.0 + 2.0 * np.exp(-ka))
    return 1.0 + 0.5 * (g / (g + 2.5)) ** 3


def electrophoretic_mobility(zeta_V, kappa_per_m, radius, viscosity=WATER_VISCOSITY, eps_r=WATER_EPS_R):
    """Electrophoretic mobility mu = (2 eps0 eps_r zeta / (3 eta)) f(kappa a), m^2/(V s)."""
    f = henry_function(np.asarray(kappa_per_m, dtype=float) * np.asarray(radius, dtype=float))
    return 2.0 * EPS0 * eps_r * np.asarray(zeta_V, dtype=float) / (3.0 * viscosity) * f


def drift_velocity(zeta_V, kappa_per_m, radius, field_V_m, viscosity=WATER_VISCOSITY, eps_r=WATER_EPS_R):
    """Electrophoretic drift velocity v = mu E (m/s); positive along the field for positive zeta."""
    return electrophoretic_mobility(zeta_V, kappa_per_m, radius, viscosity, eps_r) * np.asarray(field_V_m, dtype=float)


def drift_force(zeta_V, kappa_per_m, radius, field_V_m, viscosity=WATER_VISCOSITY, eps_r=WATER_EPS_R):
    """Force that gives the drift velocity against Stokes drag, F = gamma mu E (N)."""
    return stokes_drag(radius, viscosity) * drift_velocity(zeta_V, kappa_per_m, radius, field_V_m, viscosity, eps_r)
