"""Campaigns of explicit points (``points:``, for the Fig. 3 triplet): ids, labels, validation, table, figure."""

import json
from pathlib import Path

import pytest
import yaml
from snakemake.utils import validate

from epd.campaign import load_campaign, point_id, read_table, write_table
from epd.campaign.table import rows
from epd.errors import InputError
from epd.scene import scene_from_dict

REPO = Path(__file__).resolve().parents[1]
CONFIG_SCHEMA = REPO / "workflow" / "schemas" / "config.schema.yaml"
TINY = str(REPO / "config" / "scenes" / "tiny.yaml")
#: the tiny campaign's point ids before `points:` existed: the grid campaigns must keep them
TINY_IDS = ["pd12fff9f9766", "p07fb52436cd3", "pa0f278904f52", "p93f783009a22"]


def triplet(**kw):
    spec = {"base_scene": TINY, "seeds": [1, 2, 3],
            "points": [{"label": "stable"},
                       {"label": "flocculated", "suspension.mg_mM": 0.5, "suspension.ph0": 3.0},
                       {"label": "coagulated", "suspension.mg_mM": 8.0}]}
    spec.update(kw)
    return spec


def test_grid_campaign_ids_are_unchanged():
    spec = yaml.safe_load((REPO / "config" / "campaigns" / "tiny.yaml").read_text())["campaigns"]["tiny"]
    c = load_campaign("tiny", spec, workdir=REPO)
    assert [p.id for p in c.points] == TINY_IDS
    assert all(p.label is None for p in c.points) and not c.explicit_points
    assert "label" not in json.dumps(c.manifest()["points"])


def test_points_differ_in_several_keys_and_are_hashed_by_content():
    c = load_campaign("fig3", triplet())
    assert [p.label for p in c.points] == ["stable", "flocculated", "coagulated"] and c.explicit_points
    assert c.axes == ["suspension.mg_mM", "suspension.ph0"]  # the keys any point sets, first seen first
    stable, floc, coag = c.points
    assert stable.axes == {} and floc.axes == {"suspension.mg_mM": 0.5, "suspension.ph0": 3.0}
    assert floc.scene["suspension"] == {"ph0": 3.0, "mg_mM": 0.5}
    assert coag.scene["suspension"]["ph0"] == 4.0  # not set by the point: the base scene's value
    # the id is the scene's content: the point without overrides is the base scene itself
    base = yaml.safe_load(Path(TINY).read_text())
    assert stable.id == point_id(base)
    # a label is a name, not content: relabelling or reordering reruns nothing
    other = triplet(points=[{"label": "c", "suspension.mg_mM": 8.0}, {"label": "s"},
                            {"label": "f", "suspension.ph0": 3.0, "suspension.mg_mM": 0.5}])
    assert {p.id for p in load_campaign("fig3", other).points} == {p.id for p in c.points}
    assert len(c.runs) == 9 and {r.key for r in c.runs} == {"seed1_np1", "seed2_np1", "seed3_np1"}
    # unlabelled points are labelled by position; mpi_points may name a point by label
    c2 = load_campaign("x", triplet(points=[{}, {"suspension.mg_mM": 8.0}], mpi_points=[{"label": "2"}]))
    assert [(p.label, p.tasks) for p in c2.points] == [("1", 1), ("2", 2)]
    man = c.manifest()
    assert [p["label"] for p in man["points"]] == ["stable", "flocculated", "coagulated"]


@pytest.mark.parametrize("spec, match", [
    ({"axes": {"suspension.mg_mM": [1.0]}}, r"either axes .* or points"),
    ({"points": []}, r"points.*non-empty list"),
    ({"points": [{"label": "a"}, {"label": "a", "suspension.mg_mM": 1.0}]}, r"points\[1\].label.*distinct"),
    ({"points": [{"label": "a b"}]}, r"points\[0\].label"),
    ({"points": [{}, {"suspension.mg_mM": 0.02}]}, r"distinct scenes"),  # 0.02 is the base value
    ({"points": [{"suspension.colour": 1}]}, r"point \(label=1, suspension.colour=1\).*unknown key"),
    ({"points": [{"numerics.seed": 3}]}, r"seeds and preset have their own keys"),
    ({"mpi_points": [{"label": "nope"}]}, r"mpi_points"),
])
def test_bad_points_fail_with_one_line_naming_the_key(spec, match):
    with pytest.raises(InputError, match=match) as err:
        load_campaign("fig3", triplet(**spec))
    assert "\n" not in str(err.value) and "campaign fig3" in str(err.value)


def test_config_schema_takes_points_or_axes_not_both():
    config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    config["campaigns"] = {"fig3": triplet()}
    validate(config, schema=str(CONFIG_SCHEMA))
    for bad in ({**triplet(), "axes": {"suspension.mg_mM": [1.0]}}, {k: v for k, v in triplet().items() if k != "points"},
                triplet(points=[{"label": "a b"}]), triplet(points=[{"Suspension": 1}])):
        config["campaigns"] = {"fig3": bad}
        with pytest.raises(Exception):  # noqa: B017 (snakemake's WorkflowError wraps the jsonschema error)
            validate(config, schema=str(CONFIG_SCHEMA))


def test_table_of_points_has_the_label_and_empty_cells_for_unset_keys(tmp_path):
    c = load_campaign("fig3", triplet(seeds=[1]))
    man = c.manifest()
    for p in c.points:
        run = tmp_path / "results/campaigns/fig3/runs" / p.id / "seed1_np1"
        ana = tmp_path / "results/campaigns/fig3/analysis" / p.id / "seed1_np1"
        run.mkdir(parents=True)
        ana.mkdir(parents=True)
        # the resolved scene: the table predicts t_c from it where the run did not coagulate
        scene = scene_from_dict(p.run_scene(1)).to_dict()
        (run / "run.json").write_text(json.dumps({"mpi_ranks": 1, "simulated_time_s": 0.002, "wall_time_s": 1.0,
                                                  "scene": scene}))
        (ana / "analysis.json").write_text(json.dumps({"final": {"state": p.label, "deposit_count": 0},
                                                       "t_c_s": None}))
    rs = rows(man, tmp_path)
    write_table(rs, man["axes"], tmp_path / "t.csv")
    back = read_table(tmp_path / "t.csv")
    assert list(back[0])[:4] == ["point", "label", "suspension.mg_mM", "suspension.ph0"]
    assert [(r["label"], r["suspension.mg_mM"], r["suspension.ph0"], r["state"]) for r in back] == [
        ("stable", None, None, "stable"), ("flocculated", 0.5, 3.0, "flocculated"), ("coagulated", 8.0, None, "coagulated")]
    from epd.campaign.__main__ import main

    (tmp_path / "m.json").write_text(json.dumps(man))
    assert main(["figure", str(tmp_path / "t.csv"), str(tmp_path / "m.json"), "-o", str(tmp_path / "f.png")]) == 0
    assert (tmp_path / "f.png").read_bytes()[:4] == b"\x89PNG"
