"""The campaign table's t_c columns (epd.campaign.tc): simulated where the run coagulated, else predicted."""

import math

import pytest

from epd.campaign.table import read_table, summarise, write_table
from epd.campaign.tc import tc_columns
from epd.predicted_tc import predict_tc
from epd.scene import load_scene, scene_from_dict


def run_of(j_mA_cm2):
    d = load_scene("paper_stable").to_dict()
    d["process"]["current_density_mA_cm2"] = j_mA_cm2
    return {"scene": scene_from_dict(d).to_dict()}


def test_simulated_wins_else_predicted_with_the_papers_classes():
    cache: dict = {}
    assert tc_columns(run_of(0.8), 0.004, cache, "p1") == {"t_c_s": 0.004, "t_c_source": "simulated",
                                                           "t_c_class": "t_c < 10 s"}
    assert cache == {}  # a simulated t_c needs no prediction
    col = tc_columns(run_of(0.8), None, cache, "p1")
    expected = predict_tc(scene_from_dict(run_of(0.8)["scene"])).t_c_s
    assert col["t_c_source"] == "predicted" and col["t_c_s"] == pytest.approx(expected, rel=1e-9)
    assert 1.0 < col["t_c_s"] < 10.0 and col["t_c_class"] == "t_c < 10 s"
    assert list(cache) == ["p1"]
    # 0.2 mA/cm2 at pH 4 keeps its barrier past the 60 s horizon: no value, the paper's slowest class
    slow = tc_columns(run_of(0.2), None, cache, "p2")
    assert slow == {"t_c_s": None, "t_c_source": "predicted", "t_c_class": "t_c > 30 s"}


def test_table_round_trip_and_summary_of_predicted_times(tmp_path):
    axes = ["process.current_density_mA_cm2"]

    def row(pid, x, seed, tc, src, cls):
        return {"point": pid, axes[0]: x, "seed": seed, "mpi_ranks": 1, "state": "stable", "t_c_s": tc,
                "t_c_source": src, "t_c_class": cls, "packing_density": None, "psi6": None, "deposit_count": 0,
                "simulated_time_s": 2.0, "wall_time_s": 1.0, "run": "r"}

    rows = [row("pa", 0.2, 1, None, "predicted", "t_c > 30 s"), row("pa", 0.2, 2, None, "predicted", "t_c > 30 s"),
            row("pb", 0.8, 1, 5.6, "predicted", "t_c < 10 s"), row("pb", 0.8, 2, 0.9, "simulated", "t_c < 10 s"),
            row("pc", 0.4, 1, 21.9, "predicted", "t_c < 30 s"), row("pc", 0.4, 2, None, "predicted", "t_c > 30 s")]
    back = read_table(write_table(rows, axes, tmp_path / "t.csv"))
    assert back == rows
    s = {p["point"]: p for p in summarise(back, axes)}
    assert s["pa"]["t_c_s"] is None and s["pa"]["t_c_class"] == "t_c > 30 s"  # beyond the horizon: > 30 s
    assert s["pb"]["t_c_s"] == pytest.approx(0.5 * (5.6 + 0.9)) and s["pb"]["t_c_class"] == "t_c < 10 s"
    # median of 21.9 and +inf: +inf, the slow class
    assert s["pc"]["t_c_class"] == "t_c > 30 s" and not math.isnan(s["pc"]["state_agreement"])


def test_validation_on_committed_summaries(tmp_path):
    """epd.report.tc_validation on three committed points: the equilibrium closure at 0.2 mA/cm2 (coagulated at
    0.19 s in both runs), pH 4 at 0.2 mA/cm2 under the paper's closure (stable for 2 s, barrier past 60 s) and
    pH0 5.5 (coagulated at 0.16 s: later than the continuous chemistry, as its state bins say)."""
    import shutil
    from pathlib import Path

    from epd.report.tc_validation import format_validation, validate

    data = Path(__file__).resolve().parents[1] / "docs/reproduction/data/runs"
    for camp, pid in (("closures", "p2216dd2679d8"), ("fig4c", "p14361bde74dd"), ("fig4b", "p965a2a808fa8")):
        shutil.copytree(data / camp / pid, tmp_path / camp / pid)
    res = validate(tmp_path)
    f = res["figures"]
    assert f["runs"] == 6 and f["runs_with_both"] == 4 and f["runs_not_coagulated"] == 2
    assert f["not_coagulated_predicted_later"] == 2 == f["not_coagulated_binned_later"]
    # pH0 5.5: the continuous chemistry loses the barrier at 0.083 s, but the run's particles keep a 13 kT
    # barrier in their second state bin until the zone enters the third, at 0.158 s: the simulated 0.156-0.159 s
    (ph55,) = [p for p in res["points"] if p["campaign"] == "fig4b"]
    assert ph55["predicted_s"] == pytest.approx(0.0833, rel=0.01)
    assert ph55["binned_s"] == pytest.approx(0.158, rel=0.01)
    assert all(r["simulated_s"] == pytest.approx(ph55["binned_s"], rel=0.03) for r in ph55["runs"])
    (eq,) = [p for p in res["points"] if p["campaign"] == "closures"]
    sims = [r["simulated_s"] for r in eq["runs"]]
    assert sims == pytest.approx([0.1921, 0.1897], abs=1e-3)
    assert eq["predicted_s"] == pytest.approx(0.203, rel=0.01)  # within 7 % of the simulated
    assert sorted(round(r, 2) for r in f["ratios_predicted_over_simulated"]) == [0.52, 0.54, 1.06, 1.07]
    assert "runs without a simulated t_c: predicted later than their duration 2, earlier 0" in format_validation(res)


def test_predictions_are_stored_by_what_decided_them(tmp_path, monkeypatch):
    import json

    import epd.predicted_tc as ptc
    from epd.campaign.tc import predicted_for_run, prediction_key

    run = run_of(0.8)
    first = predicted_for_run(run, {}, "p1", tmp_path)
    stored = json.loads((tmp_path / "p1.json").read_text())
    assert stored == {"key": prediction_key(run["scene"]), "t_c_s": pytest.approx(first, rel=1e-12)}
    # another seed is the same chemistry: read back, not recomputed
    seeded = {"scene": {**run["scene"], "numerics": {**run["scene"]["numerics"], "seed": 7}}}

    def refuse(*a, **k):
        raise AssertionError("recomputed")

    monkeypatch.setattr(ptc, "predict_tc", refuse)
    assert predicted_for_run(seeded, {}, "p1", tmp_path) == first
    # a file whose key is not this scene's is not used
    other = run_of(1.3)
    with pytest.raises(AssertionError, match="recomputed"):
        predicted_for_run(other, {}, "p1", tmp_path)
    monkeypatch.undo()
    assert predicted_for_run(other, {}, "p1", tmp_path) < first
    assert json.loads((tmp_path / "p1.json").read_text())["key"] == prediction_key(other["scene"])
