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


def test_mindlin_tangential_stiffness_and_coulomb_limit(tmp_path, monkeypatch):
    """The force LAMMPS applies between two particles at overlap delta while one slides past the other by s,
    split along and across the line of centres: normal Hertz (4/3) E* sqrt(R*) delta^1.5, tangential
    elastic 8 G* a s (Mindlin, a = sqrt(R* delta) the contact radius) for small s, then the Coulomb limit
    mu F_n. Tolerance 1 % (the slide changes the overlap by s^2/2r < 0.5 %, taken from the positions)."""
    deck = deck_from("two_particles", effects=["contact", "drag"], numerics={"contact_softening": 1e-4, "dt_s": "auto"})
    m = deck._model
    a = m.classes[0].radius_m
    E, nu = m.young_used_Pa, m.data["particles"]["poisson"]
    e_star = float(contact.effective_modulus(E, nu))
    g_star = float(contact.effective_shear_modulus(E, nu))
    mu, r_star, delta0 = 0.3, a / 2, 20e-9
    lmp = setup_lammps(deck, tmp_path, monkeypatch)
    for fid in [f for f in lmp.available_ids("fix") if f.startswith("integrate")]:
        lmp.command(f"unfix {fid}")
    lmp.command(f"set atom 2 x {10.0 + (2 * a - delta0) * 1e6:.12f} y 10.0")
    lmp.command("group p1 id 1")
    lmp.command("group p2 id 2")
    steps, slide_s = 1000, 0.02 * delta0  # slid per 1000 steps
    dt_s = float(U.time_from_lammps(lmp.extract_global("dt")))
    lmp.command("fix hold p1 move linear 0.0 0.0 0.0")
    lmp.command(f"fix slide p2 move linear 0.0 {U.velocity_to_lammps(slide_s / (steps * dt_s)):.12g} 0.0")

    def forces():
        """(overlap m, normal force N (+: repulsive), tangential force N (+: along the slide)) on particle 2."""
        tag = lmp.numpy.extract_atom("id")
        i, j = int(np.nonzero(tag == 2)[0][0]), int(np.nonzero(tag == 1)[0][0])
        x = U.length_from_lammps(lmp.numpy.extract_atom("x")[:2, :2].astype(float))
        f = U.force_from_lammps(lmp.numpy.extract_atom("f")[i, :2].astype(float))
        d = x[i] - x[j]
        r = float(np.hypot(*d))
        n = d / r
        return 2 * a - r, float(f @ n), float(f @ np.array([-n[1], n[0]]))

    lmp.command(f"run {steps}")
    delta, f_n, f_t = forces()
    k_t = 8.0 * g_star * np.sqrt(r_star * delta)
    assert f_n == pytest.approx(float(contact.hertz_force(delta, e_star, r_star)), rel=0.01)
    assert k_t * slide_s < 0.2 * mu * f_n  # well inside the elastic range
    assert f_t == pytest.approx(-k_t * slide_s, rel=0.01), (f_t, -k_t * slide_s)
    lmp.command(f"run {30 * steps}")  # slid 0.62 delta0: the spring would pull 2.8 mu F_n, so it slides
    delta, f_n, f_t = forces()
    assert 31 * k_t * slide_s > 2 * mu * f_n
    assert f_n == pytest.approx(float(contact.hertz_force(delta, e_star, r_star)), rel=0.01)
    assert f_t == pytest.approx(-mu * f_n, rel=0.01), (f_t, -mu * f_n)
    lmp.close()
