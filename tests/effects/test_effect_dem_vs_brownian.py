"""The inertial integrator (dem, the paper's Eqs. 1-3) against the overdamped one (brownian), same scene.

Free particles with Stokes drag and thermal noise. Under ``dem`` (fix langevin, damp = m/gamma) each
velocity component is an Ornstein-Uhlenbeck process with the momentum relaxation time tau = m/gamma;
started at rest (v = 0, as the deck starts), the mean-square displacement per direction is

    <x^2>(t) = 2 D [t - 2 tau (1 - e^{-t/tau}) + (tau/2)(1 - e^{-2 t/tau})]

(Uhlenbeck & Ornstein 1930), which tends to the overdamped 2 D t for t >> tau and lies well below it
for t ~ tau. ``brownian`` gives 2 D t at every t. 4000 particles in 2D: the statistical error of the
mean over 8000 components is about 1.6 %; tolerances 5 %.
"""

import math

import pytest
from lammps_helpers import deck_from, setup_lammps

from epd.physics import mobility

pytestmark = pytest.mark.lammps

SCENE = dict(particles={"count": 4000},
             domain={"size_um": [200.0, 200.0], "suspension": {"y_min_um": 40.0, "fraction": 0.1}})


def _ou_msd_per_direction(d, tau, t):
    return 2.0 * d * (t - 2.0 * tau * (1.0 - math.exp(-t / tau)) + 0.5 * tau * (1.0 - math.exp(-2.0 * t / tau)))


def _msd_2d(lmp, steps):
    lmp.command(f"run {steps} post no")
    return float(lmp.extract_compute("msd", 0, 1)[3]) * 1e-12  # x^2 + y^2 (z is 0), um^2 -> m^2


def test_dem_msd_follows_ornstein_uhlenbeck_and_joins_brownian(tmp_path, monkeypatch):
    tau_dt = 50  # dt = tau/50: velocity Verlet with a Langevin thermostat errs by O(dt/tau) in <v^2>
    probe = deck_from("diffusion", **SCENE)
    m = probe._model
    c = m.classes[0]
    tau = c.mass / c.gamma
    assert tau == pytest.approx(0.23e-6, rel=0.02)  # physics.md: m/gamma = 0.23 us
    d = float(mobility.diffusion_coefficient(c.radius_m, m.data["suspension"]["viscosity_Pa_s"],
                                             m.data["suspension"]["temperature_K"]))

    dem = deck_from("diffusion", integrator={"style": "dem"}, numerics={"dt_s": tau / tau_dt}, **SCENE)
    lmp = setup_lammps(dem, tmp_path / "dem", monkeypatch)
    lmp.commands_string("compute msd all msd\nthermo_style custom step c_msd[4]")
    short = _msd_2d(lmp, 2 * tau_dt)  # t = 2 tau: the ballistic-to-diffusive crossover
    long_ = _msd_2d(lmp, 98 * tau_dt)  # t = 100 tau
    lmp.close()
    assert short == pytest.approx(2 * _ou_msd_per_direction(d, tau, 2 * tau), rel=0.05)
    assert short < 0.45 * 4.0 * d * 2 * tau  # inertia: 0.38 x the overdamped MSD at t = 2 tau
    assert long_ == pytest.approx(2 * _ou_msd_per_direction(d, tau, 100 * tau), rel=0.05)
    assert long_ == pytest.approx(4.0 * d * 100 * tau, rel=0.05)  # beyond tau: the overdamped 4 D t

    brown = deck_from("diffusion", numerics={"dt_s": tau}, **SCENE)
    lmp = setup_lammps(brown, tmp_path / "brown", monkeypatch)
    lmp.commands_string("compute msd all msd\nthermo_style custom step c_msd[4]")
    b_short = _msd_2d(lmp, 2)
    b_long = _msd_2d(lmp, 98)
    lmp.close()
    assert b_short == pytest.approx(4.0 * d * 2 * tau, rel=0.05)
    assert b_long == pytest.approx(4.0 * d * 100 * tau, rel=0.05)
    assert long_ == pytest.approx(b_long, rel=0.07)  # the two integrators agree beyond tau
