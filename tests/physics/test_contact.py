import numpy as np
import pytest

from epd.physics.contact import (
    effective_modulus,
    effective_radius,
    hertz_force,
    hertz_overlap_for_force,
    hertz_stiffness,
    inertial_dt_limit,
    inertial_stability_edge,
    overdamped_dt_limit,
    softening_for_overlap,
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


def test_softening_for_overlap_is_where_the_hertz_overlap_meets_the_bound():
    E, nu, r = 205e9, 0.23, 210e-9
    # the coagulated paper scene's load: the DLVO attraction held at h_min = 2 nm, 2.17e-10 N
    f = 2.172e-10
    s = softening_for_overlap(f, r, 4.2e-9, E, nu)
    # Hertz: F = (4/3) E* sqrt(R*) delta^1.5 with E* = s E / (2 (1 - nu^2)); at that s the overlap is 4.2 nm
    e_star = s * E / (2 * (1 - nu**2))
    assert (4.0 / 3.0) * e_star * np.sqrt(r) * 4.2e-9**1.5 == pytest.approx(f, rel=1e-12)
    assert hertz_overlap_for_force(f, effective_modulus(s * E, nu), r) == pytest.approx(4.2e-9, rel=1e-12)
    # delta ~ E^(-2/3): half the overlap needs 2^1.5 the modulus; 8x the load needs 8x the modulus
    assert softening_for_overlap(f, r, 2.1e-9, E, nu) == pytest.approx(2**1.5 * s, rel=1e-12)
    assert softening_for_overlap(8 * f, r, 4.2e-9, E, nu) == pytest.approx(8 * s, rel=1e-12)
    # the shipped coagulated scenes' 1e-5 overlaps 4.76 nm under that load (deck header: 0.567 % of 840 nm)
    assert hertz_overlap_for_force(f, effective_modulus(1e-5 * E, nu), r) == pytest.approx(4.76e-9, rel=0.01)


def test_true_zro2_stiffness_needs_picosecond_steps():
    """physics.md: the overdamped limit gamma/k is about 1e-12 s at real stiffness."""
    e, r = effective_modulus(205e9, 0.23), 210e-9
    # overlap where Hertz balances the vdW attraction at h_min (~1.6e-8 N)
    d = hertz_overlap_for_force(1.6e-8, e, r)
    dt = overdamped_dt_limit(stokes_drag(420e-9), hertz_stiffness(d, e, r))
    assert 1e-13 < dt < 1e-10  # order of magnitude; depends on the overlap chosen
    m = 4 / 3 * np.pi * (420e-9) ** 3 * 5890
    assert inertial_dt_limit(m, 0.0, stokes_drag(420e-9)) == pytest.approx(0.23e-6, rel=0.05)  # m/gamma = 0.23 us
    assert inertial_dt_limit(m, hertz_stiffness(d, e, r), stokes_drag(420e-9)) < 1e-8  # ns: 1e9 steps per second


def _verlet_drag_spectral_radius(m, K, gamma, dt):
    """Largest |eigenvalue| of one LAMMPS step (velocity Verlet, drag -gamma v in post_force on the half-step
    velocity) for x'' = -(K/m) x - (gamma/m) x', built by stepping the unit states (x, v, f/m) once."""
    cols = []
    for x, v, f in np.eye(3):
        vh = v + 0.5 * dt * f
        x2 = x + dt * vh
        f2 = -(K / m) * x2 - (gamma / m) * vh
        cols.append([x2, vh + 0.5 * dt * f2, f2])
    return max(abs(np.linalg.eigvals(np.array(cols).T)))


@pytest.mark.parametrize("lam", [1.0, 2.0, 6.0, 8.0])
@pytest.mark.parametrize("k", [1e-4, 2.5e-2, 1.0])
def test_inertial_edge_is_where_lammps_step_turns_unstable(k, lam):
    """The closed form against the step itself: spectral radius < 1 at 0.99 x the edge, > 1 at 1.01 x (1e-9)."""
    m, g = 1.77e-15, 7.9e-9  # a 420 nm ZrO2 sphere in water: m/gamma = 0.22 us
    edge = float(inertial_stability_edge(m, k, g, lam))
    assert _verlet_drag_spectral_radius(m, lam * k, g, 0.99 * edge) < 1 - 1e-9
    assert _verlet_drag_spectral_radius(m, lam * k, g, 1.01 * edge) > 1 + 1e-9
    assert inertial_dt_limit(m, k, g, lam) == pytest.approx(0.5 * edge, rel=1e-15)


def test_inertial_edge_limits():
    """No stiffness: the explicit drag's 2m/gamma; no drag: undamped Verlet's 2 sqrt(m/K)."""
    m, g, k = 1.77e-15, 7.9e-9, 2.5e-2
    assert inertial_stability_edge(m, 0.0, g) == pytest.approx(2 * m / g, rel=1e-12)
    assert inertial_stability_edge(m, k, 0.0, 6.0) == pytest.approx(2 * np.sqrt(m / (6 * k)), rel=1e-12)
    # vectorised
    np.testing.assert_allclose(inertial_stability_edge(m, np.array([0.0, k]), g),
                               [inertial_stability_edge(m, 0.0, g), inertial_stability_edge(m, k, g)])
