"""The callback's state table (epd.physics.state_lookup) reproduces the exact pH -> zeta -> kappa -> force chain."""

from __future__ import annotations

import numpy as np
import pytest

from epd.physics import electrochem
from epd.physics.state_lookup import ExcessTable, ParticleStateTable
from epd.physics.zeta import ZetaCurve

RADII = [420e-9, 250e-9]
GAMMA = [6 * np.pi * 8.9e-4 * a for a in RADII]


def test_local_state_from_excess_is_the_tail_of_local_state_bit_for_bit():
    c = electrochem.CathodeConditions.from_lab_units(4.0, mg_mM=0.02, current_density_mA_cm2=0.2)
    x = np.linspace(0, 200e-6, 101)
    a = electrochem.local_state(c, x, 1.3)
    b = electrochem.local_state_from_excess(c, electrochem.base_excess(x, 1.3, c.current_density_A_m2))
    for f in ("pH", "kappa_per_m", "field_V_m", "c_counter"):
        assert np.array_equal(getattr(a, f), getattr(b, f))


@pytest.mark.parametrize("closure", ["paper", "equilibrium"])
@pytest.mark.parametrize("profile", ["linear", "exact"])
@pytest.mark.parametrize("ph0", [4.0, 6.0])
def test_table_matches_exact_chain(closure, profile, ph0):
    c = electrochem.CathodeConditions.from_lab_units(ph0, mg_mM=0.02, current_density_mA_cm2=0.4, closure=closure,
                                                     profile=profile)
    t = ParticleStateTable(c, ZetaCurve.default(), RADII, GAMMA, 8.9e-4, 78.0, drift=True)
    rng = np.random.default_rng(1)
    y = np.concatenate([[0.0, 1e-12, 300e-6], rng.uniform(0, 150e-6, 2000)])
    for time_s in (0.0, 1e-4, 0.3, 1.0, 3.0):  # beyond the initial range (1 s) the table extends itself
        approx = t.state(y, time_s)
        exact = t.exact(t.excess(y, time_s))
        assert np.max(np.abs(approx[0] - exact[0])) <= 1e-10  # pH
        scale = np.max(np.abs(exact), axis=1, keepdims=True)
        # zeta, kappa, forces: the stated tolerance 1e-9 (|f| + largest |f|), met at every refinement midpoint
        rel = np.abs(approx - exact) / (np.abs(exact) + scale)
        assert np.max(rel[1:]) <= 2e-9
    bulk = t.state(np.array([1.0]), 2.0)[:, 0]  # beyond the Nernst layer: the bulk, exactly
    assert np.array_equal(bulk, t.exact(np.array([0.0]))[:, 0])
    assert t.table.builds >= 2


def test_excess_table_refines_where_the_function_is_steep():
    fn = lambda d: np.vstack([np.tanh((d - 0.5) / 0.01)])  # noqa: E731
    tab = ExcessTable(fn, 1.0, [1e-8], [0.0])
    d = np.linspace(0, 1, 100001)
    assert np.max(np.abs(tab(d)[0] - fn(d)[0])) <= 1e-8
    assert tab.n_points < 2e5  # uniform at the finest spacing would need ~ 1e6
