"""Debye screening parameter from an ion inventory (paper Eq. 8)."""

from __future__ import annotations

import numpy as np

from ..constants import E_CHARGE, EPS0, K_B, N_A, TEMPERATURE, WATER_EPS_R


def ionic_strength_mol_m3(concentrations_mol_m3, valences):
    """Ionic strength I = 1/2 sum c_i z_i^2 in mol/m^3.

    ``concentrations_mol_m3`` is a sequence of arrays (one per ion, broadcastable),
    ``valences`` the matching signed integers.
    """
    total: np.ndarray | float = 0.0
    for c, z in zip(concentrations_mol_m3, valences, strict=True):
        total = total + np.asarray(c, dtype=float) * float(z) ** 2
    return 0.5 * np.asarray(total, dtype=float)


def debye_kappa(concentrations_mol_m3, valences, eps_r=WATER_EPS_R, temperature_K=TEMPERATURE):
    """Debye parameter kappa in 1/m (paper Eq. 8, SI form).

    kappa^2 = e^2 N_A sum_i c_i z_i^2 / (eps0 eps_r k T), with c_i in mol/m^3, summed
    over every ion present. Vectorised over broadcastable concentration arrays.
    1 mM of a 1:1 salt (c = 1 mol/m^3 each) gives 1/kappa = 9.6 nm at 298 K.
    """
    s = 2.0 * ionic_strength_mol_m3(concentrations_mol_m3, valences)
    return np.sqrt(E_CHARGE**2 * N_A * s / (EPS0 * eps_r * K_B * temperature_K))


def kappa_from_ionic_strength(ionic_strength_mol_m3_value, eps_r=WATER_EPS_R, temperature_K=TEMPERATURE):
    """Debye parameter in 1/m from the ionic strength I (mol/m^3): kappa^2 = 2 e^2 N_A I/(eps0 eps_r k T)."""
    i = np.asarray(ionic_strength_mol_m3_value, dtype=float)
    return np.sqrt(2.0 * E_CHARGE**2 * N_A * i / (EPS0 * eps_r * K_B * temperature_K))


def debye_length(kappa_per_m):
    """Debye length 1/kappa in m."""
    return 1.0 / np.asarray(kappa_per_m, dtype=float)
