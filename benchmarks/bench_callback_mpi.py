"""The callback's collectives under MPI: cost against ranks and changes per call.

Two parts, each on 1 and 2 ranks (``mpirun -np K`` of the venv; on this 2-core machine more ranks would
only measure oversubscription):

- ``exchange``: the ghost update's exchange of changed atoms alone, in a tight loop, with k changed atoms
  per rank: today's (one buffer ``Allgather`` of the counts, one ``Allgatherv`` of packed int64 rows of tag
  and type) against the earlier one (a pickled ``allgather`` of the counts and three ``Allgatherv``, tag,
  type and charge), microseconds per call (the slowest rank);
- ``in a run``: a real 2D deck (the tests' mini deck, split across x) with a handler that re-types a
  fraction of the particles and sets every charge at every call (electrolysis at its worst: the Nernst
  layer spanning the box); the
  dispatcher's ghost update per call (``CallbackStats.ghost_s``) with the charges in the exchange (what
  a pair style reading q needs) and without (the shipped decks: no pair style reads q).

    .venv/bin/python benchmarks/bench_callback_mpi.py [--tiny] [--particles 5000] [--steps 2000]
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
import types
from functools import partial
from pathlib import Path

import _common as C
import numpy as np

CHANGES = (0, 10, 100, 1000, 10000)


def _old_exchange(comm, ctag, ctype, cq):
    """The exchange before: pickled counts and three Allgatherv (for the side-by-side figure)."""
    from mpi4py import MPI

    counts = np.array(comm.allgather(len(ctag)), dtype=np.int64)
    total = int(counts.sum())
    if total == 0:
        return ctag[:0]
    displ = np.concatenate([[0], np.cumsum(counts)[:-1]])
    out = (np.empty(total, np.int64), np.empty(total, np.int32), np.empty(total, float))
    comm.Allgatherv(ctag, [out[0], counts, displ, MPI.INT64_T])
    comm.Allgatherv(ctype, [out[1], counts, displ, MPI.INT32_T])
    comm.Allgatherv(cq, [out[2], counts, displ, MPI.DOUBLE])
    return out[0]


def _worker_exchange(comm, reps: int) -> list[dict]:
    from mpi4py import MPI

    from epd.callback import Dispatcher

    me = types.SimpleNamespace(comm=comm)
    rows = []
    for k in CHANGES:
        tag = np.arange(k, dtype=np.int64) + comm.Get_rank() * k
        typ = np.ones(k, np.int32)
        q = np.zeros(k)
        packed = np.stack([tag, typ.astype(np.int64)], axis=1)
        for label, fn in (("now: tag+type, 2 collectives", partial(Dispatcher._allgather_changes, me, packed)),
                          ("before: tag+type+q, pickled counts + 3", partial(_old_exchange, comm, tag, typ, q))):
            fn()
            comm.Barrier()
            t0 = time.perf_counter()
            for _ in range(reps):
                fn()
            us = (time.perf_counter() - t0) / reps * 1e6
            rows.append({"part": "exchange", "case": label, "changes_per_rank": k,
                         "us_per_call": comm.allreduce(us, op=MPI.MAX)})
    return rows


def _worker_run(comm, n: int, steps: int, out: Path) -> list[dict]:
    import dataclasses

    from mpi4py import MPI
    from test_run import mini_deck

    from epd.run import run_deck

    rows = []
    for fraction in (0.0, 0.01, 0.1):
        def handler(ctx, fraction=fraction):
            rng = np.random.default_rng(ctx.step)
            k = int(round(fraction * ctx.nlocal))
            if k:
                idx = rng.choice(ctx.nlocal, k, replace=False)
                ctx.type[idx] = 3 - ctx.type[idx]
            ctx.q[:] = 1e-6 * (ctx.step % 7 + 1)  # every charge changes at every call (worst case)

        side = int(np.ceil(np.sqrt(n)))
        deck = mini_deck(n=n, lx=float(side), ly=side + 5.0, spacing=1.0, y0=1.0, jitter=0.05, n_steps=steps,
                         push=0.01, callback_every=10, handlers=[handler], restart_every=0, dump_every=10**9,
                         thermo_every=10**9, processors="* 1 1")
        for ghost_charge in (True, False):
            d = dataclasses.replace(deck, callback=dataclasses.replace(deck.callback, ghost_charge=ghost_charge))
            res = run_deck(d, out / f"f{fraction}_{ghost_charge}", progress=False,
                           comm=comm if comm.Get_size() > 1 else None)
            cb = res.callback or {}
            calls = max(cb.get("calls", 0), 1)
            rows.append({"part": "in a run", "case": f"retype {fraction:.0%}, charges "
                         + ("in the exchange" if ghost_charge else "not exchanged"),
                         "changes_per_rank": int(round(fraction * n / comm.Get_size())),
                         "us_per_call": comm.allreduce(cb.get("ghost_s", 0.0) / calls * 1e6, op=MPI.MAX),
                         "atom_steps_per_s": res.atom_steps_per_s})
    return rows


def _worker(argv):
    from epd.run import world_comm

    n, steps, reps, out = int(argv[0]), int(argv[1]), int(argv[2]), Path(argv[3])
    comm = world_comm()
    if comm is None:
        from mpi4py import MPI

        comm = MPI.COMM_WORLD
    rows = _worker_exchange(comm, reps) + _worker_run(comm, n, steps, out)
    if comm.Get_rank() == 0:
        for r in rows:
            r["ranks"] = comm.Get_size()
        (out / "rows.json").write_text(json.dumps(rows))


def main(argv=None):
    from epd.run import mpirun_command

    ap = C.parser(__doc__)
    ap.add_argument("--particles", type=int, default=5000)
    ap.add_argument("--steps", type=int, default=2000)
    args = ap.parse_args(argv)
    n, steps, reps = (200, 100, 20) if args.tiny else (args.particles, args.steps, 300)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in (1, 2):
            out = Path(tmp) / f"np{k}"
            out.mkdir()
            cmd, env = mpirun_command(k, [])
            cmd = ["nice", *cmd[: cmd.index(sys.executable) + 1], __file__, "--worker", str(n), str(steps), str(reps),
                   str(out)]
            res = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=1800)
            if res.returncode:
                raise SystemExit(f"np {k}: {res.stderr[-2000:]}")
            rows += json.loads((out / "rows.json").read_text())
    C.finish(args.out, "callback_mpi", rows, ["part", "case", "ranks", "changes_per_rank", "us_per_call",
                                              "atom_steps_per_s"], "the callback's collectives under MPI")
    fig, ax, path = C.figure(args.out, "callback_mpi")
    for case in dict.fromkeys(r["case"] for r in rows if r["part"] == "exchange"):
        for k in (1, 2):
            pts = [r for r in rows if r["case"] == case and r["ranks"] == k]
            ax.plot([max(r["changes_per_rank"], 1) for r in pts], [r["us_per_call"] for r in pts], "o-",
                    label=f"{case}, {k} rank(s)")
    ax.set(xscale="log", yscale="log", xlabel="changed atoms per rank per call", ylabel="us per call",
           title="ghost-update exchange")
    ax.legend(fontsize=7)
    C.save(fig, path)
    return rows


if __name__ == "__main__":
    if sys.argv[1:2] == ["--worker"]:
        _worker(sys.argv[2:])
    else:
        main()
