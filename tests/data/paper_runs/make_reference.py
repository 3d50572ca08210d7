"""Regenerate the reference dumps of the three paper scenes (real runs, thinned).

    .venv/bin/epd run paper_stable -o /tmp/paper/paper_stable --no-progress        # ~6 min
    .venv/bin/epd run paper_flocculated -o /tmp/paper/paper_flocculated --no-progress  # ~7 min
    .venv/bin/epd run paper_coagulated -o /tmp/paper/paper_coagulated --no-progress   # ~35 min
    .venv/bin/python tests/data/paper_runs/make_reference.py /tmp/paper

keeps every frame at a multiple of 0.2 s (11 frames over the 2 s of current) and the run.json
of each run, so tests/analysis/test_paper_states.py analyses real simulation output without
re-running 50 minutes of LAMMPS.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import json

HERE = Path(__file__).resolve().parent
SCENES = ("paper_stable", "paper_flocculated", "paper_coagulated")
EVERY_S = 0.2


def thin(src: Path, dst: Path, dt_s: float) -> int:
    kept = 0
    with src.open() as fh, dst.open("w") as out:
        block: list[str] = []
        for line in fh:
            if line.startswith("ITEM: TIMESTEP") and block:
                kept += _emit(block, out, dt_s)
                block = []
            block.append(line)
        if block:
            kept += _emit(block, out, dt_s)
    return kept


def _emit(block, out, dt_s) -> int:
    t = int(block[1]) * dt_s
    k = round(t / EVERY_S)
    if abs(t - k * EVERY_S) < 0.5 * 0.02:  # the dump interval of the paper scenes is 0.02 s
        out.writelines(block)
        return 1
    return 0


def main(root: str) -> None:
    for scene in SCENES:
        run = Path(root) / scene
        meta = json.loads((run / "run.json").read_text())
        if meta.get("status") != "completed":
            raise SystemExit(f"{run}: status {meta.get('status')!r}, expected 'completed'")
        dst = HERE / scene
        dst.mkdir(exist_ok=True)
        n = thin(run / "dump.lammpstrj", dst / "dump.lammpstrj", meta["dt_s"])
        shutil.copy(run / "run.json", dst / "run.json")
        print(f"{scene}: {n} frames, t = {meta['simulated_time_s']:.3g} s")


if __name__ == "__main__":
    main(sys.argv[1])
