"""Benchmark: what the cutoff rule's longer tables cost in speed on paper_flocculated.

Runs the shipped paper_flocculated deck side by side, in one run, alternating, best of three each:
*before*: the tables end 100 nm beyond contact (the former fixed numerics.vdw_cutoff_nm, here forced by
numerics.max_cutoff_nm = 100, which the deck warns about), *after*: the cutoff rule (0.05 kT: 537 nm). Prints
the table reach, the neighbours per particle at the start, and atom-steps/s of the whole run (callback and
all) and the ratio.

    nice .venv/bin/python benchmarks/bench_cutoff.py [--steps N] [--tiny] [--out DIR]
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import _common as C

from epd.deck import build_deck
from epd.run import run_deck
from epd.scene import load_scene, scene_from_dict


def _deck(max_cutoff_nm: float | None):
    raw = load_scene("paper_flocculated").to_dict()
    if max_cutoff_nm is not None:
        raw["numerics"]["max_cutoff_nm"] = max_cutoff_nm
    return build_deck(scene_from_dict(raw))


def main(argv=None):
    ap = C.parser(__doc__)
    ap.add_argument("--steps", type=int, default=40000)
    args = ap.parse_args(argv)
    steps, repeats = (200, 1) if args.tiny else (args.steps, 3)
    cases = {"before: tables to 100 nm": _deck(100.0), "after: cutoff rule": _deck(None)}
    best: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        for rep in range(repeats):
            for i, (label, deck) in enumerate(cases.items()):
                res = run_deck(deck, Path(tmp) / f"r{i}_{rep}", steps=steps, progress=False, comm=None)
                if label not in best or res.wall_time_s < best[label].wall_time_s:
                    best[label] = res
    a = best["before: tables to 100 nm"].atom_steps_per_s
    rows = [{"case": label, "cutoff_h_nm": deck.table_report["cutoff_h_nm"],
             "omitted_kT": deck.table_report["omitted_kT"], "atom_steps_per_s": best[label].atom_steps_per_s,
             "wall_s": best[label].wall_time_s, "ratio_to_before": best[label].atom_steps_per_s / a}
            for label, deck in cases.items()]
    C.finish(args.out, "cutoff", rows, list(rows[0]),
             f"paper_flocculated, 300 particles, 2D, {steps} steps, 1 rank, best of {repeats}, alternating")
    fig, ax, path = C.figure(args.out, "cutoff")
    ax.barh([r["case"] for r in rows], [r["atom_steps_per_s"] for r in rows])
    ax.set(xlabel="atom-steps / s", title="what the cutoff rule's longer tables cost")
    C.save(fig, path)
    b = rows[1]["atom_steps_per_s"]
    print(f"after/before speed: {b / a:.3f} (the longer tables cost {100 * (1 - b / a):.1f} % of the speed)")


if __name__ == "__main__":
    main()
