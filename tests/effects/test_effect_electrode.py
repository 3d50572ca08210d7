"""Effect electrode with ``dlvo: true``: LAMMPS' fix wall/table applies the analytic sphere-plate DLVO force,
per particle state (type), and runs (and resumes) with the callback switching the wall groups."""

import json
from types import SimpleNamespace

import numpy as np
import pytest
from lammps_helpers import deck_from, setup_lammps

from epd import lammps_units as U
from epd.errors import InputError
from epd.physics import dlvo

pytestmark = pytest.mark.lammps

WALL = {"electrode": {"dlvo": True}}
ONE = dict(particles={"count": 1, "positions_um": [[10.0, 5.0]]},
           effects=["van_der_waals", "double_layer", "contact", "drag", WALL],
           numerics={"contact_softening": 1e-3, "table_tolerance": 1e-4, "table_max_points": 60000})  # 1 um wall tables


def _fy_at(lmp, y_um):
    lmp.command(f"set atom 1 x 10.0 y {y_um:.12f}")
    lmp.command("run 0")
    return float(U.force_from_lammps(lmp.numpy.extract_atom("f")[0, 1]))  # + = away from the cathode


def _analytic(m, b, h, zeta_w=-0.03):
    a = m.classes[0].radius_m
    d = m.data
    hmin = d["numerics"]["h_min_nm"] * 1e-9
    hc = max(h, hmin)
    return float(dlvo.vdw_force_sphere_plate(hc, a, d["particles"]["hamaker_J"], hmin)
                 + dlvo.edl_force_sphere_plate(hc, a, b.zeta_V, zeta_w, b.kappa_per_m, d["suspension"]["eps_r"]))


@pytest.mark.parametrize("zeta_w_mV", [-30.0, 30.0])
def test_wall_force_matches_the_analytic_sphere_plate_dlvo(tmp_path, monkeypatch, zeta_w_mV):
    """At 10 distances from below h_min to the cutoff, to 1e-3 relative where |F| > the floor."""
    deck = deck_from("two_particles", **{**ONE, "effects": ONE["effects"][:-1] + [{"electrode": {
        "dlvo": True, "zeta_mV": zeta_w_mV}}]})
    m = deck._model
    rep = deck.wall_report
    assert "fix electrode_dlvo_t1 wall_t1 wall/table linear" in deck.text() and "group wall_t1 type 1" in deck.text()
    lmp = setup_lammps(deck, tmp_path, monkeypatch)
    a = m.classes[0].radius_m
    y_cut = float(deck.text().split("variable wall_rc_s1")[1].split()[1]) * 1e-6
    hmin = m.data["numerics"]["h_min_nm"] * 1e-9
    h = np.concatenate([[0.5 * hmin], np.geomspace(hmin, 0.95 * (y_cut - a), 9)])
    floor = rep["force_floor_N"]
    errs = []
    for hh in h:
        f_lmp = _fy_at(lmp, (a + hh) * 1e6)
        f_ref = _analytic(m, m.bins[0], hh, zeta_w_mV * 1e-3)
        errs.append(abs(f_lmp - f_ref) / max(abs(f_ref), floor))
    print(f"zeta_w {zeta_w_mV:+g} mV: wall tables N = {rep['points']}, {rep['bytes'] / 1e3:.0f} kB, worst LAMMPS error "
          f"{max(errs):.2e} (writer {rep['max_rel_force_error']:.2e}, floor {floor:.2e} N), F(h_min) = "
          f"{_analytic(m, m.bins[0], hmin, zeta_w_mV * 1e-3):.3e} N")
    assert max(errs) < 1e-3, errs
    # beyond the cutoff: no wall force
    assert _fy_at(lmp, (y_cut + 0.05e-6) * 1e6) == 0.0
    lmp.close()


def test_a_type_change_switches_the_wall_state(tmp_path, monkeypatch):
    deck = deck_from("two_particles", particles=ONE["particles"], numerics={**ONE["numerics"], "state_bins": 4},
                     effects=["van_der_waals", "double_layer", "contact", "drag", "electrolysis", WALL],
                     suspension={"ph0": 4.0, "mg_mM": 0.0, "closure": "equilibrium"},
                     process={"current_density_mA_cm2": 0.4, "duration_s": 1.0})
    m = deck._model
    assert len(m.bins) == 4 and "group wall_t3 dynamic all property wall_3" in deck.text()
    lmp = setup_lammps(deck, tmp_path, monkeypatch)
    a = m.classes[0].radius_m
    hh = 10e-9
    for b in (0, 2, 3, 1):
        t = m.type_id(b, 1)
        lmp.command(f"set atom 1 type {t}")
        for k in range(1, m.n_types + 1):
            lmp.command(f"set atom 1 i_wall_{k} {int(k == t)}")
        f_lmp = _fy_at(lmp, (a + hh) * 1e6)
        f_ref = _analytic(m, m.bins[b], hh)
        assert abs(f_lmp - f_ref) <= 1e-3 * max(abs(f_ref), deck.wall_report["force_floor_N"]), (b, f_lmp, f_ref)
    lmp.close()


def test_run_and_resume_with_the_electrode_dlvo(tmp_path):
    """20 particles of the default scene: the callback keeps the flags equal to the types; resume re-creates the
    dynamic groups; no NaN, no lost particle."""
    from epd.run import resume_deck, run_deck

    deck = deck_from("default", particles={"count": 20}, process={"duration_s": 2.5e-6},
                     effects=["van_der_waals", "double_layer", "contact", "drag", "brownian", "drift", "electrolysis",
                              WALL],
                     numerics={"contact_softening": 1e-3, "callback_interval": 100, "dt_s": 2.5e-10},
                     outputs={"dump_interval_s": 1.25e-6, "restart_interval_s": 1.25e-6, "thermo_interval_s": 1.25e-6})
    assert deck.n_steps == 10000  # dt_s under the cluster contact limit (the cathode's primary minimum is reachable)
    res = run_deck(deck, tmp_path / "r", progress=False, comm=None, steps=5000)
    assert res.natoms == 20 and np.isfinite(res.final["x"]).all()
    r = deck.resume_setup("restart/restart.5000.bin")
    assert "group wall_t1 dynamic all property wall_1" in r and "fix epd_wall_flags" in r and "\nset type" not in r
    res2 = resume_deck(deck, tmp_path / "r", progress=False, comm=None)
    assert res2.last_step == 10000 and len(res2.final["id"]) == 20 and np.isfinite(res2.final["x"]).all()
    meta = json.loads((tmp_path / "r" / "run.json").read_text())
    assert meta["status"] == "completed"
    # the handler sets the group flags with the types
    m = deck._model
    n = 3
    cb = SimpleNamespace(nlocal=n, time_s=0.9, x_m=np.array([[1e-6, y, 0.0] for y in (0.5e-6, 5e-6, 25e-6)]),
                         radius_m=np.full(n, 420e-9), type=np.ones(n, np.int32), q=np.zeros(n),
                         props={k: np.zeros(n, int if k.startswith("i_") else float) for k in
                                ["d_pH", "d_zeta_V", "d_kappa_per_m"] + [f"i_wall_{t}" for t in range(1, m.n_types + 1)]})
    deck.callback.handlers[0](cb)
    for t in range(1, m.n_types + 1):
        np.testing.assert_array_equal(cb.props[f"i_wall_{t}"], (cb.type == t).astype(int))


def test_electrode_dlvo_needs_contact_and_a_dlvo_term():
    with pytest.raises(InputError, match="effects.electrode.dlvo.*add effect contact"):
        deck_from("two_particles", particles=ONE["particles"], effects=["van_der_waals", "drag", WALL])
    with pytest.raises(InputError, match="effects.electrode.dlvo.*an effect with pair terms"):
        deck_from("two_particles", particles=ONE["particles"], effects=["contact", "drag", WALL])
