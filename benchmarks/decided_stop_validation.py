"""Validation of the decided-stop rule (docs/analysis.md "Stopping when the outcome is decided").

Each (point, seed) runs twice from the same scene and seed: with ``process.stop: decided`` (the run may end
at a chunk end once the rule fires) and with ``process.stop: duration`` (the continued run: the same
trajectory up to the stop, chunking and the rule's reads do not change it, then on to the full duration).
Both are analysed as a campaign's runs are (epd.analysis.DepositAnalysis on the dump); the record keeps per
pair the stop step and time, the rule's evidence, the final state, t_c, packing and deposit of both, the
state of the continued run at the stop step (same trajectory: must equal the stopped run's) and the wall
times.

    nice .venv/bin/python benchmarks/decided_stop_validation.py --work /tmp/decided_validation \\
        --record benchmarks/records/decided_stop_validation

writes ``<record>.json`` and ``<record>.csv``.
"""

from __future__ import annotations

import argparse
import copy
import csv
import json
import math
import platform
import time
from pathlib import Path

BASE = {
    "particles": {"count": 80},
    "suspension": {"ph0": 4.0, "mg_mM": 8.0},
    "process": {"current_density_mA_cm2": 0.2, "duration_s": 0.1},
    "domain": {"dimension": 2, "size_um": [20.0, 30.0], "suspension": {"y_min_um": 1.0, "fraction": 0.3}},
    "effects": ["van_der_waals", "double_layer", "contact", "drag", "brownian", "drift", "electrolysis", "electrode"],
    "integrator": "brownian",
    "numerics": {"contact_softening": 1.0e-5, "h_min_nm": 2.0, "dt_safety": 1.0, "table_max_points": 60000,
                 "state_bins": 4, "callback_interval": 100},
    "outputs": {"dump_interval_s": 0.002, "thermo_interval_s": 0.002, "restart_interval_s": 0.05},
}
#: label -> overrides (section -> {key: value})
POINTS = {
    "mg8_phi0.2": {"suspension": {"mg_mM": 8.0}, "domain.suspension": {"fraction": 0.2}},
    "mg8_phi0.4": {"suspension": {"mg_mM": 8.0}, "domain.suspension": {"fraction": 0.4}},
    "mg20_phi0.3": {"suspension": {"mg_mM": 20.0}, "domain.suspension": {"fraction": 0.3}},
    "mg12_phi0.3": {"suspension": {"mg_mM": 12.0}, "domain.suspension": {"fraction": 0.3}},
    # a control: a barrier of hundreds of kT, the rule must never fire
    "mg0.02_phi0.3": {"suspension": {"mg_mM": 0.02}, "domain.suspension": {"fraction": 0.3}},
}
SEEDS = (1, 2, 3)


def scene(label: str, seed: int, stop: str, duration_s: float) -> dict:
    d = copy.deepcopy(BASE)
    d["name"] = f"val_{label.replace('.', 'p')}_s{seed}_{stop}"
    for where, kv in POINTS[label].items():
        cur = d
        for part in where.split("."):
            cur = cur[part]
        cur.update(kv)
    d["process"].update(stop=stop, duration_s=duration_s)
    d["numerics"]["seed"] = seed
    return d


def analyse(folder: Path) -> dict:
    from epd.analysis import DepositAnalysis, open_dump

    a = DepositAnalysis(open_dump(folder / "dump.lammpstrj")).run()
    r = a.results
    return {"a": a, "state": a.final.get("state_resolved"), "t_c_s": a.t_c_s,
            "packing_density": a.final.get("packing_density"), "deposit_count": a.final.get("deposit_count"),
            "f_primary": a.final.get("f_primary"), "steps": [int(s) for s in r.step],
            "states": list(r.state_resolved)}


def run_one(d: dict, folder: Path) -> tuple[dict, float]:
    from epd.deck import build_deck
    from epd.run import run_deck
    from epd.scene import scene_from_dict

    t0 = time.perf_counter()
    run_deck(build_deck(scene_from_dict(d)), folder, progress=False, comm=None, overwrite=True)
    return json.loads((folder / "run.json").read_text()), time.perf_counter() - t0


def _clean(v):
    return None if isinstance(v, float) and not math.isfinite(v) else v


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, default=Path("/tmp/decided_validation"))
    ap.add_argument("--record", type=Path, default=Path("benchmarks/records/decided_stop_validation"))
    ap.add_argument("--duration-s", type=float, default=0.1)
    ap.add_argument("--points", nargs="*", default=list(POINTS))
    ap.add_argument("--seeds", nargs="*", type=int, default=list(SEEDS))
    args = ap.parse_args(argv)
    rows = []
    t_all = time.perf_counter()
    for label in args.points:
        for seed in args.seeds:
            stop_dir = args.work / f"{label}_s{seed}_decided"
            full_dir = args.work / f"{label}_s{seed}_duration"
            run_s, wall_s = run_one(scene(label, seed, "decided", args.duration_s), stop_dir)
            run_f, wall_f = run_one(scene(label, seed, "duration", args.duration_s), full_dir)
            a_s, a_f = analyse(stop_dir), analyse(full_dir)
            st = run_s.get("stopped")
            at = st["at_step"] if st else None
            # the continued run's state at the stop step (the same trajectory up to there)
            at_state = None
            if at is not None and at in a_f["steps"]:
                at_state = a_f["states"][a_f["steps"].index(at)]
            row = {"point": label, "seed": seed, "natoms": run_s["natoms"], "dt_s": run_s["dt_s"],
                   "duration_s": args.duration_s, "stopped": st is not None,
                   "stopped_at_s": st["at_time_s"] if st else None, "stopped_at_step": at,
                   "zone_locked_fraction": st["evidence"]["zone_locked_fraction"] if st else None,
                   "shallowest_locked_depth_kT": st["evidence"]["shallowest_locked_depth_kT"] if st else None,
                   "state_stopped": a_s["state"], "state_continued": a_f["state"],
                   "state_continued_at_stop": at_state,
                   "same_state": a_s["state"] == a_f["state"],
                   "t_c_stopped_s": a_s["t_c_s"], "t_c_continued_s": a_f["t_c_s"],
                   "packing_stopped": _clean(a_s["packing_density"]), "packing_continued": _clean(a_f["packing_density"]),
                   "deposit_stopped": a_s["deposit_count"], "deposit_continued": a_f["deposit_count"],
                   "f_primary_stopped": _clean(a_s["f_primary"]), "f_primary_continued": _clean(a_f["f_primary"]),
                   "wall_stopped_s": round(wall_s, 2), "wall_continued_s": round(wall_f, 2),
                   "loop_wall_stopped_s": run_s["wall_time_s"], "loop_wall_continued_s": run_f["wall_time_s"]}
            rows.append(row)
            print(json.dumps(row), flush=True)
    record = {"what": "decided-stop rule: stopped runs continued to their full duration",
              "command": "nice .venv/bin/python benchmarks/decided_stop_validation.py",
              "machine": f"{platform.node()} {platform.machine()}, {platform.processor() or 'cpu'} (2 cores shared, "
                         "loaded)",
              "base_scene": BASE, "points": POINTS, "seeds": list(args.seeds), "duration_s": args.duration_s,
              "wall_s": round(time.perf_counter() - t_all, 1), "rows": rows}
    args.record.parent.mkdir(parents=True, exist_ok=True)
    args.record.with_suffix(".json").write_text(json.dumps(record, indent=1) + "\n")
    with args.record.with_suffix(".csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
