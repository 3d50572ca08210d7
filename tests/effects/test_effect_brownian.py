"""Free Brownian particles: MSD = 4 D t in 2D and 6 D t in 3D to 5 %."""

import pytest
from lammps_helpers import deck_from, setup_lammps

from epd.physics import mobility

pytestmark = pytest.mark.lammps


def test_msd_is_4Dt_in_2d(tmp_path, monkeypatch):
    deck = deck_from("diffusion", particles={"count": 4000},
                     domain={"size_um": [200.0, 200.0], "suspension": {"y_min_um": 40.0, "fraction": 0.1}})
    m = deck._model
    lmp = setup_lammps(deck, tmp_path, monkeypatch)
    lmp.commands_string("compute msd all msd\nthermo_style custom step c_msd[4]")
    steps = 500
    lmp.command(f"run {steps}")
    msd = float(lmp.extract_compute("msd", 0, 1)[3]) * 1e-12
    d = float(mobility.diffusion_coefficient(m.classes[0].radius_m, m.data["suspension"]["viscosity_Pa_s"],
                                             m.data["suspension"]["temperature_K"]))
    expected = 4.0 * d * steps * deck.dt_s
    # 4000 particles: statistical error of the mean about 1.6 %; fixed seed
    assert msd == pytest.approx(expected, rel=0.05), (msd, expected)
    z = lmp.numpy.extract_atom("x")[:, 2]
    assert abs(z).max() == 0.0
    lmp.close()


def test_msd_is_6Dt_in_3d(tmp_path, monkeypatch):
    """3D: the same effect gives MSD = 6 D t (each of x, y, z contributes 2 D t)."""
    deck = deck_from("diffusion", particles={"count": 3000},
                     domain={"dimension": 3, "size_um": [60.0, 60.0, 60.0],
                             "suspension": {"y_min_um": 15.0, "fraction": 0.01}})
    m = deck._model
    lmp = setup_lammps(deck, tmp_path, monkeypatch)
    lmp.commands_string("compute msd all msd\nthermo_style custom step c_msd[4]")
    steps = 200
    lmp.command(f"run {steps}")
    msd = lmp.extract_compute("msd", 0, 1)
    d = float(mobility.diffusion_coefficient(m.classes[0].radius_m, m.data["suspension"]["viscosity_Pa_s"],
                                             m.data["suspension"]["temperature_K"]))
    t = steps * deck.dt_s
    # 3000 particles: statistical error of the mean about 1.5 % (total), 2.6 % per direction; fixed seed
    assert float(msd[3]) * 1e-12 == pytest.approx(6.0 * d * t, rel=0.05)
    for k in range(3):
        assert float(msd[k]) * 1e-12 == pytest.approx(2.0 * d * t, rel=0.08)
    lmp.close()
