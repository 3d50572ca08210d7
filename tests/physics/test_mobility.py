import numpy as np
import pytest

from epd.physics.mobility import (
    diffusion_coefficient,
    drift_force,
    drift_velocity,
    electrophoretic_mobility,
    henry_function,
    stokes_drag,
)

A = 420e-9


def test_stokes_numbers_of_physics_md():
    assert stokes_drag(A) == pytest.approx(7.9e-9, rel=0.01)
    assert diffusion_coefficient(A) == pytest.approx(5.2e-13, rel=0.01)
    assert A**2 / diffusion_coefficient(A) == pytest.approx(0.34, rel=0.01)


def test_henry_limits():
    assert henry_function(0.0) == 1.0
    assert henry_function(1e-6) == pytest.approx(1.0, abs=1e-12)
    assert henry_function(1e6) == pytest.approx(1.5, rel=1e-5)
    f = henry_function(np.geomspace(1e-3, 1e4, 200))
    assert np.all(np.diff(f) > 0)
    # Ohshima's closed form is within 1 % of Henry's exact function (f(1) = 1.027, f(10) = 1.24)
    assert henry_function(1.0) == pytest.approx(1.027, rel=0.01)
    assert henry_function(10.0) == pytest.approx(1.24, rel=0.015)


def test_drift_at_35mV_570Vm_is_about_14um_s():
    v_smol = 2 * 8.8541878128e-12 * 78 * 0.035 / (3e-3) * 1.5 * 570
    assert v_smol == pytest.approx(14e-6, rel=0.02)
    v = drift_velocity(0.035, 1 / 38e-9, A, 570.0)  # kappa a = 11: Henry 1.27
    assert v == pytest.approx(v_smol * henry_function(A / 38e-9) / 1.5, rel=1e-12)
    peclet = v * A / diffusion_coefficient(A)
    assert 5 < peclet < 15  # physics.md: Peclet ~ 10


def test_drift_force_balances_drag():
    f = drift_force(0.035, 1e8, A, 500.0)
    assert f / stokes_drag(A) == pytest.approx(drift_velocity(0.035, 1e8, A, 500.0), rel=1e-14)
    assert electrophoretic_mobility(-0.02, 1e8, A) < 0


def test_no_overflow_or_warning_over_the_range():
    """kappa a 0.01..5000, +-200 mV, radii 10 nm..10 um: finite, warnings are errors here."""
    a = np.geomspace(10e-9, 10e-6, 9)[:, None, None]
    ka = np.concatenate([[0.0], np.geomspace(0.01, 5000, 30)])[None, :, None]
    z = np.linspace(-0.2, 0.2, 5)[None, None, :]
    v = drift_velocity(z, ka / a, a, 1e3)
    assert np.all(np.isfinite(v)) and np.all(np.isfinite(henry_function(ka)))
