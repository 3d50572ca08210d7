"""Verified run folders (docs/integrity.md "Run folders"): run.json records the sha256 of every deck file and
``--resume`` refuses a changed one, naming it; ``segments`` survives a SIGKILL; an interrupted set-up names the
one command that recovers the folder. Real LAMMPS through the real ``epd`` command, tiny scenes."""

from __future__ import annotations

import contextlib
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from epd.content import sha256_file

EPD = [sys.executable, "-m", "epd.cli"]
pytestmark = pytest.mark.lammps


def _epd(*args, env=None, timeout=180):
    return subprocess.run([*EPD, *args], capture_output=True, text=True, timeout=timeout, check=False,
                          env={**os.environ, **(env or {})})


def _line(proc) -> str:
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    return lines[0]


def _scale_one_force(table: Path, factor: float) -> None:
    """Multiply the force column of one knot line of a LAMMPS table file (the issue's 1.5x edit)."""
    lines = table.read_text().splitlines()
    i = next(i for i, ln in enumerate(lines) if re.match(r"^100 \S+ \S+ \S+$", ln))
    k, r, e, f = lines[i].split()
    lines[i] = f"{k} {r} {e} {float(f) * factor!r}"
    table.write_text("\n".join(lines) + "\n")


def test_resume_refuses_a_folder_whose_table_changed_naming_it(tmp_path):
    out = tmp_path / "r"
    proc = _epd("run", "two_particles", "-o", str(out), "--steps", "1000", "--no-progress")
    assert proc.returncode == 0, proc.stderr
    meta = json.loads((out / "run.json").read_text())
    assert set(meta["file_sha256"]) == {"in.lammps", "scene.yaml", "particles.data", "dlvo.table", "dlvo_far.table"}
    assert all(meta["file_sha256"][n] == sha256_file(out / n) for n in meta["file_sha256"])
    good = (out / "dlvo.table").read_bytes()
    _scale_one_force(out / "dlvo.table", 1.5)
    proc = _epd("run", "--resume", str(out), "--no-progress")
    assert proc.returncode == 2
    line = _line(proc)
    assert "dlvo.table changed since the run wrote it" in line and "file_sha256" in line, line
    assert json.loads((out / "run.json").read_text())["steps"] == 1000, "nothing ran"
    # a run of an older epd (no file_sha256): the table is compared with the one the installed epd builds
    older = {k: v for k, v in meta.items() if k != "file_sha256"}
    (out / "run.json").write_text(json.dumps(older))
    proc = _epd("run", "--resume", str(out), "--no-progress")
    assert proc.returncode == 2 and "dlvo.table differs from the one the installed epd builds" in _line(proc)
    (out / "run.json").write_text(json.dumps(meta))
    (out / "dlvo.table").write_bytes(good)
    proc = _epd("run", "--resume", str(out), "--no-progress")
    assert proc.returncode == 0, proc.stderr
    assert json.loads((out / "run.json").read_text())["steps"] == 2000


def test_segments_are_complete_after_a_sigkill_and_resume(tmp_path):
    scene = yaml.safe_load(Path(__file__).resolve().parents[1].joinpath(
        "workflow/epd/scenes/two_particles.yaml").read_text())
    scene["process"]["duration_s"] = 100.0  # far longer than the test: it is killed
    path = tmp_path / "long.yaml"
    path.write_text(yaml.safe_dump(scene))
    out = tmp_path / "r"
    proc = subprocess.Popen([*EPD, "run", str(path), "-o", str(out), "--no-progress"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    try:
        while True:
            assert proc.poll() is None, proc.communicate()[1]
            assert time.monotonic() - t0 < 90, "no restart recorded in 90 s"
            with contextlib.suppress(OSError, ValueError):
                meta = json.loads((out / "run.json").read_text())
                if len(meta.get("restarts", {})) >= 3:
                    break
            time.sleep(0.05)
        time.sleep(0.3)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.communicate(timeout=60)
    killed = json.loads((out / "run.json").read_text())
    assert killed["status"] == "running" and len(killed["segments"]) == 1
    seg = killed["segments"][0]
    assert seg["status"] == "running" and seg["end_step"] == killed["steps"] >= 3000 and seg["wall_time_s"] > 0
    proc = _epd("run", "--resume", str(out), "--steps", "1000", "--no-progress")
    assert proc.returncode == 0, proc.stderr
    meta = json.loads((out / "run.json").read_text())
    first, second = meta["segments"]
    assert first["status"] == "killed" and (first["start_step"], first["end_step"]) == (0, killed["steps"])
    assert first["wall_time_s"] == pytest.approx(seg["wall_time_s"], rel=1e-12)
    assert second["status"] == "completed" and (second["start_step"], second["end_step"]) == (
        killed["steps"], killed["steps"] + 1000)
    # the recorded wall time counts the killed segment (up to its last restart) and the resumed one
    assert meta["wall_time_s"] == pytest.approx(first["wall_time_s"] + second["wall_time_s"], rel=1e-9)


_INTERRUPTED_WRITE = """
import dataclasses, os, signal, sys
from epd.cli import error_line
from epd.deck import build_deck
from epd.run import run_deck
from epd.scene import load_scene

class SignalAfterFirstFile(dict):
    # SIGTERM arrives while the run folder is written: after its first file (a real signal, the real handler)
    def items(self):
        for i, kv in enumerate(list(super().items())):
            if i == 1:
                os.kill(os.getpid(), signal.SIGTERM)
            yield kv

deck = build_deck(load_scene(sys.argv[1]))
deck = dataclasses.replace(deck, files=SignalAfterFirstFile(deck.files))
try:
    run_deck(deck, sys.argv[2], progress=False, comm=None)
except BaseException as exc:
    code, line = error_line(exc)
    print(f"epd run: {line}", file=sys.stderr)
    sys.exit(code)
"""


def test_sigterm_while_writing_the_folder_names_the_one_command_that_recovers(tmp_path):
    scene = Path(__file__).resolve().parents[1] / "workflow/epd/scenes/two_particles.yaml"
    out = tmp_path / "r"
    proc = subprocess.run([sys.executable, "-c", _INTERRUPTED_WRITE, str(scene), str(out)], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 143, proc.stderr
    line = _line(proc)
    command = f"epd run {scene} -o {out} --overwrite"
    assert "interrupted by SIGTERM while writing the run folder" in line and f"`{command}`" in line, line
    meta = json.loads((out / "run.json").read_text())
    assert meta["status"] == "starting" and meta["scene_source"] == str(scene)
    assert not (out / "in.lammps").exists(), "the signal came before the deck was complete"
    # the rerun and --resume both name the same command (neither advises the other)
    for args in (["run", str(scene), "-o", str(out)], ["run", "--resume", str(out)]):
        proc = _epd(*args)
        assert proc.returncode == 2, proc.stderr
        line = _line(proc)
        assert "set-up was interrupted before step 0" in line and f"`{command}`" in line, line
    proc = _epd(*command.split()[1:], "--no-progress")
    assert proc.returncode == 0, proc.stderr
    meta = json.loads((out / "run.json").read_text())
    assert meta["status"] == "completed" and meta["steps"] == 2000


def test_sigterm_during_the_deck_build_is_one_line_and_writes_nothing(tmp_path):
    cache = tmp_path / "cache"
    out = tmp_path / "r"
    proc = subprocess.Popen([*EPD, "run", "paper_stable", "-o", str(out), "--no-progress"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env={**os.environ, "EPD_CACHE_DIR": str(cache)})
    t0 = time.monotonic()
    # the first table entry in the (empty) cache: the deck is being built (it takes seconds for this scene)
    while not list(cache.glob("tables/??/*.npz")):
        assert proc.poll() is None, proc.communicate()[1]
        assert time.monotonic() - t0 < 90
        time.sleep(0.02)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "interrupted by SIGTERM while building the deck" in lines[0], err
    assert "run the same command again" in lines[0]
    assert not out.exists()
