"""Hertz contact in LAMMPS: force vs overlap = (4/3) E* sqrt(R*) delta^1.5 (particle-particle and wall)."""

import numpy as np
import pytest
from lammps_helpers import deck_from, setup_lammps

from epd import lammps_units as U
from epd.physics import contact

pytestmark = pytest.mark.lammps


@pytest.mark.parametrize("wall", [False, True])
def test_hertz_force_vs_overlap(tmp_path, monkeypatch, wall):
    effects = ["contact", "drag"] + (["electrode"] if wall else [])
    deck = deck_from("two_particles", effects=effects, numerics={"contact_softening": 1e-4, "dt_s": "auto"})
    m = deck._model
    a = m.classes[0].radius_m
    lmp = setup_lammps(deck, tmp_path, monkeypatch)
    e_star = float(contact.effective_modulus(m.young_used_Pa, m.data["particles"]["poisson"]))
    r_star = a if wall else a / 2
    for delta in (1e-9, 5e-9, 20e-9):
        if wall:
            lmp.command(f"set atom 1 x 10.0 y {(a - delta) * 1e6:.12f}")
            lmp.command("set atom 2 x 5.0 y 15.0")
            lmp.command("run 0")
            f = float(U.force_from_lammps(lmp.numpy.extract_atom("f")[0, 1]))  # +y: pushed off the cathode
        else:
            lmp.command(f"set atom 2 x {10.0 + (2 * a - delta) * 1e6:.12f} y 10.0")
            lmp.command("run 0")
            tag = lmp.numpy.extract_atom("id")
            f = float(U.force_from_lammps(lmp.numpy.extract_atom("f")[int(np.nonzero(tag == 2)[0][0]), 0]))
        ref = float(contact.hertz_force(delta, e_star, r_star))
        assert f == pytest.approx(ref, rel=0.01), (delta, f, ref)
    lmp.close()
