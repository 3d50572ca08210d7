"""1 vs 2 MPI ranks at N >= 20,000: in the loop and end to end (``epd run --np K``), dilute and deposited.

paper_stable's physics at N particles (box scaled, see bench_baseline.scene_for), with and without
the electrolysis callback (every 100 steps), run as a user would:

- ``dilute``: ``epd run SCENE --steps S --np K`` from the start (the suspension in the lower part of
  the box);
- ``deposit``: ``epd run --resume DIR --steps S --np K`` from a restart of a deposited state: every
  particle in a hexagonal layer on the cathode (surface gaps of ``--gap-nm``, about 40 um thick at
  N = 20,000), written by a short serial run of the same deck with that data file. Not a grown deposit
  (no run here lasts the seconds of current that grows one at N = 20,000), but its geometry: all
  particles within a thin dense layer at y = 0, where a cut along y would idle a rank.

In-loop: atom-steps/s of the time loop as run.json records it; end to end: the wall time of the whole
command (Python start, imports, deck build, LAMMPS setup, loop, output). Ratios 2 ranks / 1 rank side
by side in one run, interleaved and repeated (best of R): the two cores here are shared with other
work, read the ratio, not the absolute figure.

    .venv/bin/python benchmarks/bench_mpi.py [--tiny] [--sizes 20000] [--steps 3000] [--repeats 2]
"""

from __future__ import annotations

import dataclasses
import json
import math
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import _common as C
import yaml
from bench_baseline import EFFECTS, scene_for


def run(args: list[str], out: Path, np_: int) -> dict:
    cmd = ["nice", sys.executable, "-m", "epd.cli", "run", *args, "--no-progress", "--np", str(np_)]
    t0 = time.perf_counter()
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode:
        raise SystemExit(f"{' '.join(cmd)}: {(res.stdout + res.stderr)[-2000:]}")
    wall = time.perf_counter() - t0
    seg = json.loads((out / "run.json").read_text())["segments"][-1]
    timer = seg.get("lammps_timer") or {}
    return {"end_to_end_s": wall, "loop_s": seg["wall_time_s"], "atom_steps_per_s": seg["atom_steps_per_s"],
            "pair_min_over_max": timer.get("pair_min_over_max"), "nlocal_min_over_max": timer.get("nlocal_min_over_max"),
            "cpu_pct": timer.get("cpu_pct")}


def deposit_data(data: str, gap_nm: float) -> str:
    """The deck's data file with every particle moved into a hexagonal layer on the cathode (2D).

    Reads either data layout of epd decks: ``Atoms # hybrid`` (id type x y z diameter density q) or
    ``Atoms # sphere`` (id type diameter density x y z, then a ``Charges`` section, kept as is).
    """
    sphere = "Atoms # sphere\n\n" in data
    marker = "Atoms # sphere\n\n" if sphere else "Atoms # hybrid\n\n"
    head, body = data.split(marker)
    tail = ""
    if sphere:
        body, charges = body.split("\nCharges\n\n")
        tail = "\nCharges\n\n" + charges
    ix, idiam = (4, 2) if sphere else (2, 5)
    rows = [ln.split() for ln in body.splitlines() if ln.strip()]
    xlo, xhi = (float(v) for v in next(ln for ln in head.splitlines() if ln.endswith("xlo xhi")).split()[:2])
    diam = max(float(r[idiam]) for r in rows)
    d = diam + gap_nm * 1e-3  # centre spacing (um)
    per_row = int((xhi - xlo) // d)
    dx = (xhi - xlo) / per_row
    out = []
    for i, r in enumerate(rows):
        row, col = divmod(i, per_row)
        r = list(r)
        r[ix] = f"{xlo + (col + 0.5 * (row % 2) + 0.25) * dx:.10g}"
        r[ix + 1] = f"{diam / 2 + gap_nm * 1e-3 + row * d * math.sqrt(3) / 2:.10g}"
        out.append(" ".join(r))
    return head + marker + "\n".join(out) + "\n" + tail


def deposited_run(scene_file: Path, folder: Path, gap_nm: float) -> Path:
    """A run folder whose last restart holds the deposited state (a 10-step serial run from it)."""
    from epd.contract import DATA_FILE
    from epd.run import build_scene_deck, run_deck

    deck = build_scene_deck(scene_file)
    deck = dataclasses.replace(deck, files={**deck.files, DATA_FILE: deposit_data(deck.files[DATA_FILE], gap_nm)})
    run_deck(deck, folder, steps=10, progress=False, comm=None)
    return folder


def main(argv=None):
    ap = C.parser(__doc__)
    ap.add_argument("--sizes", type=int, nargs="+", default=[20000])
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--gap-nm", type=float, default=50.0, help="surface gap in the deposited layer")
    args = ap.parse_args(argv)
    sizes, steps, repeats = ([400], 40, 1) if args.tiny else (args.sizes, args.steps, args.repeats)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for n in sizes:
            for cb in ("no callback", "callback every 100"):
                effects = EFFECTS if cb == "no callback" else EFFECTS + ["electrolysis"]
                d = scene_for(n, effects=effects).to_dict()
                d["name"] = f"mpi_n{n}_{'cb' if effects != EFFECTS else 'nocb'}"
                d["numerics"]["callback_interval"] = 100
                f = tmp / f"{d['name']}.yaml"
                f.write_text(yaml.safe_dump(d))
                base = deposited_run(f, tmp / f"{d['name']}_deposit", args.gap_nm)
                for state in ("dilute", "deposit"):
                    best: dict[int, dict] = {}
                    for rep in range(repeats):
                        for k in (1, 2):
                            out = tmp / f"{d['name']}_{state}_np{k}_{rep}"
                            if state == "dilute":
                                r = run([str(f), "-o", str(out), "--steps", str(steps)], out, k)
                            else:
                                shutil.copytree(base, out)
                                r = run(["--resume", str(out), "--steps", str(steps)], out, k)
                            shutil.rmtree(out)
                            for key in ("loop_s", "end_to_end_s"):
                                b = best.setdefault(k, {})
                                if key not in b or r[key] < b[key]:
                                    b[key] = r[key]
                                    if key == "loop_s":
                                        b.update(atom_steps_per_s=r["atom_steps_per_s"],
                                                 pair_min_over_max=r["pair_min_over_max"],
                                                 nlocal_min_over_max=r["nlocal_min_over_max"], cpu_pct=r["cpu_pct"])
                    rows.append({"N": n, "state": state, "case": cb, "steps": steps, "repeats": repeats,
                                 "loop_1rank_atom_steps_per_s": best[1]["atom_steps_per_s"],
                                 "loop_2ranks_atom_steps_per_s": best[2]["atom_steps_per_s"],
                                 "loop_speedup": best[1]["loop_s"] / best[2]["loop_s"],
                                 "end_to_end_1rank_s": best[1]["end_to_end_s"],
                                 "end_to_end_2ranks_s": best[2]["end_to_end_s"],
                                 "end_to_end_speedup": best[1]["end_to_end_s"] / best[2]["end_to_end_s"],
                                 "pair_min_over_max_2ranks": best[2]["pair_min_over_max"],
                                 "nlocal_min_over_max_2ranks": best[2]["nlocal_min_over_max"],
                                 "cpu_pct_1rank": best[1]["cpu_pct"], "cpu_pct_2ranks": best[2]["cpu_pct"]})
    C.finish(args.out, "mpi", rows, ["N", "state", "case", "steps", "loop_1rank_atom_steps_per_s", "loop_speedup",
                                     "end_to_end_1rank_s", "end_to_end_2ranks_s", "end_to_end_speedup",
                                     "pair_min_over_max_2ranks", "nlocal_min_over_max_2ranks", "cpu_pct_1rank",
                                     "cpu_pct_2ranks"],
             "1 vs 2 MPI ranks (epd run --np K)")
    fig, ax, path = C.figure(args.out, "mpi")
    labels = [f"N={r['N']} {r['state']}\n{r['case']}" for r in rows]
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
