"""The escape-time estimate of the decided-stop rule (epd.physics.escape) against first-passage physics."""

import numpy as np
import pytest

from epd.constants import K_B
from epd.errors import InputError
from epd.physics import escape as E


def _mfpt_numeric(force_N, length_m, D, T, n=200001):
    """Mean first-passage time from the foot (reflecting) to the top (absorbing) of a linear ramp U = F z,
    T = (1/D) int_0^L dy exp(U(y)/kT) int_0^y exp(-U(z)/kT) dz, by the trapezoid rule."""
    z = np.linspace(0.0, length_m, n)
    b = force_N / (K_B * T)
    inner = np.concatenate([[0.0], np.cumsum(0.5 * (np.exp(-b * z[1:]) + np.exp(-b * z[:-1])) * np.diff(z))])
    g = np.exp(b * z) * inner
    return float(np.sum(0.5 * (g[1:] + g[:-1]) * np.diff(z))) / D


@pytest.mark.parametrize("depth_kT", [2.0, 8.0, 20.0])
def test_ramp_first_passage_matches_the_first_passage_integral(depth_kT):
    T, D, F = 298.0, 1e-12, 1e-11  # kT/F = 0.41 nm
    L = depth_kT * K_B * T / F
    exact = _mfpt_numeric(F, L, D, T)
    tau_D = E.ramp_diffusion_time_s(F, T, D)
    assert tau_D == pytest.approx((K_B * T / F) ** 2 / D, rel=1e-12)
    assert E.ramp_first_passage_time_s(depth_kT, tau_D) == pytest.approx(exact, rel=1e-4)


def test_kramers_estimate_is_tau_D_exp_depth_and_close_to_exact_for_deep_wells():
    tau_D = 1e-7
    for x in (10.0, 30.0, 100.0):
        est = E.escape_time_s(x, tau_D)
        assert est == pytest.approx(tau_D * np.exp(x), rel=1e-12)
        exact = E.ramp_first_passage_time_s(x, tau_D)
        # the exact ramp time is tau_D (e^x - 1 - x): the estimate's excess (1 + x) e^-x is < 1e-3 from 10 kT
        assert exact <= est and (est - exact) / est < 1e-3
    # -1500 kT wells overflow exp: the log form stays finite and exact
    assert E.log_escape_time(1500.0, tau_D) == pytest.approx(np.log(tau_D) + 1500.0)
    assert E.escape_time_s(1500.0, tau_D) == np.inf


def test_relative_diffusion_is_twice_stokes_einstein_for_equal_spheres():
    a, eta, T = 420e-9, 1e-3, 298.0
    d = E.relative_diffusion_m2_s(a, a, eta, T)
    assert d == pytest.approx(2 * K_B * T / (6 * np.pi * eta * a), rel=1e-12)
    assert d == pytest.approx(2 * 5.2e-13, rel=0.01)  # physics.md: D = 5.2e-13 m^2/s for one sphere


def test_a_restoring_force_must_be_positive():
    with pytest.raises(InputError, match="force_N"):
        E.ramp_diffusion_time_s(0.0, 298.0, 1e-12)
