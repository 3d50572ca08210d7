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
