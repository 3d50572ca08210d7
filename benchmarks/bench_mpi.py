"""1 vs 2 MPI ranks at N >= 20,000: in the loop and end to end (``epd run --np K``).

paper_stable's physics at N particles (box scaled, see bench_baseline.scene_for), with and without
the electrolysis callback, run with ``epd run SCENE --steps S --np K`` as a user would. In-loop:
atom-steps/s of the time loop as run.json records it; end to end: the wall time of the whole
command (Python start, imports, deck build, LAMMPS setup, loop, output). Ratios 2 ranks / 1 rank
side by side in one run (the two cores here are shared with other work: read the ratio, not the
absolute figure).

    .venv/bin/python benchmarks/bench_mpi.py [--tiny] [--sizes 20000] [--steps 400]
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import _common as C
import yaml
from bench_baseline import EFFECTS, scene_for


def run(scene_file: Path, out: Path, steps: int, np_: int) -> dict:
    cmd = [sys.executable, "-m", "epd.cli", "run", str(scene_file), "-o", str(out), "--steps", str(steps),
           "--no-progress", "--np", str(np_)]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    info = json.loads((out / "run.json").read_text())
    return {"end_to_end_s": wall, "loop_s": info["wall_time_s"], "atom_steps_per_s": info["atom_steps_per_s"]}


def main(argv=None):
    ap = C.parser(__doc__)
    ap.add_argument("--sizes", type=int, nargs="+", default=[20000])
    ap.add_argument("--steps", type=int, default=400)
    args = ap.parse_args(argv)
    sizes, steps = ([400], 40) if args.tiny else (args.sizes, args.steps)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for n in sizes:
            for cb in ("no callback", "callback every 100"):
                effects = EFFECTS if cb == "no callback" else EFFECTS + ["electrolysis"]
                d = scene_for(n, effects=effects).to_dict()
                d["name"] = f"mpi_n{n}_{'cb' if effects != EFFECTS else 'nocb'}"
                f = tmp / f"{d['name']}.yaml"
                f.write_text(yaml.safe_dump(d))
                res = {k: run(f, tmp / f"{d['name']}_np{k}", steps, k) for k in (1, 2)}
                rows.append({"N": n, "case": cb, "steps": steps,
                             "loop_1rank_atom_steps_per_s": res[1]["atom_steps_per_s"],
                             "loop_2ranks_atom_steps_per_s": res[2]["atom_steps_per_s"],
                             "loop_speedup": res[1]["loop_s"] / res[2]["loop_s"],
                             "end_to_end_1rank_s": res[1]["end_to_end_s"],
                             "end_to_end_2ranks_s": res[2]["end_to_end_s"],
                             "end_to_end_speedup": res[1]["end_to_end_s"] / res[2]["end_to_end_s"]})
    C.finish(args.out, "mpi", rows, ["N", "case", "steps", "loop_1rank_atom_steps_per_s", "loop_speedup",
                                     "end_to_end_1rank_s", "end_to_end_2ranks_s", "end_to_end_speedup"],
             "1 vs 2 MPI ranks (epd run --np K)")
    fig, ax, path = C.figure(args.out, "mpi")
    labels = [f"N={r['N']}\n{r['case']}" for r in rows]
    xs = range(len(rows))
    ax.bar([x - 0.2 for x in xs], [r["loop_speedup"] for r in rows], 0.4, label="time loop")
    ax.bar([x + 0.2 for x in xs], [r["end_to_end_speedup"] for r in rows], 0.4, label="end to end")
    ax.axhline(2.0, color="k", lw=0.8, ls="--")
    ax.set_xticks(list(xs), labels)
    ax.set(ylabel="speed-up 2 ranks / 1 rank", title="MPI on 2 cores")
    ax.legend()
    C.save(fig, path)
    return rows


if __name__ == "__main__":
    main()
