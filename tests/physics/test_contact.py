import numpy as np
import pytest

from epd.physics.contact import (
    effective_modulus,
    effective_radius,
    hertz_force,
    hertz_overlap_for_force,
    hertz_stiffness,
    inertial_dt_limits,
    overdamped_dt_limit,
)
from epd.physics.mobility import stokes_drag


def test_effective_values():
    e = effective_modulus(205e9, 0.23)
    assert e == pytest.approx(205e9 / (2 * (1 - 0.23**2)), rel=1e-12)
    assert effective_modulus(205e9, 0.23, np.inf, 0.0) == pytest.approx(2 * e, rel=1e-12)
    assert effective_radius(420e-9, 420e-9) == pytest.approx(210e-9)
    assert effective_radius(420e-9) == pytest.approx(420e-9)


def test_hertz_force_stiffness_inverse():
    e, r = effective_modulus(205e9, 0.23), 210e-9
    d = np.geomspace(1e-12, 1e-8, 20)
    f = hertz_force(d, e, r)
    np.testing.assert_allclose(hertz_overlap_for_force(f, e, r), d, rtol=1e-12)
    num = (hertz_force(d * (1 + 1e-6), e, r) - hertz_force(d * (1 - 1e-6), e, r)) / (2e-6 * d)
    np.testing.assert_allclose(hertz_stiffness(d, e, r), num, rtol=1e-8)
    assert hertz_force(-1e-9, e, r) == 0.0


def test_true_zro2_stiffness_needs_picosecond_steps():
    """physics.md: the overdamped limit gamma/k is about 1e-12 s at real stiffness."""
    e, r = effective_modulus(205e9, 0.23), 210e-9
    # overlap where Hertz balances the vdW attraction at h_min (~1.6e-8 N)
    d = hertz_overlap_for_force(1.6e-8, e, r)
    dt = overdamped_dt_limit(stokes_drag(420e-9), hertz_stiffness(d, e, r))
    assert 1e-13 < dt < 1e-10  # order of magnitude; depends on the overlap chosen
    m = 4 / 3 * np.pi * (420e-9) ** 3 * 5890
    t_osc, t_drag = inertial_dt_limits(m, hertz_stiffness(d, e, r), stokes_drag(420e-9))
    assert t_drag == pytest.approx(2 * 0.23e-6, rel=0.05)  # m/gamma = 0.23 us
    assert t_osc < 1e-8  # ns: still 1e9 steps per second of deposition
