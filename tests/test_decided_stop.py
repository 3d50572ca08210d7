"""The decided-stop rule (process.stop: decided, epd.analysis.decided) on real LAMMPS runs and its escape margin.

Tiny 2D scenes (40 particles, 12 x 16 um, a few ms): at 8 mM Mg(OH)2 the felt landscape has no barrier and a
-204 kT contact well (the coagulated paper scene's), at 0.02 mM a barrier of hundreds of kT (stable).
"""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest

from epd.analysis import DepositAnalysis, open_dump
from epd.analysis.bonds import BondClassifier
from epd.analysis.decided import ESCAPE_MARGIN, decide, locked_particles
from epd.analysis.dump import Frame, Interaction
from epd.constants import K_B
from epd.deck import build_deck
from epd.physics import escape
from epd.run import run_deck
from epd.scene import scene_from_dict

TINY = {
    "name": "tiny_decided",
    "particles": {"count": 40},
    "suspension": {"ph0": 4.0, "mg_mM": 8.0},
    "process": {"current_density_mA_cm2": 0.2, "duration_s": 0.006, "stop": "decided"},
    "domain": {"dimension": 2, "size_um": [12.0, 16.0], "suspension": {"y_min_um": 1.0, "fraction": 0.3}},
    "effects": ["van_der_waals", "double_layer", "contact", "drag", "brownian", "drift", "electrolysis", "electrode"],
    "integrator": "brownian",
    "numerics": {"contact_softening": 1.0e-5, "h_min_nm": 2.0, "dt_safety": 1.0, "table_max_points": 60000,
                 "state_bins": 2, "callback_interval": 200, "seed": 7},
    "outputs": {"dump_interval_s": 0.0005, "thermo_interval_s": 0.0005, "restart_interval_s": 0.003},
}


def _scene(**process):
    d = copy.deepcopy(TINY)
    d["process"].update(process)
    return scene_from_dict(d)


def _analyze(folder):
    return DepositAnalysis(open_dump(folder / "dump.lammpstrj")).run()


def _run(tmp_path, name, **process):
    deck = build_deck(_scene(**process))
    res = run_deck(deck, tmp_path / name, progress=False, comm=None, chunk_steps=20000)
    return deck, res, json.loads((tmp_path / name / "run.json").read_text())


@pytest.fixture(scope="module")
def stopped(tmp_path_factory):
    return _run(tmp_path_factory.mktemp("decided"), "stopped")


def test_the_rule_stops_a_coagulating_run_and_run_json_says_why(stopped):
    deck, res, run = stopped
    s = run["stopped"]
    assert run["status"] == "completed" and s["rule"] == "decided"
    assert s["at_step"] == run["steps"] == res.last_step < deck.n_steps
    assert s["at_step"] % 20000 == 0 or s["at_step"] % deck.restart_every == 0  # a chunk end
    assert s["at_time_s"] == pytest.approx(s["at_step"] * deck.dt_s, rel=1e-12)
    assert s["duration_s"] == pytest.approx(0.006, rel=1e-3)
    ev = s["evidence"]
    assert ev["zone_locked_fraction"] >= 0.5 and ev["n_zone"] >= 5 and ev["zone_regime"] == "coagulated"
    # locked bonds sit in the contact well (about -204 kT felt, minus the -1 kT exit): far beyond the margin
    assert ev["shallowest_locked_depth_kT"] > 100
    assert ev["remaining_s"] == pytest.approx(s["duration_s"] - s["at_time_s"], rel=1e-9)
    assert res.stopped == s["reason"]
    # the contact softening the run used and its Hertz overlap under the largest load (the contact limit's)
    ch = run["model_choices"]["contact"]
    assert ch["softening"] == 1e-5 and ch["softening_rule"] == "explicit" and 0 < ch["overlap_m"] < 1e-8


def test_a_stopped_run_keeps_its_state_and_t_c_when_continued(stopped, tmp_path):
    deck, res, run = stopped
    a_stop = _analyze(res.folder)
    _, full, _ = _run(tmp_path, "full", stop="duration")
    a_full = _analyze(full.folder)
    assert full.last_step == deck.n_steps
    assert a_stop.final["state_resolved"] == a_full.final["state_resolved"] == "coagulated"
    # the same trajectory up to the stop (chunking and the rule's reads do not change it): the same t_c
    assert a_stop.t_c_s is not None and a_stop.t_c_s <= run["stopped"]["at_time_s"]
    assert a_full.t_c_s == pytest.approx(a_stop.t_c_s, rel=1e-9)
    k = len(a_stop.results.f_primary) - 1
    assert np.array_equal(a_stop.results.f_primary[:k], a_full.results.f_primary[:k])


def test_a_stable_run_with_the_rule_runs_its_duration(tmp_path):
    d = copy.deepcopy(TINY)
    d["suspension"]["mg_mM"] = 0.02
    d["process"]["duration_s"] = 0.003
    deck = build_deck(scene_from_dict(d))
    res = run_deck(deck, tmp_path / "stable", progress=False, comm=None, chunk_steps=20000)
    run = json.loads((tmp_path / "stable" / "run.json").read_text())
    assert res.last_step == run["steps"] == deck.n_steps
    assert "stopped" in run and run["stopped"] is None and res.stopped is None


def test_without_the_key_a_run_records_no_rule(tmp_path):
    d = copy.deepcopy(TINY)
    d["process"] = {"current_density_mA_cm2": 0.2, "duration_s": 0.0002}
    deck = build_deck(scene_from_dict(d))
    res = run_deck(deck, tmp_path / "plain", progress=False, comm=None)
    run = json.loads((tmp_path / "plain" / "run.json").read_text())
    assert res.last_step == deck.n_steps and "stopped" not in run


def _contact_pairs_frame(gap_m, n_pairs=6):
    """Pairs of 420 nm particles at surface gap ``gap_m``, far from each other, in the coagulated landscape."""
    lr = math.log1p(0.01)  # on the classifier's 1 % grid, so that its landscapes are of exactly this pair
    kappa = math.exp(round(math.log(1 / 1.95e-9) / lr) * lr)
    it = Interaction(radius_m=420e-9, h_min_m=2e-9, zeta_V=0.035, kappa_per_m=kappa, source="scene",
                     pair_effects=(("van_der_waals", ()), ("double_layer", ())), cutoff_h_m=5e-7)
    a = math.exp(round(math.log(420e-9) / lr) * lr)
    pos = []
    for k in range(n_pairs):
        x0, y0 = 3e-6 * k + 1e-6, 5e-6
        pos += [[x0, y0], [x0 + 2 * a + gap_m, y0]]
    return Frame.from_arrays(np.array(pos), a, [0.0, 0.0], [3e-6 * n_pairs, 1e-5], has_cathode=False,
                             interaction=it), it


def test_a_bond_is_locked_exactly_while_its_escape_time_exceeds_the_margin():
    frame, it = _contact_pairs_frame(1e-9)
    cl = BondClassifier()
    bonds = cl.classify(frame)
    e = bonds.energy_kT[0]
    assert e < -150  # the contact well of the 1.95 nm Debye length, no barrier
    locked, depth, _ = locked_particles(frame, cl, 2.0, 1e-3)
    assert locked.all() and depth == pytest.approx(-1.0 - e, rel=1e-6)  # the climb to the -1 kT exit
    # the margin at which the escape time equals margin x remaining: a bond is locked below it, free above
    kT = K_B * it.temperature_K
    from epd.analysis.bonds import felt_potential
    from epd.pair_potential import ParticleState

    a = float(frame.radii_m[0])
    pot = felt_potential(it, ParticleState(a, 0.035, it.kappa_per_m), ParticleState(a, 0.035, it.kappa_per_m))
    hs = np.concatenate([[0.0], np.geomspace(2e-12, 2e-9, 400)])
    f_max = float(np.max(-pot.force(hs)))
    assert f_max == pytest.approx(float(-pot.force(np.array([2e-9]))[0]), rel=1e-6)  # the held force at h_min
    tau_D = escape.ramp_diffusion_time_s(f_max, it.temperature_K, escape.relative_diffusion_m2_s(
        a, a, 1e-3, it.temperature_K))
    assert tau_D == pytest.approx((kT / f_max) ** 2 / (2 * kT / (6 * np.pi * 1e-3 * a)), rel=1e-9)
    ln_tau = float(escape.log_escape_time(depth, tau_D))
    assert ln_tau - math.log(ESCAPE_MARGIN * 2.0) > math.log(1e30)  # locked for any run of seconds
    # the edge: remaining = tau / margin (on the log scale: exp(200 kT) overflows a double)
    margin = 1e300
    edge = math.exp(ln_tau - math.log(margin))
    assert locked_particles(frame, cl, edge * 0.999, 1e-3, margin=margin)[0].all()
    assert not locked_particles(frame, cl, edge * 1.001, 1e-3, margin=margin)[0].any()


def test_shallow_primary_bonds_are_not_locked_and_the_rule_waits():
    # at 40 nm the felt energy is about -15 kT: primary (no barrier, within the contact gap) but not locked
    frame, _ = _contact_pairs_frame(40e-9)
    cl = BondClassifier()
    assert (cl.classify(frame).particle_kind() == 2).all()
    d = decide(frame, 2.0, 1e-3, cl)
    assert not d.decided and "locked fraction 0" in d.reason
    assert decide(_contact_pairs_frame(1e-9)[0], 2.0, 1e-3, BondClassifier()).decided


def test_the_campaign_table_flags_a_run_the_rule_stopped(tmp_path):
    from pathlib import Path

    from epd.campaign import load_campaign, read_table, rows, write_table
    from epd.scene import scene_from_dict

    repo = Path(__file__).resolve().parents[1]
    spec = {"base_scene": str(repo / "config" / "scenes" / "tiny.yaml"), "stop": "decided",
            "axes": {"suspension.mg_mM": [0.02, 8.0]}, "seeds": [1]}
    c = load_campaign("t", spec)
    man = c.manifest()
    for p, stopped in zip(c.points, (None, {"rule": "decided", "at_step": 100000, "at_time_s": 0.0038}), strict=True):
        run = tmp_path / "results/campaigns/t/runs" / p.id / "seed1_np1"
        ana = tmp_path / "results/campaigns/t/analysis" / p.id / "seed1_np1"
        run.mkdir(parents=True)
        ana.mkdir(parents=True)
        t = 0.002 if stopped is None else stopped["at_time_s"]
        # the resolved scene: the table predicts t_c from it where the run did not coagulate
        scene = scene_from_dict(p.run_scene(1)).to_dict()
        (run / "run.json").write_text(json.dumps({"mpi_ranks": 1, "simulated_time_s": t, "wall_time_s": 1.0,
                                                  "stopped": stopped, "scene": scene}))
        (ana / "analysis.json").write_text(json.dumps({"final": {"state_resolved": "stable" if stopped is None
                                                                 else "coagulated"}, "t_c_s": None}))
    write_table(rows(man, tmp_path), man["axes"], tmp_path / "t.csv")
    back = {r["suspension.mg_mM"]: r for r in read_table(tmp_path / "t.csv")}
    assert back[0.02]["stopped_at_s"] is None
    assert back[8.0]["stopped_at_s"] == pytest.approx(0.0038) and back[8.0]["simulated_time_s"] == pytest.approx(0.0038)
