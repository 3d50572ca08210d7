"""epd.run resume: N + N resumed ends where 2N straight ends; the dump, the log and the clock continue."""

from __future__ import annotations

import json

import numpy as np
import pytest
from test_run import dump_frames, mini_deck, y_band_handler

from epd.errors import InputError
from epd.run import restart_files


@pytest.mark.lammps
def test_resume_without_noise_matches_straight_run(tmp_path):
    """2N straight vs N + N resumed, with a callback that changes types (restart on a callback step)."""
    from epd.run import resume_deck, run_deck

    kw = dict(n=40, push=0.02, handlers=[y_band_handler(2.5e-6)], restart_every=100, dump_every=50)
    straight = run_deck(mini_deck(n_steps=400, **kw), tmp_path / "s", progress=False, comm=None)
    run_deck(mini_deck(n_steps=400, **kw), tmp_path / "r", progress=False, comm=None, steps=200)
    assert [s for s, _ in restart_files(tmp_path / "r")] == [100, 200]
    resumed = resume_deck(mini_deck(n_steps=400, **kw), tmp_path / "r", progress=False, comm=None)
    assert resumed.first_step == 200 and resumed.last_step == 400
    xs, xr = straight.final["x"], resumed.final["x"]
    rel = np.abs(xs - xr).max() / np.abs(xs).max()
    assert rel < 1e-8, f"resumed positions differ by {rel:.2e} relative"
    np.testing.assert_array_equal(straight.final["type"], resumed.final["type"])
    # the dump continues: each frame once, in order, same contents as the straight run's
    fr, fs = dump_frames(tmp_path / "r" / "dump.lammpstrj"), dump_frames(tmp_path / "s" / "dump.lammpstrj")
    assert [s for s, _ in fr] == [s for s, _ in fs] == list(range(0, 401, 50))
    for (_, a), (_, b) in zip(fr, fs, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-8, atol=1e-12)
    meta = json.loads((tmp_path / "r" / "run.json").read_text())
    assert meta["status"] == "completed" and meta["steps"] == 400
    assert meta["simulated_time_s"] == pytest.approx(400 * 2e-6, rel=1e-12)
    assert [(s["start_step"], s["end_step"]) for s in meta["segments"]] == [(0, 200), (200, 400)]
    log = (tmp_path / "r" / "log.lammps").read_text()
    assert log.startswith("LAMMPS") and f"read_restart {restart_files(tmp_path / 'r')[1][1]}" in log  # appended


@pytest.mark.lammps
def test_resume_with_noise_keeps_particles_and_clock(tmp_path):
    from epd.run import resume_deck, run_deck

    deck = mini_deck(n=40, noise=True, n_steps=300, restart_every=100, dump_every=100)
    run_deck(deck, tmp_path / "r", progress=False, comm=None, steps=100)
    res = resume_deck(deck, tmp_path / "r", progress=False, comm=None, steps=150)
    assert res.first_step == 100 and res.last_step == 250
    assert res.natoms == 40 and len(res.final["id"]) == 40
    np.testing.assert_array_equal(res.final["id"], np.arange(1, 41))
    assert res.simulated_time_s == pytest.approx(250 * 2e-6, rel=1e-12)
    frames = dump_frames(tmp_path / "r" / "dump.lammpstrj")
    assert [s for s, _ in frames] == [0, 100, 200, 250], "the last step is always dumped"
    assert all(len(rows) == 40 for _, rows in frames)
    # the final restart is at 250 and a further resume continues up to the deck's n_steps
    res2 = resume_deck(deck, tmp_path / "r", progress=False, comm=None)
    assert (res2.first_step, res2.last_step) == (250, 300)
    assert [s for s, _ in dump_frames(tmp_path / "r" / "dump.lammpstrj")] == [0, 100, 200, 250, 300]
    with pytest.raises(InputError, match="already reached step 300"):
        resume_deck(deck, tmp_path / "r", progress=False, comm=None)


@pytest.mark.lammps
def test_resume_after_a_crash_drops_the_dump_tail(tmp_path):
    """Frames written after the last restart (a killed run) are dropped before appending."""
    from epd.run import resume_deck, run_deck

    deck = mini_deck(n=20, n_steps=300, restart_every=100, dump_every=50)
    run_deck(deck, tmp_path / "r", progress=False, comm=None, steps=200)
    dict(restart_files(tmp_path / "r"))[200].unlink()  # as if killed between 100 and 200
    resume_deck(deck, tmp_path / "r", progress=False, comm=None)
    frames = dump_frames(tmp_path / "r" / "dump.lammpstrj")
    assert [s for s, _ in frames] == list(range(0, 301, 50))


def test_resume_refuses_a_folder_without_restarts(tmp_path):
    from epd.run import resume_deck

    with pytest.raises(InputError, match="restart"):
        resume_deck(mini_deck(), tmp_path, progress=False, comm=None)


@pytest.mark.lammps
@pytest.mark.parametrize("scene", [
    "two_particles",
    "paper_stable",
    "drift",  # one particle in 2D: the deck sets thermo_temp extra/dof = dimension (read_restart kept 3)
])
def test_cli_resume_of_a_shipped_scene(tmp_path, scene):
    """`epd run SCENE -o DIR --steps N` then `epd run --resume DIR --steps N`: continues step and clock."""
    from epd.cli import main

    out = tmp_path / "r"
    assert main(["run", scene, "-o", str(out), "--steps", "300", "--no-progress"]) == 0
    assert main(["run", "--resume", str(out), "--steps", "300", "--no-progress"]) == 0
    meta = json.loads((out / "run.json").read_text())
    assert meta["status"] == "completed" and meta["steps"] == 600
    assert meta["simulated_time_s"] == pytest.approx(600 * meta["dt_s"], rel=1e-12)
    assert [(s["start_step"], s["end_step"]) for s in meta["segments"]] == [(0, 300), (300, 600)]
    assert meta["interaction"] and meta["seed"] is not None
    assert [s for s, _ in restart_files(out)] == [300, 600]


@pytest.mark.lammps
def test_cli_reports_a_failure_in_one_line(tmp_path, capsys):
    from epd.cli import main

    assert main(["run", "--resume", str(tmp_path / "nothing"), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("epd run: error:") and "\n" not in err
