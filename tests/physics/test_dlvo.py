"""DLVO physics against analytic limits and the numbers in shared/physics.md."""

import mpmath
import numpy as np
import pytest

from epd.constants import K_B
from epd.physics import dlvo

A = 420e-9
KT = K_B * 298.0
PSI = 0.035


@pytest.mark.parametrize(
    "debye_nm, check",
    [
        (38.0, "stable"),
        (10.0, "flocculated"),
        (2.7, "coagulated"),
    ],
)
def test_three_regimes_of_physics_md(debye_nm, check):
    land = dlvo.dlvo_landscape(A, A, PSI, PSI, 1.0 / (debye_nm * 1e-9))
    if check == "stable":
        assert land.barrier_kT > 200.0  # physics.md: about +360 kT
        assert land.barrier_kT == pytest.approx(360.0, rel=0.1)
    elif check == "flocculated":
        assert -10.0 <= land.secondary_minimum_kT <= -1.0
        assert 20e-9 <= land.secondary_minimum_h_m <= 100e-9
    else:
        assert land.barrier_kT is None or land.barrier_kT <= 0.0
    assert land.regime == check


def test_vdw_numbers_of_physics_md():
    h = np.array([0.4e-9, 100e-9, 420e-9])
    v = dlvo.vdw_energy(h, A, A) / KT
    assert v[0] == pytest.approx(-1500.0, rel=0.03)
    assert v[1] == pytest.approx(-2.0, rel=0.15)
    assert v[2] == pytest.approx(-0.1, rel=0.05)


def _mp_vdw(h, a1, a2, H):
    h, a1, a2 = mpmath.mpf(h), mpmath.mpf(a1), mpmath.mpf(a2)
    s = h * h + 2 * h * (a1 + a2)
    t = s + 4 * a1 * a2
    return -H / 6 * (2 * a1 * a2 / s + 2 * a1 * a2 / t + mpmath.log(s / t))


def _mp_vdw_plate(h, a, H):
    h, a = mpmath.mpf(h), mpmath.mpf(a)
    return -H / 6 * (a / h + a / (h + 2 * a) + mpmath.log(h / (h + 2 * a)))


def _mp_edl(h, a1, a2, p1, p2, k, eps_r=78.0):
    h = mpmath.mpf(h)
    return 4 * mpmath.pi * mpmath.mpf(8.8541878128e-12) * eps_r * a1 * a2 * p1 * p2 * mpmath.exp(-k * h) / (h + a1 + a2)


H_GRID = np.geomspace(0.5e-9, 10e-6, 60)


@pytest.mark.parametrize("a1, a2", [(420e-9, 420e-9), (420e-9, 100e-9), (10e-9, 10e-6)])
def test_vdw_energy_matches_high_precision_eq5(a1, a2):
    mpmath.mp.dps = 50
    ref = np.array([float(_mp_vdw(h, a1, a2, 7.23e-20)) for h in H_GRID])
    got = dlvo.vdw_energy(H_GRID, a1, a2)
    np.testing.assert_allclose(got, ref, rtol=1e-10)


@pytest.mark.parametrize("a1, a2", [(420e-9, 420e-9), (420e-9, 100e-9), (10e-9, 10e-6)])
def test_forces_are_minus_dV_dh_to_1e6(a1, a2):
    """Every force equals -dV/dh to 1e-6 relative against a high-precision derivative."""
    mpmath.mp.dps = 50
    k = 1.0 / 10e-9
    for h in H_GRID:
        f_vdw = -float(mpmath.diff(lambda x: _mp_vdw(x, a1, a2, 7.23e-20), h))
        assert dlvo.vdw_force(h, a1, a2) == pytest.approx(f_vdw, rel=1e-6)
        f_edl = -float(mpmath.diff(lambda x: _mp_edl(x, a1, a2, PSI, -0.02, k), h))
        assert dlvo.edl_force(h, a1, a2, PSI, -0.02, k) == pytest.approx(f_edl, rel=1e-6, abs=1e-300)
        f_pl = -float(mpmath.diff(lambda x: _mp_vdw_plate(x, a1, 7.23e-20), h))
        assert dlvo.vdw_force_sphere_plate(h, a1) == pytest.approx(f_pl, rel=1e-6)


def test_forces_consistent_with_energies_of_this_code():
    """Central differences of the numpy energies, incl. the held region below h_min."""
    h = np.concatenate([np.linspace(-5e-9, 0.39e-9, 20), np.geomspace(0.41e-9, 5e-6, 200)])
    args = (A, 300e-9, PSI, 0.03, 1 / 10e-9)
    step = 1e-13
    num = -(dlvo.dlvo_energy(h + step, *args) - dlvo.dlvo_energy(h - step, *args)) / (2 * step)
    ana = dlvo.dlvo_force(h, *args)
    scale = np.maximum(np.abs(ana), 1e-3 * np.abs(ana).max() * 1e-6)
    assert np.max(np.abs(num - ana) / scale) < 1e-4
    num = -(dlvo.edl_energy_sphere_plate(h + step, A, PSI, -0.02, 1e8)
            - dlvo.edl_energy_sphere_plate(h - step, A, PSI, -0.02, 1e8)) / (2 * step)
    np.testing.assert_allclose(num, dlvo.edl_force_sphere_plate(h, A, PSI, -0.02, 1e8), rtol=1e-5)


def test_held_force_below_h_min():
    f_min = dlvo.vdw_force(0.4e-9, A, A)
    np.testing.assert_allclose(dlvo.vdw_force(np.array([-3e-9, 0.0, 0.2e-9]), A, A), f_min, rtol=0)
    assert f_min == pytest.approx(-7.23e-20 * A / (12 * 0.4e-9**2), rel=2e-3)  # Derjaguin limit


def test_sphere_plate_is_the_large_radius_limit():
    h = np.geomspace(1e-9, 1e-6, 30)
    big = 1e3  # a2 = 1 mm
    np.testing.assert_allclose(dlvo.vdw_energy(h, A, big), dlvo.vdw_energy_sphere_plate(h, A), rtol=2e-6)
    np.testing.assert_allclose(dlvo.edl_energy(h, A, big, PSI, 0.02, 1e8),
                               dlvo.edl_energy_sphere_plate(h, A, PSI, 0.02, 1e8), rtol=2e-6)
    far = 1e-4
    assert dlvo.vdw_energy_sphere_plate(far, A) == pytest.approx(-2 * 7.23e-20 * A**3 / (9 * far**3), rel=1e-2)


def test_edl_matches_effective_charge_form_where_it_does_not_overflow():
    """Eqs. 6-7 literally: Q_eff1 Q_eff2 e^{-kappa r}/(4 pi eps r) for small kappa a."""
    eps = 8.8541878128e-12 * 78.0
    k = 1 / 38e-9
    a = 420e-9
    q = 4 * np.pi * eps * a * (1 + k * a) * PSI
    q_eff = q * np.exp(k * a) / (1 + k * a)
    h = np.array([1e-9, 10e-9, 100e-9])
    r = h + 2 * a
    literal = q_eff**2 * np.exp(-k * r) / (4 * np.pi * eps * r)
    np.testing.assert_allclose(dlvo.edl_energy(h, a, a, PSI, PSI, k), literal, rtol=1e-12)


def test_no_overflow_nan_or_warning_over_the_whole_range():
    """kappa a 0.01..5000, h 0..10 um, +-200 mV, radii 10 nm..10 um; warnings are errors here."""
    a = np.geomspace(10e-9, 10e-6, 7)[:, None, None, None]
    h = np.concatenate([[0.0], np.geomspace(1e-12, 10e-6, 40)])[None, :, None, None]
    ka = np.geomspace(0.01, 5000, 9)[None, None, :, None]
    psi = np.array([-0.2, 0.0, 0.2])[None, None, None, :]
    kappa = ka / a
    for fn in (dlvo.dlvo_energy, dlvo.dlvo_force):
        out = fn(h, a, 0.5 * a, psi, -psi, kappa)
        assert np.all(np.isfinite(out))
    for fn in (dlvo.vdw_energy_sphere_plate, dlvo.vdw_force_sphere_plate):
        assert np.all(np.isfinite(fn(h, a)))
    for fn in (dlvo.edl_energy_sphere_plate, dlvo.edl_force_sphere_plate):
        assert np.all(np.isfinite(fn(h, a, psi, psi, kappa)))


def test_h_min_must_be_positive():
    with pytest.raises(ValueError, match="h_min"):
        dlvo.vdw_energy(1e-9, A, A, h_min=0.0)


def test_sphere_plate_total_is_held_below_h_min_and_consistent():
    args = (A, PSI, -0.03, 1 / 10e-9)
    f_min = dlvo.dlvo_force_sphere_plate(0.4e-9, *args)
    np.testing.assert_allclose(dlvo.dlvo_force_sphere_plate(np.array([-2e-9, 0.0, 0.3e-9]), *args), f_min, rtol=0)
    h = np.concatenate([np.linspace(-3e-9, 0.39e-9, 10), np.geomspace(0.41e-9, 2e-6, 100)])
    step = 1e-13
    num = -(dlvo.dlvo_energy_sphere_plate(h + step, *args) - dlvo.dlvo_energy_sphere_plate(h - step, *args)) / (2 * step)
    ana = dlvo.dlvo_force_sphere_plate(h, *args)
    assert np.max(np.abs(num - ana) / np.maximum(np.abs(ana), 1e-6 * np.abs(ana).max())) < 1e-4


def test_an_h_min_beyond_the_barrier_peak_leaves_a_repulsive_contact_and_the_secondary_well():
    """The flocculated pair of the study (1/kappa 7.5 nm: barrier peak at 3.69 nm). With h_min = 4 nm the force
    held below h_min is repulsive, so the energy climbs all the way to contact: the barrier is there, at
    V(h_min) + F(h_min) h_min, no primary minimum is reachable, and the secondary well (40.7 nm, -6.8 kT)
    is the one at h_min = 2 nm: flocculated, not coagulated (which an h_min-blind search for maxima said)."""
    kappa = 1 / 7.5e-9
    at2 = dlvo.dlvo_landscape(A, A, PSI, PSI, kappa, h_min=2e-9)
    at4 = dlvo.dlvo_landscape(A, A, PSI, PSI, kappa, h_min=4e-9)
    assert at2.regime == "flocculated" and at2.barrier_h_m == pytest.approx(3.69e-9, abs=0.01e-9)
    assert 4e-9 > at2.barrier_h_m
    held = (dlvo.dlvo_energy(4e-9, A, A, PSI, PSI, kappa, h_min=4e-9)
            + dlvo.dlvo_force(4e-9, A, A, PSI, PSI, kappa, h_min=4e-9) * 4e-9) / KT
    assert at4.barrier_h_m == 0.0 and at4.barrier_kT == pytest.approx(held, rel=1e-12)
    assert at4.barrier_kT > at4.energy_at_h_min_kT > 100.0
    assert at4.secondary_minimum_h_m == pytest.approx(at2.secondary_minimum_h_m, rel=1e-9)
    assert at4.secondary_minimum_kT == pytest.approx(at2.secondary_minimum_kT, rel=1e-9)
    assert at4.regime == "flocculated"
