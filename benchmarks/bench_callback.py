"""Callback on vs off: the speed of a shipped scene with the real electrolysis callback every 1, 10, 100 steps.

The same deck (paper_stable: 300 particles, every effect, paper numerics) runs side by side in one
process: "off" is the deck without its ``fix external`` (the particles keep their initial state),
"every k" the deck with ``numerics.callback_interval = k``. Cases are interleaved and repeated
(best of R) so that load from other processes hits them alike. The figure of merit is the CPU time
of this process in the time loop (``time.process_time`` of a run of S steps minus that of a run of
100 steps, which removes setup): on a machine shared with other work it is much less noisy than wall
time (both are reported). Reported: the ratio of speed to "off" (the goal: >= 0.9 at k = 100,
>= 0.8 at k = 10), the cost per call ((cpu - cpu_off) / calls) and the dispatcher's split (handler,
ghost update, total in Python, wall clock).

    .venv/bin/python benchmarks/bench_callback.py [--tiny] [--scene paper_stable] [--steps 30000]
"""

from __future__ import annotations

import dataclasses
import re
import tempfile
import time
from pathlib import Path

import _common as C

INTERVALS = (1, 10, 100)


def variants(deck):
    """{"off": deck without the callback, 1: every step, 10, 100}."""
    off_setup = "\n".join(ln for ln in deck.setup.splitlines() if not ln.startswith("fix epd_callback "))
    out = {"off": dataclasses.replace(deck, setup=off_setup + "\n", callback=None)}
    for k in INTERVALS:
        setup = re.sub(r"^(variable callback_every\s+equal\s+)\d+", rf"\g<1>{k}", deck.setup, flags=re.M)
        out[k] = dataclasses.replace(deck, setup=setup, callback=dataclasses.replace(deck.callback, every=k))
    return out


def hot_dispatch_us(deck, calls: int) -> float:
    """CPU us per ``Dispatcher.dispatch`` called in a tight loop (warm caches; no LAMMPS steps between calls)."""
    import os
    import timeit

    from epd.callback import Dispatcher, property_atom_names
    from epd.contract import ARM_CALLBACK
    from epd.lammps_runtime import new_lammps

    cwd = os.getcwd()
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)
        try:
            deck.write(".")
            lmp = new_lammps(log="none")
            lmp.command(ARM_CALLBACK)  # arm the deck's guarded fix external, as epd run does
            lmp.commands_string(deck.setup)
            disp = Dispatcher(lmp, deck.callback.fix_id, deck.callback.handlers, deck.dt_s,
                              prop_names=property_atom_names(deck.setup))
            disp.install()
            lmp.command("run 200 post no")
            nlocal = int(lmp.extract_global("nlocal"))
            step = [10**6]

            def call():
                step[0] += 100
                disp.dispatch(step[0], nlocal)

            for _ in range(50):
                call()
            best = min(timeit.repeat(call, number=calls, repeat=5, timer=time.process_time))
            lmp.close()
        finally:
            os.chdir(cwd)
    return best / calls * 1e6


def main(argv=None):
    ap = C.parser(__doc__)
    ap.add_argument("--scene", default="paper_stable")
    ap.add_argument("--steps", type=int, default=30000)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    steps, reps = (300, 1) if args.tiny else (args.steps, args.repeats)

    from epd.run import build_scene_deck, run_deck

    decks = variants(build_scene_deck(args.scene))
    short = 100
    best: dict = {}

    def cpu_run(deck, folder, n):
        t0 = time.process_time()
        r = run_deck(deck, folder, steps=n, progress=False, comm=None, chunk_steps=n)
        return time.process_time() - t0, r

    with tempfile.TemporaryDirectory() as tmp:
        run_deck(decks["off"], Path(tmp) / "warmup", steps=min(steps, 2000), progress=False, comm=None)
        for rep in range(reps):
            for key, deck in decks.items():
                c_short, _ = cpu_run(deck, Path(tmp) / f"{key}_{rep}s", short)
                c_full, r = cpu_run(deck, Path(tmp) / f"{key}_{rep}", steps)
                cpu = max(c_full - c_short, 1e-9)
                if key not in best or cpu < best[key][0]:
                    best[key] = (cpu, r)
    cpu_off, off = best["off"]
    rows = []
    for key, (cpu, r) in best.items():
        cb = r.callback or {}
        calls = cb.get("calls", 0)
        row = {"case": "off" if key == "off" else f"every {key}", "interval": 0 if key == "off" else key,
               "natoms": r.natoms, "steps": r.steps_run, "loop_cpu_s": cpu,
               "atom_steps_per_cpu_s": r.natoms * (steps - short) / cpu, "ratio_to_off": cpu_off / cpu,
               "wall_ratio_to_off": off.wall_time_s / r.wall_time_s, "calls": calls}
        if calls:
            row["us_per_call"] = (cpu - cpu_off) / (calls * (steps - short) / steps) * 1e6
            row["python_us_per_call"] = cb["total_s"] / calls * 1e6
            row["handler_us_per_call"] = cb["handler_s"] / calls * 1e6
            row["ghost_us_per_call"] = cb["ghost_s"] / calls * 1e6
        rows.append(row)
    rows.append({"case": "hot dispatch (Python only)", "interval": -1, "natoms": off.natoms,
                 "python_us_per_call": hot_dispatch_us(decks[100], 200 if args.tiny else 3000)})
    C.finish(args.out, "callback", rows, ["case", "natoms", "steps", "atom_steps_per_cpu_s", "ratio_to_off",
                                          "wall_ratio_to_off", "calls",
                                          "us_per_call", "python_us_per_call", "handler_us_per_call",
                                          "ghost_us_per_call"],
             f"callback on vs off: {args.scene}, {steps} steps, best of {reps}, 1 rank")
    fig, ax, path = C.figure(args.out, "callback")
    ks = [r for r in rows if r["interval"] > 0]
    ax.semilogx([r["interval"] for r in ks], [r["ratio_to_off"] for r in ks], "o-", label="measured")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.plot([10, 100], [0.8, 0.9], "rv", label="goal")
    ax.set(xlabel="callback interval (steps)", ylabel="speed / speed without callback", ylim=(0, 1.05),
           title=f"{args.scene}: cost of the electrolysis callback")
    ax.legend()
    C.save(fig, path)
    return rows


if __name__ == "__main__":
    main()
