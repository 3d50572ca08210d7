"""SIGINT / SIGTERM stop a run at the next chunk end: restart + dump frame, run.json ``interrupted``, exit 130/143.

The interrupted runs are real subprocesses (``python tests/test_signals.py MODE DIR``) so the signal is
delivered as a user's Ctrl-C or a batch system's SIGTERM would be; the resume runs in-process.
"""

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

HERE = Path(__file__).resolve().parent
MARK_STEP = 550  # a callback step inside the chunk 500..600


def _deck(mode: str, marker: Path | None = None):
    sys.path.insert(0, str(HERE))
    from test_run import mini_deck, y_band_handler

    if mode == "callback":  # SIGINT while Python runs inside the LAMMPS callback
        band = y_band_handler(2.5e-6)

        def slow(ctx):
            band(ctx)
            if marker is not None and ctx.step == MARK_STEP:
                marker.write_text("in callback")
                time.sleep(1.0)  # the signal arrives now, inside the ctypes callback

        return mini_deck(n=40, push=0.02, handlers=[slow], n_steps=1200, restart_every=1000, dump_every=80)
    # SIGTERM while LAMMPS runs (no callback), with thermal noise
    return mini_deck(n=40, noise=True, callback_every=None, n_steps=4_000_000, restart_every=0, dump_every=5000)


def _start(mode: str, folder: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, str(Path(__file__)), mode, str(folder)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _wait_for(path: Path, proc: subprocess.Popen, timeout: float = 60.0) -> None:
    t0 = time.monotonic()
    while not path.exists():
        assert proc.poll() is None, proc.communicate()[1][-2000:]
        assert time.monotonic() - t0 < timeout, f"{path} never appeared"
        time.sleep(0.05)


def _frames(folder: Path):
    from test_run import dump_frames

    return dump_frames(folder / "dump.lammpstrj")


@pytest.mark.lammps
def test_sigint_during_the_callback_stops_cleanly_and_resumes_exactly(tmp_path):
    from epd.run import resume_deck, run_deck

    folder, marker = tmp_path / "r", tmp_path / "marker"
    proc = _start("callback", folder)
    _wait_for(marker, proc)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err[-2000:]
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "interrupted by SIGINT at step 600" in lines[0], err
    assert "Exception ignored" not in err and "Traceback" not in err
    meta = json.loads((folder / "run.json").read_text())
    assert meta["status"] == "interrupted" and meta["interrupted_at_step"] == 600 and meta["signal"] == "SIGINT"
    assert meta["steps"] == 600 and meta["last_restart"].startswith("restart/restart.600.")
    assert [s for s, _ in _frames(folder)][-2:] == [560, 600], "a dump frame at the stop step"
    assert not list(folder.glob("*.tmp")) and not list(folder.glob(".*.tmp"))

    # the same chunk ends as the interrupted run (a chunk end rebuilds the neighbour lists, which reorders
    # the force sums in the last digit: chunking changes nothing beyond round-off, see test_run)
    resumed = resume_deck(_deck("callback"), folder, progress=False, comm=None, chunk_steps=100)
    straight = run_deck(_deck("callback"), tmp_path / "s", progress=False, comm=None, chunk_steps=100)
    assert (resumed.first_step, resumed.last_step) == (600, 1200)
    np.testing.assert_array_equal(resumed.final["x"], straight.final["x"])  # bit-identical
    np.testing.assert_array_equal(resumed.final["type"], straight.final["type"])
    fr, fs = dict(_frames(folder)), dict(_frames(tmp_path / "s"))
    assert sorted(fr) == sorted(set(fs) | {600}), "every frame once, plus the stop step's"
    for step, rows in fs.items():
        np.testing.assert_array_equal(fr[step], rows)
    meta = json.loads((folder / "run.json").read_text())
    assert meta["status"] == "completed" and [s["status"] for s in meta["segments"]] == ["interrupted", "completed"]


@pytest.mark.lammps
def test_sigterm_with_noise_stops_and_resumes_with_a_continuous_clock(tmp_path):
    from epd.run import resume_deck

    folder = tmp_path / "r"
    proc = _start("noise", folder)
    _wait_for(folder / "dump.lammpstrj", proc)
    time.sleep(0.5)
    t_signal = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    stop_s = time.monotonic() - t_signal
    assert proc.returncode == 143, err[-2000:]
    assert len(err.strip().splitlines()) == 1 and "interrupted by SIGTERM" in err
    meta = json.loads((folder / "run.json").read_text())
    step = meta["interrupted_at_step"]
    assert meta["status"] == "interrupted" and 0 < step < 4_000_000 and meta["steps"] == step
    print(f"SIGTERM: stopped at step {step}, {stop_s:.2f} s after the signal")
    assert stop_s < 30

    res = resume_deck(_deck("noise"), folder, progress=False, comm=None, steps=3 * 5000 + 1234)
    assert res.first_step == step and len(res.final["id"]) == 40
    np.testing.assert_array_equal(res.final["id"], np.arange(1, 41))
    assert res.simulated_time_s == pytest.approx(res.last_step * 2e-6, rel=1e-12)
    steps = [s for s, _ in _frames(folder)]
    assert steps == sorted(set(steps)), "no duplicated frames, in order"
    assert step in steps and res.last_step in steps
    assert all(len(rows) == 40 for _, rows in _frames(folder))


def _main(argv):
    from epd.cli import error_line
    from epd.run import run_deck

    mode, folder = argv[0], Path(argv[1])
    marker = folder.parent / "marker" if mode == "callback" else None
    try:
        run_deck(_deck(mode, marker), folder, progress=False, comm=None, chunk_steps=100 if mode == "callback" else None)
    except BaseException as exc:
        code, line = error_line(exc)
        print(f"epd run: {line}", file=sys.stderr)
        os._exit(code)


if __name__ == "__main__":
    _main(sys.argv[1:])


@pytest.mark.lammps
def test_ctrl_c_of_epd_run_with_electrolysis(tmp_path):
    """The issue's case: Ctrl-C of `epd run default` (electrolysis: Python in the loop) is never swallowed."""
    folder = tmp_path / "r"
    proc = subprocess.Popen([sys.executable, "-m", "epd.cli", "run", "default", "-o", str(folder), "--no-progress"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for(folder / "dump.lammpstrj", proc, timeout=120)
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err[-2000:]
    assert "Traceback" not in err and "Exception ignored" not in err
    assert err.strip().splitlines()[-1].startswith("epd run: scene 'default': interrupted by SIGINT at step ")
    meta = json.loads((folder / "run.json").read_text())
    step = meta["interrupted_at_step"]
    assert meta["status"] == "interrupted" and 0 < step < meta["n_steps"] and meta["steps"] == step
    res = subprocess.run([sys.executable, "-m", "epd.cli", "run", "--resume", str(folder), "--steps", "400",
                          "--no-progress"], capture_output=True, text=True, timeout=300, check=False)
    assert res.returncode == 0, res.stderr[-2000:]
    meta = json.loads((folder / "run.json").read_text())
    assert meta["status"] == "completed" and meta["steps"] == step + 400
    assert meta["simulated_time_s"] == pytest.approx((step + 400) * meta["dt_s"], rel=1e-12)
