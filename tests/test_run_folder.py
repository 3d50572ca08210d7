"""A run folder belongs to one run: lock, ownership, verified restarts, a disk that fills up."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from test_run import dump_frames, mini_deck

from epd.errors import InputError, SimulationError, UserError

EPD = [sys.executable, "-m", "epd.cli"]


def _snapshot(folder: Path) -> dict:
    """Every file under ``folder`` (the lock file aside) with its bytes and mtime."""
    return {str(p.relative_to(folder)): (p.read_bytes(), p.stat().st_mtime_ns)
            for p in sorted(folder.rglob("*")) if p.is_file() and p.name != ".epd.lock"}


def _epd(*args, timeout=120):
    return subprocess.run([*EPD, *args], capture_output=True, text=True, timeout=timeout, check=False)


def _one_line(proc, *words):
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


@pytest.mark.lammps
def test_a_second_run_into_a_busy_folder_is_refused_at_once(tmp_path):
    out = tmp_path / "r"
    first = subprocess.Popen([*EPD, "run", "two_particles", "-o", str(out), "--steps", "5000000", "--no-progress"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        t0 = time.monotonic()
        while not (out / "dump.lammpstrj").exists():
            assert first.poll() is None, first.communicate()[1]
            assert time.monotonic() - t0 < 60
            time.sleep(0.05)
        for args in (["run", "two_particles", "-o", str(out), "--steps", "10"],
                     ["run", "two_particles", "-o", str(out), "--steps", "10", "--overwrite"],
                     ["run", "--resume", str(out), "--steps", "10"],
                     ["deck", "two_particles", "-o", str(out)]):
            t = time.monotonic()
            proc = _epd(*args)
            assert proc.returncode == 2, (args, proc.stderr)
            _one_line(proc, "another run is using this folder")
            assert time.monotonic() - t < 20
        meta = json.loads((out / "run.json").read_text())
        assert meta["status"] == "running"
    finally:
        first.send_signal(signal.SIGTERM)
        _, err = first.communicate(timeout=120)
    assert first.returncode == 143, err
    meta = json.loads((out / "run.json").read_text())
    assert meta["status"] == "interrupted" and len(meta["segments"]) == 1
    step = meta["interrupted_at_step"]
    proc = _epd("run", "--resume", str(out), "--steps", "100", "--no-progress")
    assert proc.returncode == 0, proc.stderr
    meta = json.loads((out / "run.json").read_text())
    assert meta["status"] == "completed" and meta["steps"] == step + 100


@pytest.mark.lammps
def test_a_rerun_into_a_finished_folder_is_refused_and_changes_nothing(tmp_path):
    out = tmp_path / "r"
    assert _epd("run", "two_particles", "-o", str(out), "--steps", "100", "--no-progress").returncode == 0
    before = _snapshot(out)
    run_id = json.loads((out / "run.json").read_text())["run_id"]
    for args, words in (
        (["run", "two_particles", "-o", str(out), "--steps", "50"], ["holds run " + run_id, "--resume", "--overwrite"]),
        (["run", "drift", "-o", str(out)], ["holds run"]),
        (["deck", "drift", "-o", str(out)], ["is a run folder"]),
        (["deck", "drift", "-o", str(out), "--overwrite"], ["is a run folder"]),
    ):
        proc = _epd(*args)
        assert proc.returncode == 2, proc.stderr
        _one_line(proc, *words)
        assert _snapshot(out) == before, args
    # --overwrite replaces the old run completely: no restart of the old run is left to resume from
    proc = _epd("run", "two_particles", "-o", str(out), "--steps", "50", "--overwrite", "--no-progress")
    assert proc.returncode == 0, proc.stderr
    assert "--overwrite: removed run " + run_id in proc.stderr
    meta = json.loads((out / "run.json").read_text())
    assert meta["run_id"] != run_id and len(meta["segments"]) == 1
    from epd.run import restart_files

    assert [p.name for _, p in restart_files(out)] == [f"restart.50.{meta['run_id']}.bin"]


@pytest.mark.lammps
def test_resume_uses_only_verified_restarts_of_its_own_run(tmp_path):
    from epd.run import restart_files, resume_deck, run_deck

    out = tmp_path / "r"
    deck = mini_deck(n=20, n_steps=400, restart_every=100, dump_every=50)
    run_deck(deck, out, progress=False, comm=None, steps=200)
    # a restart of another run (a copy under another id, later step) is never used
    (out / "restart" / "restart.300.0123456789ab.bin").write_bytes(dict(restart_files(out))[200].read_bytes())
    latest = dict(restart_files(out, json.loads((out / "run.json").read_text())["run_id"]))[200]
    good = latest.read_bytes()

    # a few hundred corrupted bytes (size changed): refused in under a second, naming the file
    latest.write_bytes(good[:1000] + os.urandom(300) + good[1000:])
    t0 = time.monotonic()
    with pytest.raises(UserError, match=rf"{latest.name} is corrupted .*bytes.*resume from step 100"):
        resume_deck(deck, out, progress=False, comm=None)
    assert time.monotonic() - t0 < 1.0
    # a 16-byte flip in the atom data (same size): the checksum refuses it
    flipped = bytearray(good)
    flipped[-200:-184] = bytes(b ^ 0xFF for b in flipped[-200:-184])
    latest.write_bytes(bytes(flipped))
    with pytest.raises(UserError, match="sha256 differs"):
        resume_deck(deck, out, progress=False, comm=None)
    latest.write_bytes(good)
    res = resume_deck(deck, out, progress=False, comm=None)
    assert (res.first_step, res.last_step) == (200, 400)


def test_resume_refuses_a_folder_that_is_not_a_run(tmp_path):
    from epd.run import resume_deck

    (tmp_path / "x.txt").write_text("mine")
    with pytest.raises(InputError, match="run.json"):
        resume_deck(mini_deck(), tmp_path, progress=False, comm=None)
    assert (tmp_path / "x.txt").read_text() == "mine"


@pytest.fixture
def small_tmpfs(tmp_path):
    mnt = tmp_path / "small"
    mnt.mkdir()
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=3m", "tmpfs", str(mnt)], capture_output=True,
                          text=True, check=False)
    if proc.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here (needs root): {proc.stderr.strip()[:200]}")
    try:
        yield mnt
    finally:
        subprocess.run(["umount", "-l", str(mnt)], check=False)


@pytest.mark.lammps
def test_a_disk_that_fills_up_stops_the_run_cleanly_and_it_resumes(tmp_path, small_tmpfs):
    from epd.cli import error_line
    from epd.run import restart_files, resume_deck, run_deck

    out = small_tmpfs / "r"
    deck = mini_deck(n=40, n_steps=3000, restart_every=500, dump_every=1)  # ~3.5 kB of dump per step
    with pytest.raises(SimulationError) as err:
        run_deck(deck, out, progress=False, comm=None, chunk_steps=100)
    code, line = error_line(err.value)
    print(line)
    assert code == 1 and "\n" not in line and "disk" in line and "--resume" in line
    meta = json.loads((out / "run.json").read_text())
    assert meta["status"] == "failed" and "disk" in meta["error"]
    kept = restart_files(out)
    assert kept and meta["steps"] == kept[-1][0] and meta["last_restart"] == f"restart/{kept[-1][1].name}"
    assert sorted(p.name for p in out.iterdir() if p.name.endswith(".tmp")) == []
    assert not (out / ".epd.reserve").exists()
    # free space (a larger filesystem) and resume: the run completes, each frame once
    subprocess.run(["mount", "-o", "remount,size=64m", str(small_tmpfs)], check=True)
    res = resume_deck(deck, out, progress=False, comm=None)
    assert res.last_step == 3000
    steps = [s for s, _ in dump_frames(out / "dump.lammpstrj")]
    assert steps == list(range(0, 3001))
    full = run_deck(deck, tmp_path / "ref", progress=False, comm=None, chunk_steps=100)
    np.testing.assert_allclose(res.final["x"], full.final["x"], rtol=1e-12, atol=1e-12)


@pytest.mark.lammps
def test_an_unwritable_folder_is_one_line(tmp_path, small_tmpfs):
    subprocess.run(["mount", "-o", "remount,ro", str(small_tmpfs)], check=True)
    proc = _epd("run", "two_particles", "-o", str(small_tmpfs / "r"), "--steps", "10", "--no-progress")
    assert proc.returncode == 2
    _one_line(proc, "Read-only file system")
    proc = _epd("deck", "two_particles", "-o", str(small_tmpfs / "r"))
    assert proc.returncode == 2
    _one_line(proc, "Read-only file system")


@pytest.mark.lammps
def test_a_disk_filled_by_someone_else_mid_chunk_leaves_run_json_true(tmp_path, small_tmpfs):
    """Another writer fills the disk inside a chunk: LAMMPS' dump writes fail silently; the driver notices
    at the chunk end, keeps the last good restart, and still writes run.json (from the space reserve)."""
    from epd.run import restart_files, resume_deck, run_deck

    filler = small_tmpfs / "filler"

    def fill_the_disk(ctx):
        if ctx.step == 350 and not filler.exists():
            with filler.open("wb") as fh, __import__("contextlib").suppress(OSError):
                while True:
                    fh.write(b"\0" * 65536)

    out = small_tmpfs / "r"
    deck = mini_deck(n=40, n_steps=600, restart_every=200, dump_every=10, handlers=[fill_the_disk])
    with pytest.raises(SimulationError, match="disk"):
        run_deck(deck, out, progress=False, comm=None, chunk_steps=200)
    meta = json.loads((out / "run.json").read_text())
    assert meta["status"] == "failed" and meta["steps"] == 200
    assert [s for s, _ in restart_files(out)] == [200], "the restart written into a full disk is removed"
    assert not [p for p in out.iterdir() if p.name.endswith(".tmp")]
    filler.unlink()
    deck_again = mini_deck(n=40, n_steps=600, restart_every=200, dump_every=10)
    res = resume_deck(deck_again, out, progress=False, comm=None)
    assert res.last_step == 600
    assert [s for s, _ in dump_frames(out / "dump.lammpstrj")] == list(range(0, 601, 10))


@pytest.mark.lammps
def test_paths_with_spaces_and_no_chdir(tmp_path):
    """LAMMPS gets absolute (quoted) paths; the process' working directory never changes."""
    from epd.run import resume_deck, run_deck

    out = tmp_path / "a folder" / "run 1"
    cwd = os.getcwd()
    deck = mini_deck(n=10, n_steps=200, restart_every=100, dump_every=50)
    run_deck(deck, out, progress=False, comm=None, steps=100)
    assert os.getcwd() == cwd
    res = resume_deck(deck, out, progress=False, comm=None)
    assert res.last_step == 200 and os.getcwd() == cwd
    assert [s for s, _ in dump_frames(out / "dump.lammpstrj")] == [0, 50, 100, 150, 200]
    assert (out / "in.lammps").read_text().count(str(out)) == 0, "in.lammps keeps names relative to its folder"
    with pytest.raises(UserError, match="must not contain"):
        run_deck(deck, tmp_path / "bad$name", progress=False, comm=None)


@pytest.mark.lammps
def test_a_disk_full_before_the_run_is_one_line_and_overwrite_recovers(tmp_path, small_tmpfs):
    from epd.run import run_deck

    filler = small_tmpfs / "filler"
    with filler.open("wb") as fh:
        fh.write(b"\0" * (os.statvfs(small_tmpfs).f_bavail * os.statvfs(small_tmpfs).f_frsize - 12 * 1024))
    out = small_tmpfs / "r"
    deck = mini_deck(n=10, n_steps=100, restart_every=50, dump_every=50)  # mini.table is ~50 kB
    with pytest.raises(SimulationError, match="cannot write the run folder .*No space left"):
        run_deck(deck, out, progress=False, comm=None)
    assert json.loads((out / "run.json").read_text())["status"] == "starting", "the folder is known as a run's"
    filler.unlink()
    with pytest.raises(UserError, match="holds run .*starting"):
        run_deck(deck, out, progress=False, comm=None)
    res = run_deck(deck, out, progress=False, comm=None, overwrite=True)
    assert res.last_step == 100
