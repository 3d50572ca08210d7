"""Startup: ``epd --help``, and deck-and-startup time per shipped scene.

For each shipped scene, measured in fresh processes (best of R): ``epd --help``; ``epd deck SCENE
-o DIR`` (imports, scene, tables, files); and, in one process, the split of a run's start:
imports, ``build_deck`` (Python: model, tables, text), LAMMPS setup (``commands_string`` of the
setup: reading data and tables) and the first 0-step run (neighbour lists, initial forces).

    .venv/bin/python benchmarks/bench_startup.py [--tiny] [--scenes ...] [--repeats 3]
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import _common as C

SPLIT = r"""
import json, os, sys, time
t0 = time.perf_counter()
from epd.run import build_scene_deck
from epd.lammps_runtime import new_lammps
t1 = time.perf_counter()
deck = build_scene_deck(sys.argv[1])
t2 = time.perf_counter()
os.chdir(sys.argv[2]); deck.write(".")
t3 = time.perf_counter()
lmp = new_lammps(log="none")
if deck.callback is not None:  # arm the deck's guarded fix external, as epd run does
    from epd.contract import ARM_CALLBACK
    lmp.command(ARM_CALLBACK)
lmp.commands_string(deck.setup)
if deck.callback is not None:  # run 0 calls the callback once
    lmp.set_fix_external_callback(deck.callback.fix_id, lambda *a: None)
t4 = time.perf_counter()
lmp.command("run 0 post no")
t5 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "build_deck_s": t2 - t1, "write_s": t3 - t2,
                  "lammps_setup_s": t4 - t3, "first_run0_s": t5 - t4, "natoms": lmp.get_natoms(),
                  "table_MB": sum(len(v) for v in deck.files.values()) / 2**20}))
"""


def timed(cmd, cwd=None) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=cwd)
    return time.perf_counter() - t0


def main(argv=None):
    from epd.scene import shipped_scenes

    ap = C.parser(__doc__)
    ap.add_argument("--scenes", nargs="+", default=None)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    scenes = ["two_particles"] if args.tiny else (args.scenes or shipped_scenes())
    reps = 1 if args.tiny else args.repeats
    epd = [sys.executable, "-m", "epd.cli"]
    rows = [{"scene": "(epd --help)", "cli_s": min(timed([*epd, "--help"]) for _ in range(reps))}]
    with tempfile.TemporaryDirectory() as tmp:
        for s in scenes:
            row = {"scene": s}
            row["cli_s"] = min(timed([*epd, "deck", s, "-o", f"{tmp}/{s}_{k}"]) for k in range(reps))
            best = None
            for k in range(reps):
                d = Path(tmp, f"{s}_split{k}")
                d.mkdir()
                out = subprocess.run([sys.executable, "-c", SPLIT, s, str(d)], check=True, capture_output=True,
                                     text=True)
                split = json.loads(out.stdout.strip().splitlines()[-1])
                total = sum(v for k2, v in split.items() if k2.endswith("_s"))
                if best is None or total < best["startup_total_s"]:
                    best = {**split, "startup_total_s": total}
            row.update(best)
            rows.append(row)
    C.finish(args.out, "startup", rows, ["scene", "cli_s", "natoms", "table_MB", "import_s", "build_deck_s",
                                         "write_s", "lammps_setup_s", "first_run0_s", "startup_total_s"],
             f"startup: `epd --help`, `epd deck SCENE` (cli_s, fresh process) and a run's start split, best of {reps}")
    fig, ax, path = C.figure(args.out, "startup")
    sc = [r for r in rows if "import_s" in r]
    parts = ["import_s", "build_deck_s", "write_s", "lammps_setup_s", "first_run0_s"]
    bottom = [0.0] * len(sc)
    for p in parts:
        vals = [r[p] for r in sc]
        ax.barh([r["scene"] for r in sc], vals, left=bottom, label=p[:-2])
        bottom = [b + v for b, v in zip(bottom, vals, strict=True)]
    ax.set(xlabel="seconds", title="start of a run, per shipped scene")
    ax.legend()
    C.save(fig, path)
    return rows


if __name__ == "__main__":
    main()
