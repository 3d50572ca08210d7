"""The tiny campaign as batch jobs on a real single-node Slurm on loopback (slurm profile).

The fixture starts munge, slurmctld and slurmd with .ci/slurm-up (installing slurm-wlm and munge
from Debian when missing; root needed) and stops them afterwards if it started them. Every run
and analysis is an sbatch job; one point runs as a 2-task MPI job (`srun --mpi=pmi2 -n 2 epd run`,
the plugin's MPI way), and its log.lammps shows both ranks at work: the grid cut across the field
(2 by 1 by 1) and LAMMPS's timer with even particle counts and pair and fix times on both ranks.
The pipeline is bounded by `timeout -k`: a hang fails the test.
Loopback Slurm has no accounting database, so the plugin queries job states with squeue.
"""

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from epd.campaign import load_campaign, read_table
from epd.run.lammps_log import log_timings

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = Path(sys.executable).parent / "snakemake"
SLURM_UP = REPO / ".ci" / "slurm-up"

pytestmark = [pytest.mark.lammps, pytest.mark.slow]


def _slurm_answers() -> bool:
    if shutil.which("sinfo") is None:
        return False
    res = subprocess.run(["timeout", "10", "sinfo", "-h", "-o", "%T"], capture_output=True, text=True)
    return res.returncode == 0 and any(s in res.stdout for s in ("idle", "mixed", "allocated"))


@pytest.fixture(scope="module")
def slurm():
    was_up = _slurm_answers()
    if not was_up:
        if os.geteuid() != 0:
            pytest.skip("no Slurm here and not root: .ci/slurm-up needs root to install and start it")
        res = subprocess.run(["timeout", "-k", "5", "600", str(SLURM_UP)], capture_output=True, text=True)
        assert res.returncode == 0, f".ci/slurm-up failed: {res.stderr[-2000:]}"
        assert _slurm_answers()
    yield
    if not was_up:
        subprocess.run(["timeout", "30", str(SLURM_UP), "--down"], capture_output=True)


def test_tiny_campaign_through_the_slurm_profile_with_an_mpi_point(slurm, tmp_path):
    wd = tmp_path
    (wd / "config" / "scenes").mkdir(parents=True)
    shutil.copy(REPO / "config" / "scenes" / "tiny.yaml", wd / "config" / "scenes" / "tiny.yaml")
    shutil.copy(REPO / "config" / "campaigns" / "tiny.yaml", wd / "tiny.yaml")
    cmd = ["timeout", "-k", "10", "900", str(SNAKEMAKE), "--snakefile", str(REPO / "Snakefile"), "--directory", str(wd),
           "--profile", str(REPO / "workflow" / "profiles" / "slurm"), "--configfile", str(wd / "tiny.yaml"),
           "--slurm-status-command", "squeue", "--slurm-init-seconds-before-status-checks", "2", "--seconds-between-status-checks", "2",
           "--slurm-keep-successful-logs"]
    t0 = time.monotonic()
    res = subprocess.run(cmd, capture_output=True, text=True, cwd=wd)
    out = res.stdout + res.stderr
    print(f"tiny campaign, slurm profile: {time.monotonic() - t0:.1f} s")
    assert res.returncode != 124, "the Slurm pipeline hung (timeout)"
    assert res.returncode == 0, out[-4000:]
    assert "Error in rule" not in out
    # every run and analysis went through sbatch, and Slurm says each job completed
    submitted = [line for line in out.splitlines() if "has been submitted with SLURM jobid" in line]
    assert len(submitted) == 16, out[-3000:]
    jobids = [line.split("SLURM jobid")[1].split()[0].strip("().") for line in submitted]
    jobs = {}
    for j in jobids:
        info = subprocess.run(["scontrol", "-o", "show", "job", j], capture_output=True, text=True).stdout
        fields = dict(kv.split("=", 1) for kv in info.split() if "=" in kv)
        jobs[j] = fields
    assert all(f.get("JobState") == "COMPLETED" for f in jobs.values()), {j: f.get("JobState") for j, f in jobs.items()}
    mpi_jobs = [f for f in jobs.values() if "campaign_run_mpi" in f.get("Comment", "")]
    assert len(mpi_jobs) == 2 and all(f["NumTasks"] == "2" for f in mpi_jobs)
    # the table, and the MPI point really on 2 ranks (run.json and the LAMMPS log)
    spec = yaml.safe_load((wd / "tiny.yaml").read_text())["campaigns"]["tiny"]
    camp = load_campaign("tiny", spec, workdir=wd)
    rows = read_table(wd / "results/campaigns/tiny/table.csv")
    assert len(rows) == 8 and {r["point"] for r in rows} == {p.id for p in camp.points}
    mpi_point = next(p for p in camp.points if p.tasks == 2)
    for seed in (1, 2):
        folder = wd / f"results/campaigns/tiny/runs/{mpi_point.id}/seed{seed}_np2"
        run = json.loads((folder / "run.json").read_text())
        assert run["status"] == "completed" and run["mpi_ranks"] == 2
        log = (folder / "log.lammps").read_text()
        assert "2 MPI tasks" in log and "2 by 1 by 1 MPI processor grid" in log  # no cut along y
        # balanced work (LAMMPS's timer after the last chunk): the particle counts are deterministic (the
        # balance shifts the cut to equal counts); the times are the ranks' wall clocks on a shared machine
        # (a rank without particles would show ~0.01)
        timed = [r for r in log_timings(folder / "log.lammps") if r.sections]
        assert timed and timed[-1].mpi_tasks == 2
        last = timed[-1]
        _, most, least = last.per_rank["Nlocal"]
        spread = {k: last.sections[k][0] / last.sections[k][2] for k in ("Pair", "Modify")}
        print(f"seed {seed}: particles per rank {least:g}..{most:g}, time min/max {spread}")
        assert least / most >= 0.6, f"particles per rank {least:g}..{most:g}"
        assert all(v >= 0.25 for v in spread.values()), spread
    assert sorted(r["mpi_ranks"] for r in rows) == [1] * 6 + [2] * 2
    assert (wd / "results/campaigns/tiny/phase_diagram.png").stat().st_size > 10000
