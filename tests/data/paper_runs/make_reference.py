"""Regenerate the reference dumps of the three paper scenes (real runs, shortened, thinned).

    nice .venv/bin/python tests/data/paper_runs/make_reference.py run /tmp/paper paper_stable paper_flocculated
    nice .venv/bin/python tests/data/paper_runs/make_reference.py run /tmp/paper paper_coagulated
    .venv/bin/python tests/data/paper_runs/make_reference.py /tmp/paper

``run`` runs each shipped scene for DURATION_S (not the scene's 2 s: the states are clear well
before; the scene's duration is shortened in the run's scene and run.json says so); the last
command keeps every frame at a multiple of EVERY_S and the run.json of each run, so
tests/analysis/test_paper_states.py analyses real simulation output without re-running LAMMPS.
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
SCENES = ("paper_stable", "paper_flocculated", "paper_coagulated")
#: simulated seconds of the reference runs (the shipped scenes run 2 s; the stable deposit needs all of them)
DURATION_S = {"paper_stable": 2.0, "paper_flocculated": 1.0, "paper_coagulated": 0.4}
EVERY_S = {"paper_stable": 0.2, "paper_flocculated": 0.2, "paper_coagulated": 0.1}


def run(root: str, scenes) -> None:
    from epd.deck import build_deck
    from epd.run import run_deck
    from epd.scene import load_scene, scene_from_dict

    for scene in scenes:
        raw = load_scene(scene).to_dict()
        raw["process"]["duration_s"] = DURATION_S[scene]
        deck = build_deck(scene_from_dict(raw))
        res = run_deck(deck, Path(root) / scene, progress=False)
        print(f"{scene}: {res.last_step} steps, {res.wall_time_s:.0f} s wall, {res.atom_steps_per_s:.3g} atom-steps/s")


def thin(src: Path, dst: Path, dt_s: float, every_s: float) -> int:
    kept = 0
    with src.open() as fh, dst.open("w") as out:
        block: list[str] = []
        for line in fh:
            if line.startswith("ITEM: TIMESTEP") and block:
                kept += _emit(block, out, dt_s, every_s)
                block = []
            block.append(line)
        if block:  # the last frame always (the end of the run need not fall on a multiple of every_s)
            out.writelines(block)
            kept += 1
    return kept


def _emit(block, out, dt_s, every_s) -> int:
    t = int(block[1]) * dt_s
    k = round(t / every_s)
    if abs(t - k * every_s) < 0.5 * 0.02:  # the dump interval of the paper scenes is 0.02 s
        out.writelines(block)
        return 1
    return 0


def main(root: str) -> None:
    for scene in SCENES:
        run_dir = Path(root) / scene
        meta = json.loads((run_dir / "run.json").read_text())
        if meta.get("status") != "completed":
            raise SystemExit(f"{run_dir}: status {meta.get('status')!r}, expected 'completed'")
        dst = HERE / scene
        dst.mkdir(exist_ok=True)
        n = thin(run_dir / "dump.lammpstrj", dst / "dump.lammpstrj", meta["dt_s"], EVERY_S[scene])
        shutil.copy(run_dir / "run.json", dst / "run.json")
        print(f"{scene}: {n} frames, t = {meta['simulated_time_s']:.3g} s")


if __name__ == "__main__":
    if sys.argv[1] == "run":
        run(sys.argv[2], sys.argv[3:] or SCENES)
    else:
        main(sys.argv[1])
