"""Drag under the inertial (dem) integrator: the paper's Eqs. 1-3 with Stokes drag, in real LAMMPS.

One particle under the constant drift force F relaxes to the terminal velocity F/gamma with the
momentum relaxation time tau = m/gamma (0.23 us for ZrO2 at a = 420 nm):
v(t) = (F/gamma) (1 - exp(-t/tau)).
"""

import numpy as np
import pytest
from lammps_helpers import deck_from, setup_lammps

from epd.physics import mobility

pytestmark = pytest.mark.lammps


def test_dem_particle_relaxes_to_the_brownian_drift_velocity(tmp_path, monkeypatch):
    dem = deck_from("drift", integrator={"style": "dem"}, numerics={"dt_s": 5e-9})
    brown = deck_from("drift")
    m = dem._model
    a = m.classes[0].radius_m
    mass = 4.0 / 3.0 * np.pi * a**3 * m.data["particles"]["density_kg_m3"]
    tau = mass / float(mobility.stokes_drag(a, m.data["suspension"]["viscosity_Pa_s"]))
    assert tau == pytest.approx(0.23e-6, rel=0.02)  # physics.md: m/gamma = 0.23 us

    lmp = setup_lammps(dem, tmp_path / "dem", monkeypatch)
    vs, ts = [], []
    for _ in range(40):  # 40 x 10 steps of 5 ns = 2 us = 8.7 tau
        lmp.command("run 10 post no")
        vs.append(float(lmp.numpy.extract_atom("v")[0, 1]) * 1.0)  # um/us = m/s
        ts.append(lmp.get_thermo("step") * dem.dt_s)
    lmp.close()

    lmp = setup_lammps(brown, tmp_path / "brown", monkeypatch)
    y0 = float(lmp.numpy.extract_atom("x")[0, 1])
    lmp.command("run 100")
    v_brown = (float(lmp.numpy.extract_atom("x")[0, 1]) - y0) * 1e-6 / (100 * brown.dt_s)
    lmp.close()

    v = np.array(vs)
    t = np.array(ts)
    v_term = v[-1]
    assert v_term == pytest.approx(v_brown, rel=1e-3)  # the same drift force, the same terminal velocity
    expected = v_term * (1.0 - np.exp(-t / tau))
    assert np.max(np.abs(v - expected)) <= 0.02 * abs(v_term)  # explicit integrator, dt = tau/46
