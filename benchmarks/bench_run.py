"""Benchmark of the run driver: the cost of Python in the LAMMPS time loop.

Prints atom-steps/s side by side, in one run, for: no callback; the callback every 1, 10, 100 and
1000 steps (a handler that reads its context and changes nothing); and the ghost update after a
handler that re-types 1 % of the particles each call, with the update on and off. The per-call
cost is (wall time with callback - without) / calls, and the dispatcher's own split
(handler, ghost update).

    .venv/bin/python benchmarks/bench_run.py [--tiny] [--out DIR] [--particles N] [--steps S]
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import _common as C
import numpy as np
from test_run import mini_deck

from epd.run import run_deck


def _deck(n, steps, every, handlers):
    side = int(np.ceil(np.sqrt(n)))
    lx = side * 1.0
    return mini_deck(n=n, lx=lx, ly=lx + 5.0, spacing=1.0, y0=1.0, jitter=0.05, n_steps=steps, push=0.01,
                     callback_every=every, handlers=handlers, restart_every=0, dump_every=10**9,
                     thermo_every=10**9)


def _noop(ctx):
    _ = ctx.x_m[:, 1].mean() if ctx.nlocal else 0.0


def _retype(fraction):
    rng = np.random.default_rng(0)

    def handler(ctx):
        k = max(1, int(fraction * ctx.nlocal))
        idx = rng.choice(ctx.nlocal, k, replace=False)
        ctx.type[idx] = 3 - ctx.type[idx]

    return handler


def main(argv=None):
    ap = C.parser(__doc__)
    ap.add_argument("--particles", type=int, default=2000)
    ap.add_argument("--steps", type=int, default=4000)
    args = ap.parse_args(argv)
    n, steps = (50, 200) if args.tiny else (args.particles, args.steps)
    cases = [("no callback", None, [], True)]
    cases += [(f"callback every {k}", k, [_noop], True) for k in (1, 10, 100, 1000)]
    cases += [("retype 1 %, every 10, ghost update on", 10, [_retype(0.01)], True),
              ("retype 1 %, every 10, ghost update off", 10, [_retype(0.01)], False),
              ("retype 1 %, every 1, ghost update on", 1, [_retype(0.01)], True),
              ("retype 1 %, every 1, ghost update off", 1, [_retype(0.01)], False)]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        run_deck(_deck(n, steps // 4, None, []), Path(tmp) / "warmup", progress=False, comm=None)
        for i, (label, every, handlers, ghost) in enumerate(cases):
            deck = _deck(n, steps, every, handlers)
            best = None
            for rep in range(2):  # best of two
                res = run_deck(deck, Path(tmp) / f"r{i}_{rep}", progress=False, comm=None, chunk_steps=steps,
                               ghost_sync=ghost)
                if best is None or res.wall_time_s < best.wall_time_s:
                    best = res
            rows.append((label, best))
    base = rows[0][1].wall_time_s
    out_rows = []
    for label, r in rows:
        cb = r.callback or {}
        calls = cb.get("calls", 0)
        out_rows.append({"case": label, "atom_steps_per_s": r.atom_steps_per_s, "calls": calls,
                         "us_per_call": (r.wall_time_s - base) / calls * 1e6 if calls else "",
                         "handler_us": cb["handler_s"] / calls * 1e6 if calls else "",
                         "ghost_us": cb["ghost_s"] / calls * 1e6 if calls else ""})
    C.write_csv(args.out, "run", out_rows)
    fig, ax, path = C.figure(args.out, "run")
    ax.barh([r["case"] for r in out_rows], [r["atom_steps_per_s"] for r in out_rows])
    ax.set(xlabel="atom-steps / s", title=f"run driver, {n} particles (no-op handlers)")
    C.save(fig, path)
    print(f"run driver benchmark: {n} particles, 2D, pair table + fix brownian, {steps} steps, 1 rank")
    print(f"{'case':42s} {'atom-steps/s':>13s} {'calls':>6s} {'us/call':>9s} {'handler us':>11s} {'ghost us':>9s}")
    for label, r in rows:
        cb = r.callback
        if cb and cb["calls"]:
            per_call = (r.wall_time_s - base) / cb["calls"] * 1e6
            h = cb["handler_s"] / cb["calls"] * 1e6
            g = cb["ghost_s"] / cb["calls"] * 1e6
            print(f"{label:42s} {r.atom_steps_per_s:13.3e} {cb['calls']:6d} {per_call:9.1f} {h:11.1f} {g:9.1f}")
        else:
            print(f"{label:42s} {r.atom_steps_per_s:13.3e} {'-':>6s} {'-':>9s} {'-':>11s} {'-':>9s}")


if __name__ == "__main__":
    main()
