"""The tiny campaign through real Snakemake with the local profile (real LAMMPS, real MDAnalysis).

2 x 2 points x 2 seeds of config/campaigns/tiny.yaml, one point on 2 MPI ranks (the venv's mpirun).
Checks the aggregate table against the runs, the figure drawn from it, the report, what an edit
of the base scene or of one axis value reruns, a failed run among good ones, and an interrupted
campaign that reruns only what is missing.
"""

import base64
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from epd.campaign import load_campaign, read_table, summarise, tc_class

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = Path(sys.executable).parent / "snakemake"
PROFILE = REPO / "workflow" / "profiles" / "local"
TIMEOUT_S = 240

pytestmark = [pytest.mark.lammps, pytest.mark.slow]


def workdir_with_tiny(tmp: Path) -> Path:
    """A working directory with copies of the tiny campaign config and its base scene (to edit them)."""
    (tmp / "config" / "scenes").mkdir(parents=True)
    shutil.copy(REPO / "config" / "scenes" / "tiny.yaml", tmp / "config" / "scenes" / "tiny.yaml")
    shutil.copy(REPO / "config" / "campaigns" / "tiny.yaml", tmp / "tiny.yaml")
    return tmp


def snakemake(workdir: Path, *args, configfile="tiny.yaml", timeout=TIMEOUT_S, check=True):
    cmd = ["timeout", "-k", "10", str(timeout), str(SNAKEMAKE), "--snakefile", str(REPO / "Snakefile"),
           "--directory", str(workdir), "--profile", str(PROFILE), "--configfile", str(workdir / configfile), *args]
    res = subprocess.run(cmd, capture_output=True, text=True, cwd=workdir)
    out = res.stdout + res.stderr
    if check:
        assert res.returncode == 0, out[-4000:]
    return res.returncode, out


def job_counts(out: str) -> dict:
    """The 'Job stats' table of a snakemake run or dry run: rule -> count."""
    counts = {}
    if "Job stats:" not in out:
        return counts
    for line in out.split("Job stats:")[1].splitlines()[3:]:
        m = re.match(r"^(\w+)\s+(\d+)$", line.strip())
        if not m:
            break
        if m.group(1) != "total":
            counts[m.group(1)] = int(m.group(2))
    return counts


def runs_to_do(workdir: Path, configfile="tiny.yaml") -> dict:
    _, out = snakemake(workdir, "-n", configfile=configfile)
    c = job_counts(out)
    return {"serial": c.get("campaign_run", 0), "mpi": c.get("campaign_run_mpi", 0)}


@pytest.fixture(scope="module")
def done(tmp_path_factory):
    wd = workdir_with_tiny(tmp_path_factory.mktemp("tiny"))
    t0 = time.monotonic()
    _, out = snakemake(wd)
    print(f"tiny campaign, local profile: {time.monotonic() - t0:.1f} s")
    assert job_counts(out)["campaign_run"] == 6 and job_counts(out)["campaign_run_mpi"] == 2
    return wd


def test_aggregate_table_has_one_row_per_run_from_the_runs(done):
    spec = yaml.safe_load((done / "tiny.yaml").read_text())["campaigns"]["tiny"]
    camp = load_campaign("tiny", spec, workdir=done)
    axes = list(spec["axes"])
    rows = read_table(done / "results/campaigns/tiny/table.csv")
    assert len(rows) == 8
    assert list(rows[0]) == ["point", *axes, "seed", "mpi_ranks", "state", "t_c_s", "t_c_source", "t_c_class",
                             "packing_density", "psi6", "deposit_count", "simulated_time_s", "stopped_at_s", "wall_time_s",
                             "run"]
    assert {(r["point"], r["seed"]) for r in rows} == {(p.id, s) for p in camp.points for s in (1, 2)}
    for r in rows:
        p = camp.point(r["point"])
        assert [r[k] for k in axes] == [p.axes[k] for k in axes]
        run = json.loads((done / r["run"] / "run.json").read_text())
        ana = json.loads((done / "results/campaigns/tiny/analysis" / r["point"] / Path(r["run"]).name
                          / "analysis.json").read_text())
        assert run["status"] == "completed" and run["seed"] == r["seed"]
        assert run["scene"]["suspension"]["mg_mM"] == r["suspension.mg_mM"]
        assert run["scene"]["domain"]["suspension"]["fraction"] == r["domain.suspension.fraction"]
        assert r["mpi_ranks"] == run["mpi_ranks"] == p.tasks
        assert r["state"] == ana["final"]["state"] in ("stable", "flocculated", "coagulated")
        if ana["t_c_s"] is not None:
            assert r["t_c_s"] == pytest.approx(ana["t_c_s"]) and r["t_c_source"] == "simulated"
        else:  # not coagulated in 2 ms: the chemistry's prediction (epd.campaign.tc), the paper's class
            assert r["t_c_source"] == "predicted"
            assert r["t_c_class"] == ("t_c > 30 s" if r["t_c_s"] is None else tc_class(r["t_c_s"]))
        assert r["deposit_count"] == ana["final"]["deposit_count"]
        assert r["simulated_time_s"] == pytest.approx(0.002, rel=1e-3)
        assert r["wall_time_s"] == pytest.approx(run["wall_time_s"]) and r["wall_time_s"] > 0
    # the MPI point really ran on 2 ranks (LAMMPS says so too)
    mpi = [r for r in rows if r["mpi_ranks"] == 2]
    assert len(mpi) == 2
    for r in mpi:
        assert "2 MPI tasks" in (done / r["run"] / "log.lammps").read_text()
    # runs of the same scene with different seeds differ (replicas are replicas)
    seeds = {r["seed"]: r for r in rows if r["point"] == camp.points[0].id}
    d1 = (done / seeds[1]["run"] / "dump.lammpstrj").read_text()
    d2 = (done / seeds[2]["run"] / "dump.lammpstrj").read_text()
    assert d1 != d2
    # nothing left half-done; logs and benchmarks per run
    assert not list((done / "results/campaigns/tiny/runs").glob("*/*.partial"))
    assert len(list((done / "logs/campaigns/tiny/run").glob("*.log"))) == 8
    bench = sorted((done / "logs/benchmarks/campaigns/tiny/run").glob("*.tsv"))
    assert len(bench) == 8 and bench[0].read_text().startswith("s\th:m:s")


def test_figure_is_drawn_from_the_table_and_in_the_report(done):
    png = done / "results/campaigns/tiny/phase_diagram.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    import numpy as np
    from PIL import Image

    with Image.open(png) as im:
        grey = np.asarray(im.convert("L"))
    assert grey.shape[1] > 400 and len(np.unique(grey)) > 10  # drawn, not blank
    rows = read_table(done / "results/campaigns/tiny/table.csv")
    pts = summarise(rows, ["suspension.mg_mM", "domain.suspension.fraction"])
    assert len(pts) == 4 and all(p["replicas"] == 2 for p in pts)
    # nothing to do; a changed table redraws the figure (and nothing else), and the figure changes
    assert runs_to_do(done) == {"serial": 0, "mpi": 0}
    table = done / "results/campaigns/tiny/table.csv"
    text, before = table.read_text(), png.read_bytes()
    try:
        table.write_text(text.replace(",stable,", ",flocculated,").replace(",coagulated,", ",flocculated,"))
        _, out = snakemake(done, "-n")
        assert set(job_counts(out)) == {"campaign_figure", "all"}
        snakemake(done)
        assert png.read_bytes() != before
    finally:
        table.write_text(text)
    snakemake(done)
    _, out = snakemake(done, "--report", str(done / "report.zip"))
    import zipfile

    names = zipfile.ZipFile(done / "report.zip").namelist()
    assert any(n.endswith("phase_diagram.png") for n in names) and any(n.endswith("table.csv") for n in names)


def test_a_run_whose_recorded_scene_is_not_current_stops_the_table(done):
    """A run made under other values than its point scene resolves to now (a preset or a default changed;
    its point id did not) is refused by the table with one line, and nothing is rerun or deleted."""
    rows = read_table(done / "results/campaigns/tiny/table.csv")
    run_json = done / rows[0]["run"] / "run.json"
    text = run_json.read_text()
    rec = json.loads(text)
    now = rec["scene"]["numerics"]["state_merge_tolerance_kT"]
    rec["scene"]["numerics"]["state_merge_tolerance_kT"] = now * 2
    try:
        run_json.write_text(json.dumps(rec))
        rc, out = snakemake(done, "--forcerun", "campaign_table", check=False)
        assert rc != 0
        assert "campaign_run" not in job_counts(out)
        log = (done / "logs/campaigns/tiny/table.log").read_text()
        assert (f"run {rows[0]['run']} was made with numerics.state_merge_tolerance_kT = {now * 2}, "
                f"but its scene") in log and f"now resolves it to {now}" in log and len(log.splitlines()) == 1
        assert run_json.exists()
    finally:
        run_json.write_text(text)
    snakemake(done, "--forcerun", "campaign_table")
    assert len(read_table(done / "results/campaigns/tiny/table.csv")) == 8


def test_editing_the_base_scene_reruns_every_point(done):
    base = done / "config/scenes/tiny.yaml"
    text = base.read_text()
    try:
        base.write_text(text.replace("callback_interval: 200", "callback_interval: 100"))
        assert runs_to_do(done) == {"serial": 6, "mpi": 2}
        base.write_text(text + "# a comment changes nothing\n")
        assert runs_to_do(done) == {"serial": 0, "mpi": 0}
    finally:
        base.write_text(text)


def test_editing_one_axis_value_reruns_only_the_new_points(done):
    spec = yaml.safe_load((done / "tiny.yaml").read_text())
    spec["campaigns"]["tiny"]["axes"]["domain.suspension.fraction"] = [0.2, 0.25]
    spec["campaigns"]["tiny"]["mpi_points"] = [{"suspension.mg_mM": 0.02, "domain.suspension.fraction": 0.2}]
    (done / "edited.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
    # 0.3 -> 0.25: two new points x 2 seeds; the 0.2 points stay (one of them now wants 2 ranks: rerun)
    assert runs_to_do(done, "edited.yaml") == {"serial": 4, "mpi": 2}
    # the order of the axes (x and y of the figure) reruns nothing
    swapped = yaml.safe_load((done / "tiny.yaml").read_text())
    axes = swapped["campaigns"]["tiny"]["axes"]
    swapped["campaigns"]["tiny"]["axes"] = dict(reversed(list(axes.items())))
    (done / "swapped.yaml").write_text(yaml.safe_dump(swapped, sort_keys=False))
    assert runs_to_do(done, "swapped.yaml") == {"serial": 0, "mpi": 0}
    spec["campaigns"]["tiny"].pop("mpi_points")
    (done / "edited.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
    _, out = snakemake(done, "-n", configfile="edited.yaml")
    new = {p.id for p in load_campaign("tiny", spec["campaigns"]["tiny"], workdir=done).points
           if p.axes["domain.suspension.fraction"] == 0.25}
    planned = set(re.findall(r"output: results/campaigns/tiny/runs/(p[0-9a-f]{12})/", out))
    assert planned == new and job_counts(out)["campaign_run"] == 4


def test_a_failed_run_is_reported_while_the_others_go_on(tmp_path):
    wd = workdir_with_tiny(tmp_path)
    spec = yaml.safe_load((wd / "tiny.yaml").read_text())
    c = spec["campaigns"]["tiny"]
    c.pop("mpi_points")
    # 100 table points cannot meet the tolerance: that run stops when its deck is built
    c["axes"] = {"numerics.table_max_points": [100, 60000]}
    c["seeds"] = [1]
    (wd / "broken.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
    rc, out = snakemake(wd, configfile="broken.yaml", check=False)
    assert rc != 0
    camp = load_campaign("tiny", c, workdir=wd)
    bad, good = camp.points
    log = f"logs/campaigns/tiny/run/{bad.id}_seed1_np1.log"
    assert (f"epd campaign tiny: run {bad.id} seed 1 FAILED: scene results/campaigns/tiny/scenes/{bad.id}/seed1.yaml, "
            f"log {log}") in out
    assert "table points" in (wd / log).read_text()
    assert json.loads((wd / f"results/campaigns/tiny/runs/{good.id}/seed1_np1/run.json").read_text())["status"] == (
        "completed")
    assert (wd / f"results/campaigns/tiny/analysis/{good.id}/seed1_np1/analysis.json").exists()
    assert not (wd / f"results/campaigns/tiny/runs/{bad.id}/seed1_np1").exists()  # no outputs of a failed run
    assert not (wd / "results/campaigns/tiny/table.csv").exists()


def test_an_interrupted_campaign_reruns_only_what_is_missing(tmp_path):
    wd = workdir_with_tiny(tmp_path)
    spec = yaml.safe_load((wd / "tiny.yaml").read_text())
    spec["campaigns"]["tiny"]["seeds"] = [1]  # 4 runs (one on 2 ranks) keep the test short
    (wd / "tiny.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
    runs = wd / "results/campaigns/tiny/runs"
    cmd = [str(SNAKEMAKE), "--snakefile", str(REPO / "Snakefile"), "--directory", str(wd), "--profile", str(PROFILE),
           "--configfile", str(wd / "tiny.yaml"), "--cores", "1"]
    proc = subprocess.Popen(cmd, cwd=wd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 180
        while time.monotonic() < deadline and len([p for p in runs.glob("*/seed*_np*") if p.suffix != ".partial"]) < 2:
            assert proc.poll() is None, "the campaign ended before it could be interrupted"
            time.sleep(0.2)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the hardest interruption: no clean-up by snakemake
        proc.wait(30)
    # a run folder whose job snakemake had not yet recorded as complete is marked incomplete: rerun, rightly
    incomplete = {base64.b64decode(m.name).decode() for m in (wd / ".snakemake/incomplete").glob("*")}
    finished = {p: (p / "run.json").stat().st_mtime_ns for p in runs.glob("*/seed*_np*")
                if p.suffix != ".partial" and str(p.relative_to(wd)) not in incomplete}
    assert 1 <= len(finished) < 4
    snakemake(wd, "--unlock")  # a killed snakemake leaves its lock (Ctrl-C would not): the documented way
    _, out = snakemake(wd)
    c = job_counts(out)
    assert c.get("campaign_run", 0) + c.get("campaign_run_mpi", 0) == 4 - len(finished)
    for p, mtime in finished.items():
        assert (p / "run.json").stat().st_mtime_ns == mtime, f"{p} was redone"
    assert len(read_table(wd / "results/campaigns/tiny/table.csv")) == 4
    assert not list(runs.glob("*/*.partial"))


def test_the_longest_runs_start_first(tmp_path):
    """With more runs than cores Snakemake starts them by priority (Campaign.run_priority, the estimated
    atom-steps per task): four points listed shortest first run longest first on one core (by chance: 1 in 24)."""
    wd = workdir_with_tiny(tmp_path)
    points = [{"label": label, "process.duration_s": t} for label, t in (("short", 0.001), ("mid", 0.002),
                                                                          ("long", 0.004), ("longest", 0.006))]
    cfg = {"scenes": [], "campaigns": {"order": {"base_scene": "config/scenes/tiny.yaml", "seeds": [1],
                                                 "points": points,
                                                 "resources": {"run": {"runtime_min": 10, "mem_mb": 500}}}}}
    (wd / "order.yaml").write_text(yaml.safe_dump(cfg))
    _, out = snakemake(wd, "--cores", "1", configfile="order.yaml")
    manifest = json.loads((wd / "results" / "campaigns" / "order" / "manifest.json").read_text())
    label = {p["id"]: p["label"] for p in manifest["points"]}
    started = re.findall(r"rule campaign_run:\s*\n(?:.*\n)*?\s*wildcards: campaign=order, point=(p[0-9a-f]+), seed=1",
                         out)
    assert [label[p] for p in started] == ["longest", "long", "mid", "short"], out[-3000:]


def test_plan_says_what_is_done_what_is_left_and_which_folders_are_no_longer_points(done):
    """`epd plan`: after the campaign nothing is left; with one axis value changed, the new points' runs are
    left at their decks' atom-steps times the ns per atom-step the campaign's completed runs took, and the
    old points' folders are named (and kept)."""
    epd = [str(Path(sys.executable).parent / "epd"), "plan", "--root", str(done), "--cores", "2"]
    out = subprocess.run(epd + [str(done / "tiny.yaml")], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "campaign tiny: 8 runs, 8 done" in out.stdout and "nothing left to run" in out.stdout
    assert "no longer points" not in out.stdout

    spec = yaml.safe_load((done / "tiny.yaml").read_text())
    spec["campaigns"]["tiny"]["axes"]["domain.suspension.fraction"] = [0.2, 0.25]
    spec["campaigns"]["tiny"].pop("mpi_points")  # it named a 0.3 point
    (done / "plan_edited.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
    out = subprocess.run(epd + [str(done / "plan_edited.yaml")], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "campaign tiny: 8 runs, 4 done" in out.stdout
    old = load_campaign("tiny", yaml.safe_load((done / "tiny.yaml").read_text())["campaigns"]["tiny"], workdir=done)
    new = load_campaign("tiny", spec["campaigns"]["tiny"], workdir=done)
    gone = sorted({p.id for p in old.points} - {p.id for p in new.points})
    assert len(gone) == 2 and f"2 point folders under {done}/results/campaigns/tiny/runs are no longer" in out.stdout
    assert ", ".join(gone) in out.stdout and all((done / "results/campaigns/tiny/runs" / g).is_dir() for g in gone)
    # the rate: total loop wall over total atom-steps of the campaign's completed single-task runs
    runs = [json.loads(m.read_text()) for m in (done / "results/campaigns/tiny/runs").glob("p*/seed*_np1/run.json")]
    ns = 1e9 * sum(r["wall_time_s"] for r in runs) / sum(r["natoms"] * r["steps"] for r in runs)
    left = 0.0
    for p in new.points:
        plan = new.run_plan(p.id)
        assert plan.particles == 30 and plan.steps == math.ceil(0.002 / plan.dt_s - 1e-9)
        line = next(ln for ln in out.stdout.splitlines() if ln.strip().startswith(p.id))
        assert f"{plan.atom_steps:.3g}" in line
        if p.axes["domain.suspension.fraction"] == 0.25:
            assert f"{ns:.0f} (campaign)" in line and " 2    0 " in line
            left += 2 * plan.atom_steps * ns * 1e-9
    m = re.search(r"CPU left: ([0-9.]+) (s|min)", out.stdout)
    assert m and float(m.group(1)) * (60 if m.group(2) == "min" else 1) == pytest.approx(left, rel=0.05, abs=0.6)
