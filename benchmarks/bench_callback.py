"""Callback on vs off: the speed of a shipped scene with the real electrolysis callback every 1, 10, 100 steps.

The same deck (paper_stable: 300 particles, every effect, paper numerics) runs side by side in one
process: "off" is the deck without its ``fix external`` (the particles keep their initial state),
"every k" the deck with ``numerics.callback_interval = k``. Cases are interleaved and repeated
(best of R) so that load from other processes hits them alike. Reported: atom-steps/s, the ratio
to "off" (the goal: >= 0.9 at k = 100, >= 0.8 at k = 10), the cost per call
((wall - wall_off) / calls) and the dispatcher's split (handler, ghost update, total in Python).

    .venv/bin/python benchmarks/bench_callback.py [--tiny] [--scene paper_stable] [--steps 30000]
"""

from __future__ import annotations

import dataclasses
import re
import tempfile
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


def main(argv=None):
    ap = C.parser(__doc__)
    ap.add_argument("--scene", default="paper_stable")
    ap.add_argument("--steps", type=int, default=30000)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    steps, reps = (300, 1) if args.tiny else (args.steps, args.repeats)

    from epd.run import build_scene_deck, run_deck

    decks = variants(build_scene_deck(args.scene))
    best: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        run_deck(decks["off"], Path(tmp) / "warmup", steps=min(steps, 2000), progress=False, comm=None)
        for rep in range(reps):
            for key, deck in decks.items():
                r = run_deck(deck, Path(tmp) / f"{key}_{rep}", steps=steps, progress=False, comm=None,
                             chunk_steps=steps)
                if key not in best or r.wall_time_s < best[key].wall_time_s:
                    best[key] = r
    off = best["off"]
    rows = []
    for key, r in best.items():
        cb = r.callback or {}
        calls = cb.get("calls", 0)
        row = {"case": "off" if key == "off" else f"every {key}", "interval": 0 if key == "off" else key,
               "natoms": r.natoms, "steps": r.steps_run, "atom_steps_per_s": r.atom_steps_per_s,
               "ratio_to_off": off.wall_time_s / r.wall_time_s, "calls": calls}
        if calls:
            row["us_per_call"] = (r.wall_time_s - off.wall_time_s) / calls * 1e6
            row["python_us_per_call"] = cb["total_s"] / calls * 1e6
            row["handler_us_per_call"] = cb["handler_s"] / calls * 1e6
            row["ghost_us_per_call"] = cb["ghost_s"] / calls * 1e6
        rows.append(row)
    C.finish(args.out, "callback", rows, ["case", "natoms", "steps", "atom_steps_per_s", "ratio_to_off", "calls",
                                          "us_per_call", "python_us_per_call", "handler_us_per_call",
                                          "ghost_us_per_call"],
             f"callback on vs off: {args.scene}, {steps} steps, best of {reps}, 1 rank")
    fig, ax, path = C.figure(args.out, "callback")
    ks = [r for r in rows if r["interval"]]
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
