"""Cost per atom-step from N = 300 to 100,000 particles, 2D and 3D, one rank.

paper_stable's physics without electrolysis (bulk state; see bench_baseline.scene_for) with the box
scaled to keep the suspension fraction; each size runs about the same number of atom-steps. Reported:
ns per atom-step (CPU time of the loop: a run of S steps minus a run of S/10, so setup cancels; CPU
time is robust on a shared machine) and its ratio to the smallest N of the same dimension, plus the
wall-clock figure and the deck build time.
``--extra "CMD"`` appends LAMMPS commands to every deck (e.g. ``"atom_modify sort 0 0.0"``) and
``--label`` names that variant in the CSV, for the study of why the cost grows with N.

    .venv/bin/python benchmarks/bench_scaling.py [--tiny] [--dims 2 3] [--sizes ...] [--extra CMD]
"""

from __future__ import annotations

import dataclasses
import tempfile
import time
from pathlib import Path

import _common as C
from bench_baseline import scene_for

SIZES = [300, 1000, 3000, 10000, 30000, 100000]


def measure(n: int, dim: int, atom_steps: float, tmp: Path, extra: str = "", repeats: int = 1) -> dict:
    from epd.run import build_scene_deck, run_deck

    t0 = time.perf_counter()
    deck = build_scene_deck(scene_for(n, dimension=dim))
    build_s = time.perf_counter() - t0
    if extra:
        deck = dataclasses.replace(deck, setup=deck.setup + "\n" + extra.replace(";", "\n") + "\n")
    steps = max(40, int(atom_steps / n))
    short = max(4, steps // 10)
    best = None
    for rep in range(repeats):
        c0 = time.process_time()
        run_deck(deck, tmp / f"d{dim}n{n}r{rep}s", steps=short, progress=False, comm=None, chunk_steps=short)
        c1 = time.process_time()
        r = run_deck(deck, tmp / f"d{dim}n{n}r{rep}", steps=steps, progress=False, comm=None, chunk_steps=steps)
        cpu = (time.process_time() - c1) - (c1 - c0)  # setup cancels: the loop's CPU for steps - short
        if best is None or cpu < best[0]:
            best = (cpu, r, timing_breakdown(tmp / f"d{dim}n{n}r{rep}" / "log.lammps", n * steps))
    cpu, r, parts = best
    ns = cpu / (n * (steps - short)) * 1e9
    if ns <= 0:  # runs so short that setup noise dominates (--tiny): the wall-clock figure instead
        ns = 1e9 / r.atom_steps_per_s
    return {"dim": dim, "N": n, "steps": steps, "ns_per_atom_step": ns,
            "wall_ns_per_atom_step": 1e9 / r.atom_steps_per_s, "deck_build_s": build_s, **parts}


def timing_breakdown(log: Path, atom_steps: int) -> dict:
    """LAMMPS's own timer split of the last run in ``log`` (Pair, Neigh, Comm, Modify, Other), wall ns per atom-step."""
    import re

    try:
        text = log.read_text()
    except OSError:
        return {}
    last = text.rsplit("MPI task timing breakdown", 1)[-1]
    out = {}
    for line in last.splitlines():
        m = re.match(r"^(Pair|Neigh|Comm|Modify|Other)\s*\|(.*)$", line)
        if m:
            avg = m.group(2).split("|")[1].strip()
            out[f"{m.group(1).lower()}_wall_ns"] = float(avg) / atom_steps * 1e9 if avg else 0.0
    return out


def main(argv=None):
    ap = C.parser(__doc__)
    ap.add_argument("--dims", type=int, nargs="+", default=[2, 3])
    ap.add_argument("--sizes", type=int, nargs="+", default=SIZES)
    ap.add_argument("--atom-steps", type=float, default=1.5e7)
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--extra", default="", help="LAMMPS commands appended to each deck (';' separates)")
    ap.add_argument("--label", default="as shipped")
    args = ap.parse_args(argv)
    sizes, atom_steps, reps = ([60, 200], 2e4, 1) if args.tiny else (args.sizes, args.atom_steps, args.repeats)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for dim in args.dims:
            for n in sizes:
                row = measure(n, dim, atom_steps, Path(tmp), args.extra, reps)
                row["variant"] = args.label
                rows.append(row)
                print(f"   {dim}D N={n}: {row['ns_per_atom_step']:.1f} ns/atom-step", flush=True)
    for r in rows:
        ref = next(x for x in rows if x["dim"] == r["dim"])
        r["ratio_to_smallest"] = r["ns_per_atom_step"] / ref["ns_per_atom_step"]
    name = "scaling" if not args.extra else "scaling_" + "".join(c if c.isalnum() else "_" for c in args.label)
    C.finish(args.out, name, rows, ["variant", "dim", "N", "steps", "ns_per_atom_step", "ratio_to_smallest",
                                    "pair_wall_ns", "neigh_wall_ns", "modify_wall_ns", "deck_build_s"],
             f"cost per atom-step vs N, 1 rank ({args.label})")
    fig, ax, path = C.figure(args.out, name)
    for dim in args.dims:
        rr = [r for r in rows if r["dim"] == dim]
        ax.semilogx([r["N"] for r in rr], [r["ns_per_atom_step"] for r in rr], "o-", label=f"{dim}D")
    ax.set(xlabel="particles", ylabel="ns per atom-step", ylim=(0, None), title=f"cost per atom-step ({args.label})")
    ax.legend()
    C.save(fig, path)
    return rows


if __name__ == "__main__":
    main()
