"""Campaign specs: axes into points with content-hashed ids, validation, the table and its summary, schemas."""

import json
from pathlib import Path

import jsonschema
import pytest
import yaml
from snakemake.utils import validate

from epd import scene as scene_mod
from epd.campaign import axis_values, finish_run, load_campaign, point_id, summarise, tc_class
from epd.campaign.spec import write_point_scene
from epd.campaign.table import read_table, write_table
from epd.errors import InputError

REPO = Path(__file__).resolve().parents[1]
SCENE_SCHEMA_FILE = REPO / "workflow" / "epd" / "schema" / "scene.schema.json"
CONFIG_SCHEMA = REPO / "workflow" / "schemas" / "config.schema.yaml"


def tiny_spec(**kw):
    spec = {"base_scene": str(REPO / "config" / "scenes" / "tiny.yaml"),
            "axes": {"suspension.mg_mM": [0.02, 3.5], "domain.suspension.fraction": [0.2, 0.3]},
            "seeds": [1, 2]}
    spec.update(kw)
    return spec


def test_scene_json_schema_is_committed_and_accepts_the_shipped_scenes():
    js = scene_mod.json_schema()
    jsonschema.Draft202012Validator.check_schema(js)
    assert json.loads(SCENE_SCHEMA_FILE.read_text()) == js, (
        "regenerate: python -c 'import json,epd.scene as s; print(json.dumps(s.json_schema(), indent=2))' "
        "> workflow/epd/schema/scene.schema.json")
    for name in scene_mod.shipped_scenes():
        jsonschema.validate(yaml.safe_load((scene_mod.SCENES_DIR / f"{name}.yaml").read_text()), js)
    # what the code refuses, the JSON schema refuses too (unknown key, out of range, wrong choice)
    for bad in ({"name": "x", "particles": {"colour": 1}}, {"name": "x", "particles": {"count": 0}},
                {"name": "x", "integrator": "verlet"}, {"name": "x", "effects": ["magic"]}, {"particles": {}}):
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate(bad, js)
        with pytest.raises(InputError):
            scene_mod.scene_from_dict(bad)


def test_axis_values_lists_and_ranges():
    assert axis_values("a", [1, 2]) == [1, 2]
    assert axis_values("a", {"values": [0.5]}) == [0.5]
    assert axis_values("a", {"start": 0.1, "stop": 0.4, "num": 4}) == [0.1, 0.2, 0.3, 0.4]
    assert axis_values("a", {"start": 0.01, "stop": 10, "num": 4, "scale": "log"}) == [0.01, 0.1, 1.0, 10.0]
    with pytest.raises(InputError, match="distinct"):
        axis_values("a", [1, 1])
    with pytest.raises(InputError, match="start and stop > 0"):
        axis_values("a", {"start": 0, "stop": 1, "num": 3, "scale": "log"})


def test_points_grid_ids_and_seeds():
    c = load_campaign("tiny", tiny_spec())
    assert len(c.points) == 4 and len(c.runs) == 8
    assert [p.axes for p in c.points] == [
        {"suspension.mg_mM": 0.02, "domain.suspension.fraction": 0.2},
        {"suspension.mg_mM": 0.02, "domain.suspension.fraction": 0.3},
        {"suspension.mg_mM": 3.5, "domain.suspension.fraction": 0.2},
        {"suspension.mg_mM": 3.5, "domain.suspension.fraction": 0.3}]
    p = c.points[3]
    assert p.scene["suspension"]["mg_mM"] == 3.5 and p.scene["domain"]["suspension"]["fraction"] == 0.3
    assert p.run_scene(2)["numerics"]["seed"] == 2 and "seed" not in p.scene.get("numerics", {})
    assert p.id == point_id(p.scene) and len(p.id) == 13
    assert "numerics.preset" not in json.dumps(p.scene) and "preset" not in p.scene["numerics"]
    # ids depend on content only: the same campaign under another name keeps them
    assert [q.id for q in load_campaign("other", tiny_spec()).points] == [q.id for q in c.points]
    # one axis value changed: only the points with it get new ids
    c2 = load_campaign("tiny", tiny_spec(axes={"suspension.mg_mM": [0.02, 3.5],
                                               "domain.suspension.fraction": [0.2, 0.25]}))
    old, new = {q.id for q in c.points}, {q.id for q in c2.points}
    assert len(old & new) == 2 and all(q.axes["domain.suspension.fraction"] == 0.2 for q in c2.points if q.id in old)
    # a fixed override changes every id
    c3 = load_campaign("tiny", tiny_spec(set={"numerics.state_bins": 3}))
    assert not ({q.id for q in c3.points} & old)


def test_preset_is_written_only_when_given(tmp_path):
    c = load_campaign("tiny", tiny_spec(preset="fast"))
    assert all(p.scene["numerics"]["preset"] == "fast" for p in c.points)
    assert not ({p.id for p in c.points} & {p.id for p in load_campaign("tiny", tiny_spec()).points})


def test_campaign_preset_replaces_the_base_scenes_resolution_keys(tmp_path):
    """The base scene states dt_safety 1, state_bins 2 and callback_interval 200; a campaign that names a
    preset runs at the preset's values of these, except where its own set/axes say otherwise."""
    from epd.presets import PRESETS

    def numerics(spec):
        c = load_campaign("tiny", spec)
        path = write_point_scene(c.points[0].run_scene(1), tmp_path / "s.yaml", c.base_path.parent)
        return scene_mod.load_scene(path).data["numerics"]

    plain = numerics(tiny_spec())
    assert (plain["dt_safety"], plain["state_bins"], plain["callback_interval"]) == (1.0, 2, 200)
    for name, values in PRESETS.items():
        got = numerics(tiny_spec(preset=name))
        assert {k: got[k] for k in values} == values, name
        assert got["contact_softening"] == plain["contact_softening"]  # model choices stay the scene's
    own = numerics(tiny_spec(preset="fast", set={"numerics.dt_safety": 0.7}))
    assert own["dt_safety"] == 0.7 and own["state_bins"] == PRESETS["fast"]["state_bins"]
    with pytest.raises(InputError, match=r"^campaign tiny: preset: .fastest. is not allowed; one of accurate, balanced, fast$"):
        load_campaign("tiny", tiny_spec(preset="fastest"))


def test_mpi_points_get_their_tasks():
    c = load_campaign("tiny", tiny_spec(mpi_points=[{"suspension.mg_mM": 0.02, "domain.suspension.fraction": 0.3}]))
    assert [p.tasks for p in c.points] == [1, 2, 1, 1]
    assert {r.key for r in c.runs if r.point.tasks == 2} == {"seed1_np2", "seed2_np2"}
    with pytest.raises(InputError, match="mpi_points"):
        load_campaign("tiny", tiny_spec(mpi_points=[{"suspension.mg_mM": 7.0}]))


@pytest.mark.parametrize("spec, match", [
    ({"axes": {"suspension.mg_mM": [-1.0]}}, r"campaign tiny: point \(suspension.mg_mM=-1.0\): suspension.mg_mM"),
    ({"axes": {"suspension.colour": [1]}}, r"suspension.colour.*unknown key"),
    ({"axes": {"numerics.seed": [1, 2]}}, r"seeds and preset have their own keys"),
    ({"base_scene": "no_such_scene"}, r"base_scene"),
    ({"seeds": [3, 3]}, r"distinct seeds"),
])
def test_bad_campaigns_fail_with_one_line_naming_the_key(spec, match):
    with pytest.raises(InputError, match=match) as err:
        load_campaign("tiny", tiny_spec(**spec))
    assert "\n" not in str(err.value)


def test_point_scene_is_validated_and_loadable(tmp_path):
    c = load_campaign("tiny", tiny_spec())
    p = c.points[0]
    path = write_point_scene(p.run_scene(7), tmp_path / "s.yaml", c.base_path.parent, ["axis x = 1"])
    s = scene_mod.load_scene(path)
    assert s.data["numerics"]["seed"] == 7 and s.name == f"tiny_{p.id}"
    bad = p.run_scene(7)
    bad["numerics"]["preset"] = "no-such-preset"
    with pytest.raises(InputError, match="numerics.preset"):
        write_point_scene(bad, tmp_path / "b.yaml")
    assert not (tmp_path / "b.yaml").exists()


def test_finish_run_moves_only_completed_runs(tmp_path):
    part = tmp_path / "r.partial"
    part.mkdir()
    (part / "run.json").write_text(json.dumps({"status": "failed"}))
    with pytest.raises(InputError, match="status: completed"):
        finish_run(part, tmp_path / "r")
    assert not (tmp_path / "r").exists()
    (part / "run.json").write_text(json.dumps({"status": "completed"}))
    finish_run(part, tmp_path / "r")
    assert (tmp_path / "r" / "run.json").exists() and not part.exists()


def test_tc_classes_and_replica_summary(tmp_path):
    assert [tc_class(t) for t in (0.5, 9.99, 10.0, 29.0, 31.0, None)] == [
        "t_c < 10 s", "t_c < 10 s", "t_c < 30 s", "t_c < 30 s", "t_c > 30 s", "t_c not reached"]
    axes = ["suspension.mg_mM"]

    def row(pid, x, seed, state, tc):
        return {"point": pid, "suspension.mg_mM": x, "seed": seed, "mpi_ranks": 1, "state": state, "t_c_s": tc,
                "t_c_source": None, "t_c_class": None, "packing_density": None, "psi6": None, "deposit_count": 0, "simulated_time_s": 2.0,
                "wall_time_s": 1.0, "run": "r"}

    rows = [row("pa", 0.1, 1, "stable", None), row("pa", 0.1, 2, "stable", None), row("pa", 0.1, 3, "flocculated", 40.0),
            row("pb", 3.0, 1, "coagulated", 0.02), row("pb", 3.0, 2, "coagulated", 0.04),
            row("pc", 1.0, 1, "stable", None), row("pc", 1.0, 2, "coagulated", 12.0)]
    path = write_table(rows, axes, tmp_path / "t.csv")
    back = read_table(path)
    assert back == rows
    s = {p["point"]: p for p in summarise(back, axes)}
    assert s["pa"]["state"] == "stable" and s["pa"]["state_agreement"] == pytest.approx(2 / 3)
    assert s["pa"]["t_c_s"] is None and s["pa"]["t_c_class"] == "t_c not reached"  # 1 of 3 reached
    assert s["pb"]["t_c_s"] == pytest.approx(0.03) and s["pb"]["t_c_class"] == "t_c < 10 s"
    assert s["pc"]["state"] == "coagulated" and s["pc"]["t_c_class"] == "t_c < 30 s"  # tie: the cautious state


@pytest.mark.parametrize("path", sorted((REPO / "config" / "campaigns").glob("*.yaml")), ids=lambda p: p.stem)
def test_shipped_campaign_configs_validate_and_expand(path):
    config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    extra = yaml.safe_load(path.read_text())
    config.update({k: v for k, v in extra.items() if k != "campaigns"})
    config["campaigns"] = extra["campaigns"]
    validate(config, schema=str(CONFIG_SCHEMA))
    for name, spec in config["campaigns"].items():
        c = load_campaign(name, spec, workdir=REPO)
        assert len(c.runs) == len(c.points) * len(spec["seeds"]) >= 1


def test_config_schema_refuses_unknown_campaign_keys():
    config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    config["campaigns"] = {"x": {**tiny_spec(), "axis": {}}}
    with pytest.raises(Exception, match="axis"):
        validate(config, schema=str(CONFIG_SCHEMA))


def test_phase_diagram_draws_every_state_from_rows(tmp_path):
    from epd.plotting.phase_diagram import plot_phase_diagram

    axes = ["suspension.mg_mM", "domain.suspension.fraction"]
    rows = [{"point": f"p{i}", "suspension.mg_mM": x, "domain.suspension.fraction": y, "seed": 1, "state": st,
             "t_c_s": tc} for i, (x, y, st, tc) in enumerate([(0.02, 0.2, "stable", None), (0.1, 0.2, "flocculated", 20.0),
                                                             (3.5, 0.2, "coagulated", 0.02), (0.5, 0.4, "undetermined", None)])]
    pts = plot_phase_diagram(rows, axes, tmp_path / "d.png", title="t")
    assert [p["t_c_class"] for p in pts] == ["t_c not reached", "t_c < 30 s", "t_c < 10 s", "t_c not reached"]
    assert (tmp_path / "d.png").read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(InputError, match="output"):
        plot_phase_diagram(rows, axes, tmp_path / "d.svg")


def test_scene_job_failure_is_an_exception_with_the_log(tmp_path):
    """The campaign_scene rule's failure must be an Exception: a SystemExit hangs a snakemake `run:` job."""
    from epd.campaign.spec import write_scene_job

    bad = load_campaign("tiny", tiny_spec()).points[0].run_scene(1)
    bad["numerics"]["not_a_key"] = 1
    log = tmp_path / "scene.log"
    with pytest.raises(RuntimeError, match=r"numerics.not_a_key.*\(log .*scene.log\)"):
        write_scene_job(bad, tmp_path / "s.yaml", log)
    assert "numerics.not_a_key" in log.read_text() and not (tmp_path / "s.yaml").exists()


def test_a_point_may_run_fewer_replicas_than_its_campaign(tmp_path):
    """points[i].seeds: a costly point runs a subset of the campaign's seeds; its id is unchanged."""
    from epd.campaign.spec import load_campaign
    from epd.errors import InputError

    spec = {"base_scene": "paper_stable", "seeds": [1, 2, 3],
            "points": [{"label": "cheap"}, {"label": "costly", "suspension.mg_mM": 8.0}]}
    full = load_campaign("c", spec, tmp_path)
    spec["points"][1]["seeds"] = [1]
    part = load_campaign("c", spec, tmp_path)
    assert [p.id for p in part.points] == [p.id for p in full.points]
    assert [(r.point.label, r.seed) for r in part.runs] == [("cheap", 1), ("cheap", 2), ("cheap", 3), ("costly", 1)]
    assert part.manifest()["points"][1]["seeds"] == [1]
    spec["points"][1]["seeds"] = [4]
    with pytest.raises(InputError, match=r"points\[1\]\.seeds"):
        load_campaign("c", spec, tmp_path)


def test_a_run_made_under_other_preset_values_is_refused_by_the_table(tmp_path):
    """A point id hashes its preset's name, not its values: if a preset (or a default) changes, the old
    run must not stand for the new setting. The table compares the scene each run resolved (run.json)
    with what its point scene resolves to now, and names the key, both values and the fix."""
    from epd.campaign.table import rows
    from epd.errors import UserError
    from epd.presets import PRESETS

    c = load_campaign("tiny", tiny_spec(preset="fast"))
    man = c.manifest()
    for run in c.runs:
        scene = write_point_scene(run.point.run_scene(run.seed),
                                  tmp_path / "results/campaigns/tiny/scenes" / run.point.id / f"seed{run.seed}.yaml",
                                  c.base_path.parent)
        folder = tmp_path / "results/campaigns/tiny/runs" / run.point.id / run.key
        folder.mkdir(parents=True)
        resolved = scene_mod.load_scene(scene).to_dict()
        (folder / "run.json").write_text(json.dumps({"status": "completed", "scene": resolved, "mpi_ranks": 1}))
        ana = tmp_path / "results/campaigns/tiny/analysis" / run.point.id / run.key / "analysis.json"
        ana.parent.mkdir(parents=True)
        ana.write_text(json.dumps({"final": {"state": "stable"}, "t_c_s": None}))
    assert len(rows(man, tmp_path)) == len(c.runs)  # current runs pass
    # one run made when fast meant another dt_safety
    stale = tmp_path / "results/campaigns/tiny/runs" / c.runs[2].point.id / c.runs[2].key / "run.json"
    rec = json.loads(stale.read_text())
    rec["scene"]["numerics"]["dt_safety"] = 1.2
    stale.write_text(json.dumps(rec))
    with pytest.raises(UserError) as err:
        rows(man, tmp_path)
    msg = str(err.value)
    assert f"{stale.parent} was made with numerics.dt_safety = 1.2" in msg
    assert f"now resolves it to {PRESETS['fast']['dt_safety']}" in msg and "(preset fast or a default changed since the run)" in msg
    assert "rerun it" in msg and "\n" not in msg
    # a key the recorded scene lacks (added by a later epd, whose default keeps old runs valid) is no difference
    rec["scene"]["numerics"]["dt_safety"] = PRESETS["fast"]["dt_safety"]
    del rec["scene"]["numerics"]["well_resolution_debye"]
    stale.write_text(json.dumps(rec))
    assert len(rows(man, tmp_path)) == len(c.runs)
    # a changed model value is named too (not only preset keys)
    rec["scene"]["particles"]["hamaker_J"] = 1e-20
    stale.write_text(json.dumps(rec))
    with pytest.raises(UserError, match=r"particles.hamaker_J = 1e-20, .* \(a default changed since the run\)"):
        rows(man, tmp_path)


def test_run_priority_orders_points_by_their_estimated_length(tmp_path):
    """Campaign.run_priority: 100 log10(particles x steps / tasks), steps from epd.deck.time_step_plan, which
    is the deck's own (dt_s, n_steps); a scene refused at build gets 0 (its run reports the error)."""
    import math

    from epd.deck import build_deck, time_step_plan
    from epd.scene import scene_from_dict

    spec = {"base_scene": "paper_stable", "seeds": [1], "preset": "balanced",
            "points": [{"label": "stable"}, {"label": "coagulated", "suspension.mg_mM": 8.0},
                       {"label": "longer", "process.duration_s": 6.0},
                       {"label": "refused", "numerics.contact_softening": 1e-12}]}
    c = load_campaign("c", spec, tmp_path)
    prio = {p.label: c.run_priority(p.id) for p in c.points}
    stable = scene_from_dict(c.points[0].run_scene(1))
    deck = build_deck(stable)
    assert time_step_plan(stable) == (deck.dt_s, deck.n_steps)
    assert prio["stable"] == int(100 * math.log10(1 + 300 * deck.n_steps))
    assert prio["longer"] - prio["stable"] == pytest.approx(100 * math.log10(3), abs=1)  # 3x the steps
    assert prio["coagulated"] > prio["longer"]  # its bonded contacts take a time step 20x smaller
    assert prio["refused"] == 0
    # the reason is the one line the run's build stops with (epd plan prints it)
    by_label = {p.label: p.id for p in c.points}
    assert c.refusal(by_label["stable"]) is None and c.run_plan(by_label["refused"]) is None
    with pytest.raises(InputError) as err:
        build_deck(scene_from_dict(c.point(by_label["refused"]).run_scene(1)))
    assert c.refusal(by_label["refused"]) == " ".join(str(err.value).split())
    assert c.refusal(by_label["refused"]).startswith("numerics.contact_softening: 1e-12 is not allowed")
    capped = load_campaign("c", {**spec, "steps": 1000}, tmp_path)
    assert capped.run_priority(capped.points[0].id) == int(100 * math.log10(1 + 300 * 1000))
