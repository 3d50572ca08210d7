"""The catalogue of issue 8 through the real CLI: for each bad input or misuse, the exit code, one line on
stderr naming the cause (never a traceback), and no file that existed before changed.

The runs themselves (interrupts, busy folders, full disks) are in test_signals and test_run_folder; this
file drives every command with the inputs a careful user tried, one subprocess each.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

EPD = [sys.executable, "-m", "epd.cli"]
SCENES = Path(__file__).resolve().parents[1] / "workflow" / "epd" / "scenes"


def _epd(*args, env=None, timeout=120, cwd=None):
    return subprocess.run([*EPD, *map(str, args)], capture_output=True, text=True, timeout=timeout, check=False,
                          env={**os.environ, **(env or {})}, cwd=cwd)


def _snapshot(root: Path) -> dict:
    return {str(p.relative_to(root)): (p.stat().st_size, p.stat().st_mtime_ns, p.read_bytes()[:4096])
            for p in sorted(root.rglob("*")) if p.is_file() and p.name != ".epd.lock"}


def _scene_text(name: str) -> str:
    return (SCENES / f"{name}.yaml").read_text()


def _scene_data(name: str) -> dict:
    return yaml.safe_load(_scene_text(name))


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    """A finished run, a deck folder, bad scene and data files, and a plain file."""
    w = tmp_path_factory.mktemp("catalogue")
    proc = _epd("run", "two_particles", "-o", w / "run", "--steps", "100", "--no-progress")
    assert proc.returncode == 0, proc.stderr
    shutil.copytree(w / "run", w / "run_corrupt")
    meta = json.loads((w / "run_corrupt" / "run.json").read_text())
    restart = w / "run_corrupt" / meta["last_restart"]
    data = restart.read_bytes()
    restart.write_bytes(data[:500] + os.urandom(300) + data[800:])  # a few hundred corrupted bytes
    shutil.copytree(w / "run", w / "run_garbage")
    (w / "run_garbage" / "run.json").write_text("{garbage")
    (w / "a_file").write_text("not a folder\n")
    (w / "binary.yaml").write_bytes(bytes(range(256)) * 20)
    (w / "zeta.csv").write_bytes(b"\x89PNG\r\n\x1a\n" + os.urandom(500))
    two = _scene_text("two_particles")
    (w / "binary_zeta.yaml").write_text(two.replace("particles:", f"particles:\n  zeta_csv: {w / 'zeta.csv'}", 1))
    (w / "duplicate.yaml").write_text(two + "\nprocess: {current_density_mA_cm2: 5.0, duration_s: 0.001}\n")
    laughs = 'lol0: &l0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]\n'
    for i in range(1, 10):
        laughs += f"lol{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * 9) + "]\n"
    (w / "laughs.yaml").write_text(laughs + "name: bomb\ndescription: *l9\n")
    (w / "long_value.yaml").write_text(two.replace("name: two_particles", "name: " + "x" * 200_000, 1))
    (w / "huge.yaml").write_text(two + "\n# " + "y" * 30_000_000 + "\n")
    # variants of the default scene built from its data, so they keep saying the one thing they test
    radius5um = _scene_data("default")
    radius5um["particles"]["size_classes"] = [{"radius_nm": 5000, "fraction": 1.0}]
    radius5um["domain"]["size_um"] = [40.0, 60.0]  # wide enough for 5 um particles: y_min_um is what is wrong
    (w / "radius5um.yaml").write_text(yaml.safe_dump(radius5um))
    tolerance = _scene_data("default")
    tolerance["numerics"].update(table_tolerance=0.001, table_max_points=1000)
    (w / "tolerance.yaml").write_text(yaml.safe_dump(tolerance))
    shutil.copy(Path(__file__).resolve().parents[1] / "config" / "campaigns" / "tiny.yaml", w / "campaigns.yaml")
    (w / "empty.lammpstrj").write_text("")
    (w / "notadump.lammpstrj").write_text("hello\nworld\n")
    shutil.copy(w / "binary.yaml", w / "binary.lammpstrj")
    nan = (w / "run" / "dump.lammpstrj").read_text().splitlines()
    nan[-1] = " ".join(["nan" if i in (2, 3) else v for i, v in enumerate(nan[-1].split())])
    (w / "nan.lammpstrj").write_text("\n".join(nan) + "\n")
    return w


@pytest.fixture(scope="module")
def read_only(tmp_path_factory):
    mnt = tmp_path_factory.mktemp("ro")
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m,ro", "tmpfs", str(mnt)], capture_output=True,
                          text=True, check=False)
    if proc.returncode != 0:
        pytest.skip(f"cannot mount a read-only tmpfs here (needs root): {proc.stderr.strip()[:200]}")
    yield mnt
    subprocess.run(["umount", "-l", str(mnt)], check=False)


# (id, argv with {w} for the work folder, exit code, words the line must contain)
CASES = [
    # a run folder belongs to one run
    ("rerun-into-finished", ["run", "two_particles", "-o", "{w}/run"], 2, ["holds run", "--resume", "--overwrite"]),
    ("shorter-rerun-other-scene", ["run", "drift", "-o", "{w}/run", "--steps", "10"], 2, ["holds run"]),
    ("deck-over-run-folder", ["deck", "drift", "-o", "{w}/run"], 2, ["is a run folder"]),
    ("deck-over-run-folder-overwrite", ["deck", "drift", "-o", "{w}/run", "--overwrite"], 2, ["is a run folder"]),
    ("resume-corrupted-restart", ["run", "--resume", "{w}/run_corrupt"], 2, ["corrupted"]),
    ("resume-garbage-run-json", ["run", "--resume", "{w}/run_garbage"], 2, ["run.json cannot be read"]),
    ("resume-not-a-run", ["run", "--resume", "{w}/nothing"], 2, ["--resume", "run folder"]),
    ("resume-with-overwrite", ["run", "--resume", "{w}/run", "--overwrite"], 2, ["--overwrite"]),
    # bounded inputs
    ("steps-huge", ["run", "two_particles", "-o", "{w}/new", "--steps", "99999999999999999999"], 2, ["--steps"]),
    ("steps-zero", ["run", "two_particles", "-o", "{w}/new", "--steps", "0"], 2, ["--steps"]),
    ("steps-not-int", ["run", "two_particles", "-o", "{w}/new", "--steps", "abc"], 2, ["--steps", "invalid int"]),
    ("np-zero", ["run", "two_particles", "-o", "{w}/new", "--np", "0"], 2, ["--np"]),
    ("np-huge", ["run", "two_particles", "-o", "{w}/new", "--np", "1000000"], 2, ["--np"]),
    ("billion-laughs", ["run", "{w}/laughs.yaml", "-o", "{w}/new"], 2, ["aliases"]),
    ("duplicate-key", ["run", "{w}/duplicate.yaml", "-o", "{w}/new"], 2, ["duplicate key 'process'"]),
    ("long-value", ["deck", "{w}/long_value.yaml", "-o", "{w}/new"], 2, ["name", "200000 chars"]),
    ("huge-file", ["deck", "{w}/huge.yaml", "-o", "{w}/new"], 2, ["scene", "at most"]),
    # files that are not what they claim
    ("binary-scene", ["run", "{w}/binary.yaml", "-o", "{w}/new"], 2, ["binary"]),
    ("binary-zeta-csv", ["deck", "{w}/binary_zeta.yaml", "-o", "{w}/new"], 2, ["particles.zeta_csv", "binary"]),
    ("radius-5um", ["deck", "{w}/radius5um.yaml", "-o", "{w}/new"], 2, ["domain.suspension.y_min_um"]),
    ("table-tolerance", ["deck", "{w}/tolerance.yaml", "-o", "{w}/new"], 2,
     ["numerics.table_tolerance", "against 5.00e-04 = the tolerance over 2 table levels"]),
    # -o at a file or /dev/null
    ("run-o-file", ["run", "two_particles", "-o", "{w}/a_file"], 2, ["is a file"]),
    ("deck-o-file", ["deck", "two_particles", "-o", "{w}/a_file"], 2, ["is a file"]),
    ("analyze-o-file", ["analyze", "{w}/run/dump.lammpstrj", "-o", "{w}/a_file"], 2, ["a_file"]),
    ("run-o-devnull", ["run", "two_particles", "-o", "/dev/null"], 2, ["/dev/null"]),
    ("deck-o-devnull", ["deck", "two_particles", "-o", "/dev/null"], 2, ["/dev/null"]),
    ("analyze-o-devnull", ["analyze", "{w}/run/dump.lammpstrj", "-o", "/dev/null"], 2, ["/dev/null"]),
    ("figure-o-devnull", ["figure", "zeta", "-o", "/dev/null"], 2, ["/dev/null"]),
    # plots
    ("potential-plot-missing-folder", ["potential", "--plot", "{w}/missing/v.png"], 2, ["does not exist"]),
    ("potential-plot-extension", ["potential", "--plot", "{w}/v.svgz"], 2, ["unknown file type"]),
    ("ph-plot-missing-folder", ["ph", "--plot", "{w}/missing/ph.png"], 2, ["does not exist"]),
    # epd plan: config files and options
    ("plan-missing-config", ["plan", "{w}/missing.yaml"], 2, ["missing.yaml", "No such file"]),
    ("plan-binary-config", ["plan", "{w}/binary.yaml"], 2, ["not UTF-8"]),
    ("plan-a-scene-not-a-config", ["plan", "{w}/radius5um.yaml"], 2, ["radius5um.yaml", "no campaigns"]),
    ("plan-unknown-campaign", ["plan", "{w}/campaigns.yaml", "--campaign", "nope"], 2, ["--campaign", "'nope'", "tiny"]),
    ("plan-rate-negative", ["plan", "{w}/campaigns.yaml", "--ns-per-atom-step", "-1"], 2, ["--ns-per-atom-step", "> 0"]),
    ("plan-cores-zero", ["plan", "{w}/campaigns.yaml", "--cores", "0"], 2, ["--cores", ">= 1"]),
    ("plan-root-missing", ["plan", "{w}/campaigns.yaml", "--root", "{w}/missing"], 2, ["--root", "existing folder"]),
    # usage
    ("run-no-args", ["run"], 2, ["epd run"]),
    ("unknown-command", ["frobnicate"], 2, ["invalid choice"]),
]

# bad dumps for `epd analyze`: the analysis (another helper's) owns the messages; the CLI's one error
# path must turn whatever it raises into one line with a non-zero code
ANALYZE_CASES = [
    ("analyze-empty", ["analyze", "{w}/empty.lammpstrj"]),
    ("analyze-binary", ["analyze", "{w}/binary.lammpstrj"]),
    ("analyze-not-a-dump", ["analyze", "{w}/notadump.lammpstrj"]),
    ("analyze-nan", ["analyze", "{w}/nan.lammpstrj"]),
    ("analyze-step-0", ["analyze", "{w}/run/dump.lammpstrj", "--step", "0"]),
    ("analyze-start-after-stop", ["analyze", "{w}/run/dump.lammpstrj", "--start", "5", "--stop", "2"]),
]


def _check(work, argv, env=None):
    before = _snapshot(work)
    t0 = time.monotonic()
    proc = _epd(*[a.format(w=work) for a in argv], env=env)
    elapsed = time.monotonic() - t0
    # one error line; `epd analyze` may precede it with its one-line notes on what it could not know
    lines = [ln for ln in proc.stderr.strip().splitlines() if not ln.startswith("epd analyze: note: ")]
    assert "Traceback" not in proc.stderr, proc.stderr[-3000:]
    assert len(lines) == 1, proc.stderr[-3000:]
    assert len(lines[0]) < 700, f"{len(lines[0])} characters"
    assert _snapshot(work) == before, "a file that existed before changed"
    assert not (work / "new").exists() and not (work / "missing").exists(), "nothing is created on refusal"
    return proc, lines[0], elapsed


@pytest.mark.parametrize(("argv", "code", "words"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_catalogue(work, argv, code, words):
    proc, line, elapsed = _check(work, argv)
    assert proc.returncode == code, line
    assert line.startswith("epd") and "error:" in line, line
    for w in words:
        assert w in line, line
    assert elapsed < 60


@pytest.mark.parametrize("argv", [c[1] for c in ANALYZE_CASES], ids=[c[0] for c in ANALYZE_CASES])
def test_analyze_bad_dumps_are_one_line(work, argv):
    proc, line, _ = _check(work, argv)
    # a bad frame after good ones is a failed analysis (exit 1; the frames before it are written), else bad input
    partial = "nan.lammpstrj" in " ".join(argv)
    assert proc.returncode == (1 if partial else 2), line
    assert line.startswith("epd analyze: error:"), line


def test_debug_shows_the_traceback(work):
    proc = _epd("--debug", "run", work / "binary.yaml", "-o", work / "new")
    assert proc.returncode != 0 and "Traceback" in proc.stderr


@pytest.mark.parametrize("cmd", ["run", "deck", "analyze", "figure"])
def test_output_on_a_read_only_filesystem(work, read_only, cmd):
    argv = {"run": ["run", "two_particles", "-o", f"{read_only}/r"],
            "deck": ["deck", "two_particles", "-o", f"{read_only}/r"],
            "analyze": ["analyze", "{w}/run/dump.lammpstrj", "-o", f"{read_only}/r"],
            "figure": ["figure", "zeta", "-o", f"{read_only}/zeta.png"]}[cmd]
    proc, line, _ = _check(work, argv)
    assert proc.returncode == 2, line
    assert "Read-only file system" in line or "not writable" in line or "read-only" in line, line


def test_launcher_that_epd_cannot_join_is_refused(work):
    """PMI_SIZE=2 as a launcher would set it, but this process is a singleton: refuse, do not run 1 of 2."""
    proc, line, _ = _check(work, ["run", "two_particles", "-o", "{w}/new", "--steps", "10"],
                           env={"PMI_SIZE": "2", "PMI_RANK": "0"})
    assert proc.returncode == 2 and "cannot join the launcher's MPI" in line
    proc, line, _ = _check(work, ["run", "two_particles", "-o", "{w}/new", "--steps", "10"],
                           env={"SLURM_STEP_ID": "0", "SLURM_NTASKS": "3", "SLURM_PROCID": "0"})
    assert proc.returncode == 2 and "srun SLURM_NTASKS=3" in line
    proc, line, _ = _check(work, ["run", "two_particles", "-o", "{w}/new", "--steps", "10"],
                           env={"OMPI_COMM_WORLD_SIZE": "4", "OMPI_COMM_WORLD_RANK": "0"})
    assert proc.returncode == 2 and "OMPI_COMM_WORLD_SIZE=4" in line
    # a batch script is one process even with SLURM_NTASKS set: it runs (serially), no refusal
    from epd.run.mpi import detect_launch

    assert not detect_launch({"SLURM_NTASKS": "4", "SLURM_PROCID": "0", "SLURM_JOB_ID": "7"}).parallel
    assert detect_launch({"SLURM_STEP_ID": "0", "SLURM_STEP_NUM_TASKS": "2", "SLURM_PROCID": "1"}).rank == 1
    proc, line, _ = _check(work, ["run", "two_particles", "-o", "{w}/new", "--np", "2"],
                           env={"PMI_SIZE": "2", "PMI_RANK": "0"})
    assert proc.returncode == 2 and "--np 2" in line and "already one of 2 tasks" in line
    # a second task of such a launch prints nothing (only task 0 speaks)
    proc = _epd("run", "two_particles", "-o", work / "new", "--steps", "10",
                env={"PMI_SIZE": "2", "PMI_RANK": "1"})
    assert proc.returncode == 2 and proc.stderr == ""
