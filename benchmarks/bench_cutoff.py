"""Benchmark: what the cutoff rule's longer tables cost in speed on paper_flocculated.

Runs the shipped paper_flocculated deck side by side, in one run, alternating, best of three each:
*before*: the tables end 100 nm beyond contact (the former fixed numerics.vdw_cutoff_nm, here forced by
numerics.max_cutoff_nm = 100, which the deck warns about), *after*: the cutoff rule (0.05 kT: 537 nm). Prints
the table reach, the neighbours per particle at the start, and atom-steps/s of the whole run (callback and
all) and the ratio.

    nice .venv/bin/python benchmarks/bench_cutoff.py [STEPS]
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from epd.deck import build_deck
from epd.run import run_deck
from epd.scene import load_scene, scene_from_dict


def _deck(max_cutoff_nm: float | None):
    raw = load_scene("paper_flocculated").to_dict()
    if max_cutoff_nm is not None:
        raw["numerics"]["max_cutoff_nm"] = max_cutoff_nm
    return build_deck(scene_from_dict(raw))


def main(argv):
    steps = int(argv[0]) if argv else 40000
    cases = {"before: tables to 100 nm": _deck(100.0), "after: cutoff rule": _deck(None)}
    best: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        for rep in range(3):
            for i, (label, deck) in enumerate(cases.items()):
                res = run_deck(deck, Path(tmp) / f"r{i}_{rep}", steps=steps, progress=False, comm=None)
                if label not in best or res.wall_time_s < best[label].wall_time_s:
                    best[label] = res
    print(f"paper_flocculated, 300 particles, 2D, {steps} steps (dt {cases['after: cutoff rule'].dt_s:.3g} s), "
          "1 rank, best of 3, alternating")
    print(f"{'case':28s} {'h_cut nm':>9s} {'lost kT':>8s} {'atom-steps/s':>13s} {'wall s':>8s}")
    for label, deck in cases.items():
        r = best[label]
        print(f"{label:28s} {deck.table_report['cutoff_h_nm']:9.4g} {deck.table_report['omitted_kT']:8.3g} "
              f"{r.atom_steps_per_s:13.3e} {r.wall_time_s:8.2f}")
    a, b = (best[k].atom_steps_per_s for k in cases)
    print(f"after/before speed: {b / a:.3f} (the longer tables cost {100 * (1 - b / a):.1f} % of the speed)")


if __name__ == "__main__":
    main(sys.argv[1:])
