"""Adaptive boundary refinement through real Snakemake (real LAMMPS, real analysis), by repeated invocations.

The tiny campaign's scene over the current density 0.2, 1.0, 1.8 mA/cm2 (coarse), 2 levels by t_c class, one
seed: the 2 ms runs do not coagulate, so each run's t_c is the chemistry's prediction from the scene it
recorded; the classes (t_c > 30 s at 0.2, < 10 s at 1.0 and 1.8) put one boundary in the first coarse
interval. Invocation 1 runs the coarse grid, 2 adds its midpoint (0.6: t_c < 30 s), 3 bisects both halves
(0.4 and 0.8) and 4 finds nothing to do: the level limit stops it although 0.4 | 0.6 | 0.8 still differ.
6 runs where the full grid at the same resolution has 9.
"""

import re
import shutil
import sys
from pathlib import Path

import pytest
import yaml

from epd.campaign import load_campaign, read_table

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = Path(sys.executable).parent / "snakemake"
PROFILE = REPO / "workflow" / "profiles" / "local"

pytestmark = [pytest.mark.lammps, pytest.mark.slow]

SPEC = {"description": "refinement test", "base_scene": "config/scenes/tiny.yaml",
        "axes": {"process.current_density_mA_cm2": {"start": 0.2, "stop": 1.8, "num": 3},
                 "domain.suspension.fraction": [0.3]},
        "seeds": [1], "refine": {"axes": ["process.current_density_mA_cm2"], "levels": 2, "by": "tc_class"},
        "resources": {"run": {"runtime_min": 10, "mem_mb": 500}}}


def snakemake(wd: Path, *args):
    import subprocess

    cmd = ["timeout", "-k", "10", "300", str(SNAKEMAKE), "--snakefile", str(REPO / "Snakefile"), "--directory",
           str(wd), "--profile", str(PROFILE), "--configfile", str(wd / "refine.yaml"), *args]
    res = subprocess.run(cmd, capture_output=True, text=True, cwd=wd)
    assert res.returncode == 0, (res.stdout + res.stderr)[-4000:]
    return res.stdout + res.stderr


def runs_done(wd: Path) -> set[float]:
    rows = read_table(wd / "results/campaigns/refine/table.csv")
    return {r["process.current_density_mA_cm2"] for r in rows}


def test_refinement_adds_only_boundary_points_and_stops_at_the_level_limit(tmp_path):
    (tmp_path / "config" / "scenes").mkdir(parents=True)
    shutil.copy(REPO / "config" / "scenes" / "tiny.yaml", tmp_path / "config" / "scenes" / "tiny.yaml")
    (tmp_path / "refine.yaml").write_text(yaml.safe_dump({"scenes": [], "campaigns": {"refine": SPEC}}))
    launched = []
    for _ in range(3):
        out = snakemake(tmp_path)
        launched.append(len(re.findall(r"rule campaign_run:", out)))
    assert launched == [3, 1, 2]
    assert "Nothing to be done" in snakemake(tmp_path, "-n")
    assert runs_done(tmp_path) == {0.2, 0.4, 0.6, 0.8, 1.0, 1.8}
    # the added points are the full grid's points (same content-hashed ids): a full grid would reuse all 6 runs
    full = {**SPEC, "axes": {**SPEC["axes"], "process.current_density_mA_cm2": {"start": 0.2, "stop": 1.8, "num": 9}}}
    full.pop("refine")
    full_ids = {p.id for p in load_campaign("refine", full, workdir=tmp_path).points}
    rows = read_table(tmp_path / "results/campaigns/refine/table.csv")
    assert {r["point"] for r in rows} <= full_ids and len(rows) == 6 and len(full_ids) == 9
    # every t_c predicted (2 ms runs do not coagulate), the classes that drove the refinement
    cls = {r["process.current_density_mA_cm2"]: r["t_c_class"] for r in rows}
    assert all(r["t_c_source"] == "predicted" for r in rows)
    # each point's prediction is stored once, under its key (epd.campaign.tc)
    stored = sorted(p.stem for p in (tmp_path / "results/campaigns/refine/predicted_tc").glob("p*.json"))
    assert stored == sorted(r["point"] for r in rows)
    assert cls == {0.2: "t_c > 30 s", 0.4: "t_c > 30 s", 0.6: "t_c < 30 s", 0.8: "t_c < 10 s", 1.0: "t_c < 10 s",
                   1.8: "t_c < 10 s"}
    # epd plan says where it stands
    import subprocess

    plan = subprocess.run([str(Path(sys.executable).parent / "epd"), "plan", str(tmp_path / "refine.yaml"), "--root",
                           str(tmp_path), "--ns-per-atom-step", "150"], capture_output=True, text=True, cwd=tmp_path)
    assert plan.returncode == 0, plan.stderr
    assert "6 points now (3 coarse + 3 added; per level [1, 2]), 6 decided; finished" in plan.stdout
    assert "the full grid at the same resolution has 9 points" in plan.stdout
