"""Predicted against simulated coagulation times on recorded runs (no new simulation).

    python -m epd.report.tc_validation docs/reproduction/data/runs [--horizon 60] [--json OUT]

Reads every run summary (``<campaign>/<point>/<seed>.json``, epd.report.summary) below the folder, predicts
t_c from the scene each run recorded (epd.predicted_tc.predict_tc; and as the run's state bins see the
chemistry, predict_tc_binned) and compares it with the simulated t_c (the analysis' first time half the zone
is primary-bound):

- runs where both exist: predicted, simulated, their difference and ratio;
- runs that did not coagulate within their duration: whether the prediction agrees (t_c > duration).

Prints one line per point and the summary figures; ``--json`` writes them.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
from pathlib import Path

from ..errors import InputError, UserError


def _params(scene: dict) -> str:
    s, p = scene["suspension"], scene["process"]
    return (f"pH0 {s['ph0']:g}, Mg {s['mg_mM']:g} mM, j {p['current_density_mA_cm2']:g} mA/cm2, "
            f"{s.get('closure', 'paper')}, {p['duration_s']:g} s")


def validate(folder: str | Path, horizon_s: float = 60.0) -> dict:
    """Per point its prediction and runs, and the agreement figures (see the module docstring)."""
    from ..predicted_tc import predict_tc, predict_tc_binned
    from ..scene import scene_from_dict

    files = sorted(Path(folder).glob("*/p*/*.json"))
    if not files:
        raise UserError(f"{folder}: no run summaries (<campaign>/<point>/<seed>.json)")
    cache: dict[str, tuple[float, float]] = {}
    points: dict[tuple[str, str], dict] = {}
    for f in files:
        d = json.loads(f.read_text())
        run, ana = d["run"], d["analysis"]
        sha = run["scene_sha256"]
        if sha not in cache:
            scene = dict(run["scene"])
            sc = scene_from_dict(scene)
            cache[sha] = (predict_tc(sc, horizon_s).t_c_s, predict_tc_binned(sc, horizon_s))
        pt = points.setdefault((d["campaign"], d["point"]), {
            "campaign": d["campaign"], "point": d["point"], "conditions": _params(run["scene"]),
            "predicted_s": cache[sha][0], "binned_s": cache[sha][1], "runs": []})
        pt["runs"].append({"seed": d["seed"], "simulated_s": ana.get("t_c_s"),
                           "duration_s": run["simulated_time_s"], "state": ana["final"].get("state_resolved")})
    both, binned, agree, disagree, agree_b = [], [], 0, 0, 0
    for pt in points.values():
        for r in pt["runs"]:
            if r["simulated_s"] is not None:
                both.append((pt["predicted_s"], r["simulated_s"]))
                binned.append((pt["binned_s"], r["simulated_s"]))
            else:
                agree += pt["predicted_s"] > r["duration_s"]
                disagree += pt["predicted_s"] <= r["duration_s"]
                agree_b += pt["binned_s"] > r["duration_s"]
    finite = [(p, s) for p, s in both if math.isfinite(p)]
    diffs = [p - s for p, s in finite]
    ratios = [p / s for p, s in finite if p > 0]
    figures = {
        "runs": sum(len(p["runs"]) for p in points.values()), "points": len(points),
        "runs_with_both": len(both), "runs_with_both_predicted_finite": len(finite),
        "runs_with_both_predicted_zero": sum(1 for p, _ in finite if p == 0.0),
        "median_abs_difference_s": statistics.median(abs(x) for x in diffs) if diffs else None,
        "max_abs_difference_s": max(abs(x) for x in diffs) if diffs else None,
        "ratios_predicted_over_simulated": sorted(ratios),
        "runs_not_coagulated": agree + disagree, "not_coagulated_predicted_later": agree,
        "not_coagulated_predicted_earlier": disagree, "horizon_s": horizon_s,
        "binned_ratios_over_simulated": sorted(b / s for b, s in binned if 0 < b < math.inf),
        "binned_max_abs_difference_s": max((abs(b - s) for b, s in binned if math.isfinite(b)), default=None),
        "not_coagulated_binned_later": agree_b}
    return {"points": list(points.values()), "figures": figures}


def _t(t: float) -> str:
    return "> horizon" if not math.isfinite(t) else f"{t:.3g} s"


def format_validation(result: dict) -> str:
    lines = []
    for pt in result["points"]:
        pred = pt["predicted_s"]
        sims = ", ".join("-" if r["simulated_s"] is None else f"{r['simulated_s']:.3g}" for r in pt["runs"])
        lines.append(f"{pt['campaign']:16s} {pt['point']}  {pt['conditions']:58s} predicted {_t(pred):>10s}, "
                     f"as binned {_t(pt['binned_s']):>10s}  simulated [{sims}]")
    f = result["figures"]
    lines.append(f"{f['runs']} runs of {f['points']} points; {f['runs_with_both']} runs with a simulated t_c, "
                 f"{f['runs_with_both_predicted_finite']} of them predicted within {f['horizon_s']:g} s "
                 f"({f['runs_with_both_predicted_zero']} predicted 0: no barrier from the start)")
    if f["median_abs_difference_s"] is not None:
        rat = f["ratios_predicted_over_simulated"]
        lines.append(f"  |predicted - simulated|: median {f['median_abs_difference_s']:.3g} s, max "
                     f"{f['max_abs_difference_s']:.3g} s; predicted/simulated where predicted > 0: "
                     + ", ".join(f"{r:.2f}" for r in rat))
    lines.append(f"  {f['runs_not_coagulated']} runs without a simulated t_c: predicted later than their duration "
                 f"{f['not_coagulated_predicted_later']}, earlier {f['not_coagulated_predicted_earlier']}")
    if f["binned_max_abs_difference_s"] is not None:
        lines.append(f"  as the runs' state bins see it: |binned - simulated| max {f['binned_max_abs_difference_s']:.3g} s; "
                     "binned/simulated where binned > 0: "
                     + ", ".join(f"{r:.2f}" for r in f["binned_ratios_over_simulated"])
                     + f"; runs without a simulated t_c binned later than their duration: "
                       f"{f['not_coagulated_binned_later']} of {f['runs_not_coagulated']}")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m epd.report.tc_validation", description=__doc__.splitlines()[0])
    p.add_argument("folder", help="folder of run summaries (<campaign>/<point>/<seed>.json)")
    p.add_argument("--horizon", type=float, default=60.0, help="prediction horizon (s)")
    p.add_argument("--json", help="write the result here")
    args = p.parse_args(argv)
    try:
        res = validate(args.folder, args.horizon)
    except (InputError, UserError, OSError, KeyError, ValueError) as exc:
        print(f"epd tc_validation: error: {exc}", file=sys.stderr)
        return 1
    print(format_validation(res))
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2, default=lambda x: None) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
