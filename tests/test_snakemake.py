"""The Snakefile runs and analyses scenes with real Snakemake (local executor)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = Path(sys.executable).parent / "snakemake"


@pytest.mark.lammps
def test_pipeline_runs_and_analyses_a_scene(tmp_path):
    cmd = [str(SNAKEMAKE), "--snakefile", str(REPO / "Snakefile"), "--directory", str(tmp_path),
           "--configfile", str(REPO / "config" / "config.yaml"), "--config", "scenes=[\"two_particles\"]",
           "--cores", "1", "--quiet", "all"]
    res = subprocess.run(["timeout", "-k", "10", "300", *cmd], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr[-3000:]
    run = json.loads((tmp_path / "results/runs/two_particles/run.json").read_text())
    assert run["status"] == "completed" and run["scene_name"] == "two_particles"
    ana = json.loads((tmp_path / "results/analysis/two_particles/analysis.json").read_text())
    assert ana["final"]["time_s"] == pytest.approx(run["simulated_time_s"], rel=1e-3)
    assert (tmp_path / "logs/simulate/two_particles.log").exists()
    # a second call has nothing to do
    res2 = subprocess.run(["timeout", "-k", "10", "120", *cmd[:-2], "-n", "all"], capture_output=True, text=True)
    assert res2.returncode == 0 and "Nothing to be done" in (res2.stdout + res2.stderr)


@pytest.mark.parametrize("campaign", sorted(p.stem for p in (REPO / "config" / "campaigns").glob("fig4*.yaml")))
def test_paper_campaigns_dry_run(campaign, tmp_path):
    """`snakemake -n` of each paper campaign (Fig. 4a-c, machine and cluster resolution) plans every run."""
    import yaml

    from epd.campaign import load_campaign

    cfg = REPO / "config" / "campaigns" / f"{campaign}.yaml"
    cmd = [str(SNAKEMAKE), "--snakefile", str(REPO / "Snakefile"), "--directory", str(tmp_path),
           "--profile", str(REPO / "workflow" / "profiles" / "local"), "--configfile", str(cfg), "-n", "--quiet", "rules"]
    res = subprocess.run(["timeout", "-k", "10", "120", *cmd], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr[-3000:]
    (name, spec), = yaml.safe_load(cfg.read_text())["campaigns"].items()
    n_runs = len(load_campaign(name, spec, workdir=REPO).runs)
    out = res.stdout + res.stderr
    import re

    planned = re.search(r"^campaign_run\s+(\d+)$", out, re.M)
    assert planned and int(planned.group(1)) == n_runs >= 8, out[-2000:]
    assert "campaign_figure" in out and "campaign_table" in out
