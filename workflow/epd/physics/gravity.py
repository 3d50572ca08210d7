"""Weight of a particle in the fluid (gravity minus buoyancy)."""

from __future__ import annotations

import numpy as np


def net_weight_N(radius_m, density_kg_m3, fluid_density_kg_m3, g_m_s2=9.81):
    """(rho_p - rho_f) (4/3) pi a^3 g (N): the weight minus the buoyancy of a sphere (negative: it floats)."""
    return (np.asarray(density_kg_m3) - fluid_density_kg_m3) * 4.0 / 3.0 * np.pi * np.asarray(radius_m) ** 3 * g_m_s2
