"""Adaptive boundary refinement (epd.campaign.refine): the pure rule on hand-made tables, the ids it adds,
and its count against the full grid on the paper's Fig. 4 boundaries."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from epd.campaign import load_campaign
from epd.campaign.refine import (
    fine_axes_spec,
    parse_refine,
    point_class,
    refine_campaign,
    refine_indices,
)
from epd.errors import InputError

REPO = Path(__file__).resolve().parents[1]


def oracle(shape, fn):
    """Classes of every fine-grid index from fn(index) (what complete runs would say)."""
    return {i: fn(i) for i in np.ndindex(*shape)}


def test_one_boundary_on_a_line_is_bisected_once_per_level():
    # fine 0..8, coarse 0, 4, 8; the class changes between 4 and 5
    r = refine_indices((9,), (0,), 2, oracle((9,), lambda i: "A" if i[0] < 5 else "B"))
    assert sorted(r.indices) == [(0,), (4,), (5,), (6,), (8,)]
    assert r.added == (1, 1) and r.finished
    # nothing differs: nothing added
    r = refine_indices((9,), (0,), 2, oracle((9,), lambda i: "A"))
    assert sorted(r.indices) == [(0,), (4,), (8,)] and r.added == (0, 0)


def test_level_limit_stops_the_bisection():
    cls = oracle((17,), lambda i: "A" if i[0] < 7 else "B")
    assert refine_indices((17,), (0,), 1, {(2 * k,): cls[(k * 2,)] for k in range(9)}).added == (1,)
    # with levels 1 on a fine grid of 9 (coarse 0, 2, ..., 8): one midpoint, at 7's neighbour pair (6, 8)
    r = refine_indices((9,), (0,), 1, oracle((9,), lambda i: "A" if i[0] < 7 else "B"))
    assert sorted(set(r.indices) - {(0,), (2,), (4,), (6,), (8,)}) == [(7,)]
    r3 = refine_indices((17,), (0,), 3, cls)
    assert r3.added == (1, 1, 1)  # one per level, never more than levels along one crossing


def test_two_d_boundary_crossing_refines_along_the_coarse_lines_only():
    shape = (9, 5)  # axis 0: coarse 0, 4, 8; axis 1: coarse 0, 4
    # a tilted boundary: B where i + j >= 6
    cls = oracle(shape, lambda i: "B" if i[0] + i[1] >= 6 else "A")
    r = refine_indices(shape, (0, 1), 2, cls)
    new = set(r.indices) - {(i, j) for i in (0, 4, 8) for j in (0, 4)}
    # row j=0: A at 4, B at 8 -> 6, then (4,6) differ -> 5; row j=4: A at 0, B at 4 -> 2 (B), then (0,2) -> 1
    # column i=4: A at j=0, B at j=4 -> (4,2) (B), then (4,0)-(4,2) -> (4,1) (A)
    assert new == {(6, 0), (5, 0), (2, 4), (1, 4), (4, 2), (4, 1)}
    for i, j in new:  # every new point is on a coarse line (at most one coordinate off the coarse lattice)
        assert (i % 4 == 0) or (j % 4 == 0)
    # the boundary is located to the fine step on each coarse line: the added pairs straddle it
    assert cls[(5, 0)] == "A" and cls[(6, 0)] == "B" and cls[(1, 4)] == "A" and cls[(2, 4)] == "B"
    assert cls[(4, 1)] == "A" and cls[(4, 2)] == "B"
    # refining only axis 0: axis 1 keeps all its values (each a row), every row gets its crossing bisected twice
    r0 = refine_indices(shape, (0,), 2, cls)
    assert {(i, j) for i in (0, 4, 8) for j in range(5)} <= r0.indices and r0.added == (5, 5)


def test_ties_are_their_own_class_and_refined_around():
    assert point_class(["stable", "stable", "coagulated"]) == "stable"
    assert point_class(["stable", "coagulated"]) == "coagulated|stable"
    assert point_class(["undetermined"]) == "undetermined"
    # coarse 0, 2, 4: a tie in the middle differs from both ends, which agree
    cls = oracle((5,), lambda i: "stable")
    cls[(2,)] = point_class(["stable", "coagulated"])
    r = refine_indices((5,), (0,), 1, cls)
    assert sorted(r.indices) == [(0,), (1,), (2,), (3,), (4,)]


def test_undecided_neighbours_wait():
    cls = {(0,): "A", (4,): None, (8,): "B"}  # the middle point's runs are not analysed yet
    r = refine_indices((9,), (0,), 2, cls)
    assert sorted(r.indices) == [(0,), (4,), (8,)] and r.pending == (2, 0) and not r.finished
    cls[(4,)] = "A"
    r = refine_indices((9,), (0,), 2, cls)
    assert (6,) in r.indices and r.pending == (0, 2)  # level 2 waits for the new point (6,)


def test_refine_block_is_checked():
    spec = {"axes": {"a.b": {"start": 1, "stop": 2, "num": 3}, "c.d": [1, 2]}}
    assert parse_refine(spec) is None
    assert parse_refine({**spec, "refine": {"axes": ["a.b"], "levels": 2}}).by == ("state",)
    assert parse_refine({**spec, "refine": {"axes": ["a.b"], "levels": 2, "by": ["state", "tc_class"]}}).by == (
        "state", "tc_class")
    for bad, msg in (({"axes": ["c.d"], "levels": 1}, "range axis"), ({"axes": ["x"], "levels": 1}, "axes of"),
                     ({"axes": ["a.b"], "levels": 0}, "levels"), ({"axes": ["a.b"], "levels": 1, "by": "x"}, "by"),
                     ({"levels": 1}, "range axis")):
        with pytest.raises(InputError, match=msg):
            parse_refine({**spec, "refine": bad})
    fine = fine_axes_spec(spec, parse_refine({**spec, "refine": {"axes": ["a.b"], "levels": 3}}))
    assert fine["a.b"]["num"] == 17 and fine["c.d"] == [1, 2]


def tiny_log_spec(levels=2):
    return {"base_scene": str(REPO / "config" / "scenes" / "tiny.yaml"),
            "axes": {"suspension.mg_mM": {"start": 0.02, "stop": 8.0, "num": 3, "scale": "log"},
                     "domain.suspension.fraction": [0.3]},
            "seeds": [1, 2], "refine": {"axes": ["suspension.mg_mM"], "levels": levels, "by": "state"}}


def fake_results(root: Path, campaign, states: dict):
    """Completed, analysed runs as the pipeline leaves them (run.json + analysis.json), states by point id."""
    for p in campaign.points:
        if p.id not in states:
            continue
        for seed, st in zip(campaign.seeds, states[p.id], strict=True):
            run = root / "results/campaigns" / campaign.name / "runs" / p.id / f"seed{seed}_np1"
            run.mkdir(parents=True)
            (run / "run.json").write_text(json.dumps({"status": "completed"}))
            ana = root / "results/campaigns" / campaign.name / "analysis" / p.id / f"seed{seed}_np1"
            ana.mkdir(parents=True)
            (ana / "analysis.json").write_text(json.dumps({"final": {"state_resolved": st}}))


def test_refined_points_are_the_full_grids_points_log_axis_bisected_in_log(tmp_path):
    spec = tiny_log_spec()
    coarse = load_campaign("t", spec)
    full = load_campaign("t", {**spec, "axes": {**spec["axes"], "suspension.mg_mM": {
        "start": 0.02, "stop": 8.0, "num": 9, "scale": "log"}}})
    r = refine_campaign(coarse, tmp_path)
    assert [p.id for p in r.campaign.points] == [p.id for p in coarse.points]  # nothing decided: the coarse grid
    assert r.refinement.pending == (2, 0) and r.fine_points == 9
    lo, mid, hi = coarse.points
    fake_results(tmp_path, coarse, {lo.id: ["stable", "stable"], mid.id: ["stable", "stable"],
                                    hi.id: ["coagulated", "coagulated"]})
    r = refine_campaign(coarse, tmp_path)
    full_ids = {p.axes["suspension.mg_mM"]: p.id for p in full.points}
    (added,) = [p for p in r.campaign.points if p.id not in {lo.id, mid.id, hi.id}]
    assert added.id == full_ids[added.axes["suspension.mg_mM"]]
    # log bisection: the geometric mean of its neighbours (to the axis' 6 digits)
    assert added.axes["suspension.mg_mM"] == pytest.approx(math.sqrt(mid.axes["suspension.mg_mM"] * 8.0), rel=1e-5)
    assert r.refinement.added == (1, 0) and r.refinement.pending == (0, 2)
    # the added point's runs decide the next level
    fake_results(tmp_path, r.campaign, {added.id: ["coagulated", "stable"]})  # a tie: refined on both sides
    r = refine_campaign(coarse, tmp_path)
    assert r.refinement.added == (1, 2) and len(r.campaign.points) == 6
    assert {p.id for p in r.campaign.points} <= set(full_ids.values())
    assert r.decided == 4 and r.refinement.finished  # the last level adds no more: its points still run


def paper_class(fig, control, fraction):
    """The paper's stated Fig. 4 states (Discussion), with the boundary tilted by the area fraction when
    ``fraction`` is not None (more particles coagulate earlier: +-10 % of the control value over 0.1-0.5)."""
    tilt = 1.0 if fraction is None else 1.0 - 0.5 * (fraction - 0.3)
    if fig == "4a":  # Mg(OH)2 mM: stable < 0.1, flocculated < 2.7, coagulated above
        return "stable" if control < 0.1 * tilt else "flocculated" if control < 2.7 * tilt else "coagulated"
    if fig == "4b":  # initial pH: flocculated < 3, stable < 4.5, coagulated above
        return "flocculated" if control < 3.0 else "stable" if control < 4.5 * tilt else "coagulated"
    # 4c, current density mA/cm2: stable < 0.8, flocculated < 1.3, coagulated above
    return "stable" if control < 0.8 * tilt else "flocculated" if control < 1.3 * tilt else "coagulated"


@pytest.mark.parametrize("fig", ["4a", "4b", "4c"])
@pytest.mark.parametrize("tilted", [False, True])
@pytest.mark.parametrize("both", [False, True])
def test_refinement_cost_on_the_papers_fig4_grids(fig, tilted, both):
    """Runs of a 2-level refinement of the control axis (or both axes) of the cluster grids against the full
    grid at the same resolution, on the paper's stated boundaries (printed: pytest -s)."""
    cfg = yaml.safe_load((REPO / f"config/campaigns/fig{fig}_cluster.yaml").read_text())
    (spec,) = cfg["campaigns"].values()
    control, frac = list(spec["axes"])
    refine = {"axes": [control, frac] if both else [control], "levels": 2, "by": "state"}
    fine = fine_axes_spec(spec, parse_refine({**spec, "refine": refine}))
    xs = load_campaign_values(fine[control])
    ys = load_campaign_values(fine[frac])
    shape = (len(xs), len(ys))
    cls = oracle(shape, lambda i: paper_class(fig, xs[i[0]], ys[i[1]] if tilted else None))
    r = refine_indices(shape, (0, 1) if both else (0,), 2, cls)
    n, full, seeds = len(r.indices), shape[0] * shape[1], len(spec["seeds"])
    coarse = len(xs[::4]) * len(ys[::4] if both else ys)
    print(f"\nFig. {fig} ({'tilted' if tilted else 'paper'} boundary, {'both axes' if both else 'control axis'}): "
          f"coarse {coarse} points, refined {n} "
          f"(added per level {r.added}), full grid {full}: {n * seeds} runs against {full * seeds} "
          f"({n / full:.0%})")
    assert r.finished and n < (0.25 if both else 0.5) * full
    # every boundary crossing of a coarse line is located to the fine step: a differing fine-step pair exists
    rows = range(0, shape[1], 4 if both else 1)
    crossings = [(i, j) for i in range(0, shape[0] - 4, 4) for j in rows if cls[(i, j)] != cls[(i + 4, j)]]
    for i, j in crossings:
        assert any(cls[(k, j)] != cls[(k + 1, j)] and (k, j) in r.indices and (k + 1, j) in r.indices
                   for k in range(i, i + 4))


def load_campaign_values(axis):
    from epd.campaign import axis_values

    return axis_values("x", axis)


def test_epd_plan_refuses_a_bad_refine_block_in_one_line(tmp_path):
    import subprocess
    import sys

    spec = tiny_log_spec()
    spec["refine"]["levels"] = 9
    (tmp_path / "c.yaml").write_text(yaml.safe_dump({"campaigns": {"t": spec}}))
    res = subprocess.run([str(Path(sys.executable).parent / "epd"), "plan", str(tmp_path / "c.yaml"), "--root",
                          str(tmp_path)], capture_output=True, text=True)
    assert res.returncode == 2 and len(res.stderr.strip().splitlines()) == 1, res.stderr
    assert "campaign t: refine.levels" in res.stderr and "1..8" in res.stderr


def test_config_schema_takes_the_refine_block():
    from snakemake.utils import validate

    schema = str(REPO / "workflow" / "schemas" / "config.schema.yaml")
    config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    for by in ("state", ["state", "tc_class"]):
        spec = tiny_log_spec()
        spec["refine"]["by"] = by
        validate({**config, "campaigns": {"t": spec}}, schema=schema)
    for bad in ({"levels": 0}, {"levels": 2, "by": "symbol"}, {"levels": 2, "depth": 3}, {"by": "state"}):
        spec = tiny_log_spec()
        spec["refine"] = bad
        with pytest.raises(Exception, match="refine|levels|symbol|depth"):
            validate({**config, "campaigns": {"t": spec}}, schema=schema)
