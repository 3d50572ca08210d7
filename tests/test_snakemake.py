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
    assert (tmp_path / "logs/benchmarks/simulate/two_particles.tsv").read_text().startswith("s\th:m:s")


def test_editing_a_listed_scene_file_reruns_it(tmp_path):
    """A scene in scene_files is an input of its run: an edit reruns it (it used to say "Nothing to be done")."""
    scene = tmp_path / "mine.yaml"
    scene.write_text((REPO / "workflow/epd/scenes/two_particles.yaml").read_text().replace("name: two_particles",
                                                                                           "name: mine"))
    cmd = [str(SNAKEMAKE), "--snakefile", str(REPO / "Snakefile"), "--directory", str(tmp_path),
           "--config", "scenes=[\"mine\"]", f"scene_files={{\"mine\": \"{scene}\"}}", "--cores", "1", "--quiet"]
    res = subprocess.run(["timeout", "-k", "10", "300", *cmd], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr[-3000:]
    scene.write_text(scene.read_text().replace("duration_s: 0.001", "duration_s: 0.0005"))
    res = subprocess.run(["timeout", "-k", "10", "120", *cmd[:-1], "-n"], capture_output=True, text=True)
    out = res.stdout + res.stderr
    assert res.returncode == 0 and "rule simulate:" in out and "Nothing to be done" not in out, out[-2000:]


@pytest.mark.lammps
def test_editing_the_zeta_csv_a_listed_scene_reads_reruns_it(tmp_path):
    """The files a listed scene reads are inputs of its run too: a changed zeta CSV reruns it."""
    csv = tmp_path / "zeta.csv"
    csv.write_text((REPO / "potentials" / "zeta_ZrO2_paper_fig1.csv").read_text())
    scene = tmp_path / "mine.yaml"
    scene.write_text((REPO / "workflow/epd/scenes/two_particles.yaml").read_text().replace(
        "name: two_particles", "name: mine").replace("particles:\n", "particles:\n  zeta_csv: zeta.csv\n"))
    cmd = [str(SNAKEMAKE), "--snakefile", str(REPO / "Snakefile"), "--directory", str(tmp_path),
           "--config", "scenes=[\"mine\"]", f"scene_files={{\"mine\": \"{scene}\"}}", "--cores", "1", "--quiet"]
    res = subprocess.run(["timeout", "-k", "10", "300", *cmd], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr[-3000:]
    run = json.loads((tmp_path / "results/runs/mine/run.json").read_text())
    assert run["inputs"]["particles.zeta_csv"]["path"] == str(csv)
    res = subprocess.run(["timeout", "-k", "10", "120", *cmd[:-1], "-n"], capture_output=True, text=True)
    assert "Nothing to be done" in res.stdout + res.stderr
    csv.write_text(csv.read_text().replace("4.0,35", "4.0,5"))
    res = subprocess.run(["timeout", "-k", "10", "120", *cmd[:-1], "-n"], capture_output=True, text=True)
    out = res.stdout + res.stderr
    assert res.returncode == 0 and "rule simulate:" in out and "Nothing to be done" not in out, out[-2000:]


def test_paper_campaigns_dry_run(tmp_path):
    """`snakemake -n` of the paper campaigns (Fig. 4a-c, machine and cluster resolution) plans every run.

    All six in one call (campaign files merge into one config), so a bad one fails with its name.
    """
    import re

    import yaml

    from epd.campaign import load_campaign

    cfgs = sorted((REPO / "config" / "campaigns").glob("fig4*.yaml"))
    assert [c.stem for c in cfgs] == ["fig4a_cluster", "fig4a_local", "fig4b_cluster", "fig4b_local",
                                      "fig4c_cluster", "fig4c_local"]
    cmd = [str(SNAKEMAKE), "--snakefile", str(REPO / "Snakefile"), "--directory", str(tmp_path),
           "--profile", str(REPO / "workflow" / "profiles" / "local"), "--configfile", *map(str, cfgs),
           "-n", "--quiet", "rules"]
    res = subprocess.run(["timeout", "-k", "10", "240", *cmd], capture_output=True, text=True)
    out = res.stdout + res.stderr
    assert res.returncode == 0, out[-3000:]
    n_runs = 0
    for cfg in cfgs:
        for name, spec in yaml.safe_load(cfg.read_text())["campaigns"].items():
            n_runs += len(load_campaign(name, spec, workdir=REPO).runs)
    planned = {m.group(1): int(m.group(2)) for m in re.finditer(r"^(campaign_\w+)\s+(\d+)$", out, re.M)}
    assert planned["campaign_run"] == planned["campaign_analyze"] == n_runs == 3 * 8 + 135 + 135 + 150
    assert planned["campaign_table"] == planned["campaign_figure"] == 6
