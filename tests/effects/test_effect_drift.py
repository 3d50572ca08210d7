"""Drift: one particle moves at Henry mobility x field (no noise); LAMMPS' qE conversion in units micro."""

import numpy as np
import pytest
from lammps_helpers import deck_from, setup_lammps

from epd import lammps_units as U
from epd.lammps_runtime import new_lammps
from epd.physics import electrochem, mobility

pytestmark = pytest.mark.lammps


def test_qe2f_micro_calibration():
    lmp = new_lammps()
    lmp.commands_string("""units micro
atom_style hybrid sphere charge
region box block 0 10 0 10 0 10
create_box 1 box
create_atoms 1 single 5 5 5
set atom 1 charge 2.0 diameter 1.0 density 1.0
fix e all efield 0.0 -3.0 0.0
run 0""")
    f = lmp.numpy.extract_atom("f")[0]
    assert f[1] == pytest.approx(-6.0 * U.QE2F_MICRO, rel=1e-12)  # F = qe2f q E in LAMMPS numbers
    lmp.close()


def test_one_particle_drifts_at_henry_mobility(tmp_path, monkeypatch):
    deck = deck_from("drift")
    m = deck._model
    lmp = setup_lammps(deck, tmp_path, monkeypatch)
    y0 = float(lmp.numpy.extract_atom("x")[0, 1])
    steps = 1000
    lmp.command(f"run {steps}")
    y1 = float(lmp.numpy.extract_atom("x")[0, 1])
    v_lmp = (y1 - y0) * 1e-6 / (steps * deck.dt_s)
    s = m.data["suspension"]
    cond = electrochem.CathodeConditions.from_lab_units(s["ph0"], s["mg_mM"], m.data["process"]["current_density_mA_cm2"],
                                                        closure=s["closure"])
    bulk = electrochem.local_state(cond, 0.0, 0.0)
    zeta = float(m.zeta_curve(s["ph0"]))
    v_ref = -float(mobility.drift_velocity(zeta, float(bulk.kappa_per_m), m.classes[0].radius_m, float(bulk.field_V_m)))
    assert v_ref < 0  # positive particle toward the cathode (y = 0)
    assert v_lmp == pytest.approx(v_ref, rel=0.02), (v_lmp, v_ref)
    assert abs(float(np.asarray(lmp.numpy.extract_atom("x"))[0, 0]) - 10.0) < 1e-9  # no sideways motion
    lmp.close()
