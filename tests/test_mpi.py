"""epd.run under MPI: 2 ranks end where 1 rank ends (no noise), with the callback active.

Run as a script under mpirun by the tests (``python tests/test_mpi.py mini OUT``).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent


def _mini(**kw):
    sys.path.insert(0, str(HERE))
    from test_run import mini_deck, y_band_handler

    # split along x so that pairs and type changes cross the rank boundary and the periodic one
    return mini_deck(n=120, lx=24.0, ly=30.0, push=0.02, n_steps=600, restart_every=300, callback_every=10,
                     handlers=[y_band_handler(2.5e-6)], processors="* 1 1", **kw)


def _mpirun(args, timeout=120):
    from epd.run import mpirun_command

    cmd, env = mpirun_command(2, [])
    cmd = cmd[: cmd.index(sys.executable) + 1] + args
    return subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout, check=False)


def _restart_positions(path):
    from epd.lammps_runtime import new_lammps

    lmp = new_lammps()
    lmp.command(f"read_restart {path}")
    n = lmp.extract_global("nlocal")
    tag = np.array(lmp.numpy.extract_atom("id", nelem=n))
    x = np.array(lmp.numpy.extract_atom("x", nelem=n, dim=3))
    typ = np.array(lmp.numpy.extract_atom("type", nelem=n))
    lmp.close()
    o = np.argsort(tag)
    return x[o], typ[o]


@pytest.mark.lammps
@pytest.mark.mpi
@pytest.mark.parametrize("kind", ["mini", "mini_types_only"])
def test_two_ranks_match_one_rank_with_type_changes(tmp_path, kind):
    """Type changes cross the rank boundary: with the charges in the ghost exchange and without (types only)."""
    from epd.run import run_deck

    serial = run_deck(_mini(), tmp_path / "serial", progress=False, comm=None)
    proc = _mpirun([str(Path(__file__)), kind, str(tmp_path / "mpi")])
    assert proc.returncode == 0, proc.stderr[-2000:]
    data = np.load(tmp_path / "mpi" / "final.npz")
    assert int(data["nranks"]) == 2
    assert int(data["callback_calls_min"]) > 0, "both ranks ran the handlers"
    np.testing.assert_array_equal(data["id"], serial.final["id"])
    np.testing.assert_array_equal(data["type"], serial.final["type"])
    rel = np.abs(data["x"] - serial.final["x"]).max() / np.abs(serial.final["x"]).max()
    print(f"mini 2 ranks vs 1: {rel:.2e}")
    assert rel < 1e-10, f"2 ranks vs 1 rank: {rel:.2e} relative"
    assert (serial.final["type"] == 2).any() and (serial.final["type"] == 1).any()


@pytest.mark.lammps
@pytest.mark.mpi
def test_epd_run_np2_paper_stable_without_noise_matches_serial(tmp_path):
    """``epd run --np 2`` on paper_stable without the brownian effect, 1000 steps, vs one rank (1e-6)."""
    import yaml

    from epd.run import run_scene
    from epd.scene import load_scene, scene_from_dict

    d = load_scene("paper_stable").to_dict()
    d["effects"] = [e for e in d["effects"] if (e if isinstance(e, str) else next(iter(e))) != "brownian"]
    scene_file = tmp_path / "paper_stable_quiet.yaml"
    scene_file.write_text(yaml.safe_dump(d, sort_keys=False))
    scene = scene_from_dict(d)
    run_scene(scene, tmp_path / "serial", steps=1000, progress=False, comm=None)
    proc = subprocess.run([sys.executable, "-m", "epd.cli", "run", str(scene_file), "-o", str(tmp_path / "mpi"),
                           "--steps", "1000", "--no-progress", "--np", "2"],
                          capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.count("epd run:") == 1, "only rank 0 prints"
    import json

    meta = json.loads((tmp_path / "mpi" / "run.json").read_text())
    assert meta["mpi_ranks"] == 2 and meta["steps"] == 1000
    from epd.run import restart_files

    xs, ts = _restart_positions(dict(restart_files(tmp_path / "serial"))[1000])
    xm, tm = _restart_positions(dict(restart_files(tmp_path / "mpi"))[1000])
    rel = np.abs(xs - xm).max() / np.abs(xs).max()
    print(f"paper_stable 2 ranks vs 1: {rel:.2e}")
    assert rel < 1e-6, f"2 ranks vs 1 rank: {rel:.2e} relative"
    np.testing.assert_array_equal(ts, tm)


@pytest.mark.lammps
@pytest.mark.mpi
def test_sigterm_of_epd_run_np2_stops_both_ranks_at_a_chunk_end(tmp_path):
    """SIGTERM to `epd run --np 2` reaches mpirun and both ranks: one restart, run.json interrupted on 2 ranks."""
    import json
    import signal
    import time

    out = tmp_path / "r"
    proc = subprocess.Popen([sys.executable, "-m", "epd.cli", "run", "paper_stable", "-o", str(out), "--steps",
                             "5000000", "--no-progress", "--np", "2"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    t0 = time.monotonic()
    while not (out / "dump.lammpstrj").exists():
        assert proc.poll() is None, proc.communicate()[1][-2000:]
        assert time.monotonic() - t0 < 120
        time.sleep(0.1)
    time.sleep(2.0)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 143, err[-2000:]
    assert err.count("interrupted by SIGTERM") == 1 and "Traceback" not in err
    meta = json.loads((out / "run.json").read_text())
    assert meta["status"] == "interrupted" and meta["mpi_ranks"] == 2 and meta["steps"] == meta["interrupted_at_step"]
    from epd.run import restart_files

    assert restart_files(out)[-1][0] == meta["steps"]


def _skewed_deck(balance: bool):
    """tiny's physics, 200 particles in a 40 um wide box, then only those in the left third kept (laterally skewed)."""
    import dataclasses

    import yaml

    from epd.contract import DATA_FILE
    from epd.deck import build_deck
    from epd.scene import scene_from_dict

    d = yaml.safe_load((HERE.parent / "config" / "scenes" / "tiny.yaml").read_text())
    d["particles"]["count"] = 200
    d["domain"]["size_um"] = [40.0, 16.0]
    d["effects"] = [e for e in d["effects"] if e not in ("brownian", "electrolysis")]
    deck = build_deck(scene_from_dict(d))
    head, rest = deck.files[DATA_FILE].split("Atoms # sphere\n\n")
    atoms, charges = rest.split("\nCharges\n\n")  # columns: id type diameter density x y z; id q
    q = {w[0]: w[1] for w in (ln.split() for ln in charges.splitlines() if ln.strip())}
    kept = [ln.split() for ln in atoms.splitlines() if ln.strip() and float(ln.split()[4]) < 40.0 / 3]
    body = "\n".join(" ".join([str(i + 1), *w[1:]]) for i, w in enumerate(kept)) + "\n"
    body += "\nCharges\n\n" + "\n".join(f"{i + 1} {q[w[0]]}" for i, w in enumerate(kept)) + "\n"
    head = head.replace("200 atoms", f"{len(kept)} atoms")
    setup = deck.setup if balance else deck.setup.replace("\nfix epd_balance ", "\n# fix epd_balance ")
    return dataclasses.replace(deck, setup=setup, files={**deck.files, DATA_FILE: head + "Atoms # sphere\n\n" + body})


@pytest.mark.lammps
@pytest.mark.mpi
def test_two_ranks_share_a_laterally_gathered_suspension_fresh_and_resumed(tmp_path):
    """The deck's grid cuts across the field and its balance shifts the cut to the particles, also after a resume.

    Every particle in the left third of the box: the even cut at x = Lx/2 leaves one rank idle (the control
    without the balance fix: no local particle on one rank); the deck's balance gives each rank about half
    (threshold 1.1), in the first segment and in the resumed one (read_restart, the cut rebuilt).
    """
    from epd.run.lammps_log import log_timings

    for kind in ("skewed", "skewed_nobalance"):
        proc = _mpirun([str(Path(__file__)), kind, str(tmp_path / kind)], timeout=240)
        assert proc.returncode == 0, proc.stderr[-2000:]
    # LAMMPS prints the per-rank counts after a segment's last chunk (post yes)
    runs = [r for r in log_timings(tmp_path / "skewed" / "log.lammps") if r.per_rank]
    assert len(runs) == 2 and {r.mpi_tasks for r in runs} == {2}
    for r in runs:  # both segments: fresh (steps 0..200) and resumed (..300)
        ave, hi, lo = r.per_rank["Nlocal"]
        assert lo / hi >= 0.8, f"particles per rank {lo:g} .. {hi:g}"
    control = [r for r in log_timings(tmp_path / "skewed_nobalance" / "log.lammps") if r.per_rank]
    assert control and all(r.per_rank["Nlocal"][2] == 0 for r in control), "the skew leaves one rank empty"
    import json

    meta = json.loads((tmp_path / "skewed" / "run.json").read_text())
    assert [s["lammps_timer"]["mpi_tasks"] for s in meta["segments"]] == [2, 2]
    assert all(s["lammps_timer"]["nlocal_min_over_max"] >= 0.8 for s in meta["segments"])


@pytest.mark.mpi
def test_the_ghost_exchange_gathers_every_ranks_changes_packed_and_by_column(tmp_path):
    """Dispatcher._allgather_changes on 2 ranks: rank order, every row, small (packed) and large (by column)."""
    proc = _mpirun([str(Path(__file__)), "exchange", str(tmp_path)])
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert (tmp_path / "exchange.ok").read_text() == "3 7 5000"


def _exchange_check(comm, out):
    import types

    from epd.callback import Dispatcher

    me = types.SimpleNamespace(comm=comm)
    rank = comm.Get_rank()
    sizes = []
    for k, width in ((3, 2), (7, 3), (5000, 3)):  # 5000 x 3 x 8 bytes a rank: above the packed limit
        rows = np.arange(k * width, dtype=np.int64).reshape(k, width) + 10**6 * rank
        got = Dispatcher._allgather_changes(me, rows)
        base = np.arange(k * width, dtype=np.int64).reshape(k, width)
        np.testing.assert_array_equal(got, np.concatenate([base, base + 10**6]))
        sizes.append(str(k))
    if rank == 0:
        (out / "exchange.ok").write_text(" ".join(sizes))


def _main(argv):
    from epd.run import resume_deck, run_deck, world_comm

    kind, out = argv[0], Path(argv[1])
    comm = world_comm()
    assert comm is not None and comm.Get_size() == 2
    if kind == "exchange":
        return _exchange_check(comm, out)
    if kind.startswith("skewed"):
        deck = _skewed_deck(balance=kind == "skewed")
        run_deck(deck, out, steps=200, progress=False, comm=comm, chunk_steps=100)
        if kind == "skewed":
            resume_deck(deck, out, steps=100, progress=False, comm=comm, chunk_steps=100)
        return
    deck = _mini()
    if kind == "mini_types_only":  # no pair style of the mini deck reads q
        import dataclasses

        deck = dataclasses.replace(deck, callback=dataclasses.replace(deck.callback, ghost_charge=False))
    else:
        assert kind == "mini"
    res = run_deck(deck, out, progress=False, comm=comm)
    calls = comm.allreduce(res.callback["calls"], op=__import__("mpi4py.MPI", fromlist=["MIN"]).MIN)
    if comm.Get_rank() == 0:
        np.savez(out / "final.npz", nranks=comm.Get_size(), callback_calls_min=calls, **res.final)


if __name__ == "__main__":
    _main(sys.argv[1:])
