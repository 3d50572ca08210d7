"""DLVO tables in LAMMPS: the applied force equals epd.physics.dlvo; a type change switches the state."""

import numpy as np
import pytest
from lammps_helpers import deck_from, setup_lammps

from epd import lammps_units as U
from epd.physics import dlvo

pytestmark = pytest.mark.lammps


def _force_at(lmp, r_um, x0=10.0, y0=10.0):
    lmp.command(f"set atom 2 x {x0 + r_um:.12f} y {y0}")
    lmp.command("run 0")
    f = lmp.numpy.extract_atom("f")
    tag = lmp.numpy.extract_atom("id")
    i2 = int(np.nonzero(tag == 2)[0][0])
    return float(U.force_from_lammps(f[i2, 0]))  # +x on atom 2 = repulsive


def test_two_particle_force_matches_analytic_dlvo(tmp_path, monkeypatch):
    deck = deck_from("two_particles")
    m = deck._model
    lmp = setup_lammps(deck, tmp_path, monkeypatch)
    b = m.bins[0]
    a = m.classes[0].radius_m
    hmin = m.data["numerics"]["h_min_nm"] * 1e-9
    floor = deck.table_report["force_floor_N"]
    r_cut_um = m.table_pairs[0][3]
    h = np.geomspace(hmin, 0.95 * (r_cut_um * 1e-6 - 2 * a), 20)  # inside the table cutoff
    errs = []
    for hh in h:
        f_lmp = _force_at(lmp, (2 * a + hh) * 1e6)
        f_ref = float(dlvo.dlvo_force(hh, a, a, b.zeta_V, b.zeta_V, b.kappa_per_m, m.data["particles"]["hamaker_J"],
                                      m.data["suspension"]["eps_r"], hmin))
        errs.append(abs(f_lmp - f_ref) / max(abs(f_ref), floor))
    # where |F| > floor (1e-3 of the largest |F|, here the vdW force at h_min) to 1e-3 relative
    assert max(errs) < 1e-3, (max(errs), floor)
    lmp.close()


def test_type_change_switches_kappa_and_zeta(tmp_path, monkeypatch):
    deck = deck_from("two_particles", effects=["van_der_waals", "double_layer", "drag", "electrolysis"],
                     suspension={"ph0": 4.0, "mg_mM": 0.0, "closure": "equilibrium"},
                     process={"current_density_mA_cm2": 0.4, "duration_s": 1.0},
                     numerics={"state_bins": 4, "table_tolerance": 1e-4})
    m = deck._model
    assert len(m.bins) == 4 and deck.callback is not None
    zetas = [b.zeta_V for b in m.bins]
    assert max(zetas) - min(zetas) > 0.02  # the bins span the IEP region: the states really differ
    lmp = setup_lammps(deck, tmp_path, monkeypatch)
    a = m.classes[0].radius_m
    hh = 20e-9
    kw = dict(hamaker_J=m.data["particles"]["hamaker_J"], eps_r=m.data["suspension"]["eps_r"],
              h_min=m.data["numerics"]["h_min_nm"] * 1e-9)
    for bin2 in (0, 2, 3):
        lmp.command(f"set atom 2 type {m.type_id(bin2, 1)}")
        f_lmp = _force_at(lmp, (2 * a + hh) * 1e6)
        b1, b2 = m.bins[0], m.bins[bin2]
        f_ref = float(dlvo.dlvo_force(hh, a, a, b1.zeta_V, b2.zeta_V, 0.5 * (b1.kappa_per_m + b2.kappa_per_m), **kw))
        assert abs(f_lmp - f_ref) <= 1e-3 * max(abs(f_ref), deck.table_report["force_floor_N"]), (bin2, f_lmp, f_ref)
    lmp.close()
