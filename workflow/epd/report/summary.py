"""Per-run summaries: the small JSON the report keeps of each run (docs/reproduction/data/runs/).

A summary copies, from its run folder and the run's Snakemake jobs, only what the report uses:
identity (run id, campaign, point, label, seed, scene sha256, epd version and source commit), the
run (wall time, steps, dt, simulated time, particles, the scene), the analysis (``final`` values and
t_c) and the benchmark rows (wall and CPU time of the run and analyze jobs). Quantities keep the
path they have in their source file (``run.*`` = run.json, ``analysis.*`` = analysis.json,
``benchmark.*`` = the TSV), so a number of the report recomputes from the raw files as well.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

from ..campaign.table import PROVENANCE_JSON
from ..contract import RUN_JSON

RUN_KEYS = ("run_id", "status", "seed", "dimension", "natoms", "dt_s", "dt_limit_s", "n_steps", "steps",
            "simulated_time_s", "wall_time_s", "atom_steps_per_s", "mpi_ranks", "scene_name", "scene_sha256",
            "epd_version", "lammps_version", "scene", "inputs", "deck_sha256")
FINAL_KEYS = ("state", "state_resolved", "state_source", "deposit_state", "time_s", "n_particles", "deposit_count", "packing_density", "local_density_mean", "psi6",
              "q6", "order_local_mean", "coordination_mean", "f_primary", "f_secondary", "f_bound", "n_zone",
              "n_clusters", "largest_cluster", "front_mean_m", "front_roughness_m")
BENCH_COLS = ("s", "max_rss", "mean_load", "cpu_time")


def read_benchmark(path: str | Path | None) -> dict | None:
    """The first row of a Snakemake benchmark TSV (s, max_rss MB, mean_load, cpu_time s), None if absent."""
    if path is None or not Path(path).is_file():
        return None
    with Path(path).open(newline="") as fh:
        row = next(csv.DictReader(fh, delimiter="\t"), None)
    if row is None:
        return None
    out = {}
    for k in BENCH_COLS:
        try:
            out[k] = float(row[k])
        except (KeyError, TypeError, ValueError):
            out[k] = None
    return out


def make_summary(run_dir: str | Path, analysis_json: str | Path, campaign: str, point: str, key: str,
                 label: str | None = None, bench_run=None, bench_analyze=None, root: str | Path = ".") -> dict:
    """The summary of one campaign run (paths in it are relative to ``root``, the workflow's directory)."""
    run_dir, root = Path(run_dir), Path(root)
    run = json.loads((run_dir / RUN_JSON).read_text())
    ana = json.loads(Path(analysis_json).read_text())
    prov_file = run_dir / PROVENANCE_JSON
    prov = json.loads(prov_file.read_text()) if prov_file.is_file() else {}
    final = ana.get("final") or {}

    def rel(p):
        p = Path(p).resolve()
        try:
            return str(p.relative_to(root.resolve()))
        except ValueError:
            return str(p)

    return {"run_id": run.get("run_id"), "campaign": campaign, "point": point, "label": label, "key": key,
            "seed": run.get("seed"), "scene_sha256": run.get("scene_sha256"), "epd_version": run.get("epd_version"),
            "epd_commit": prov.get("epd_commit"), "epd_dirty": prov.get("epd_dirty"),
            "run_folder": rel(run_dir), "analysis_file": rel(analysis_json),
            "run": {k: run.get(k) for k in RUN_KEYS},
            "analysis": {"t_c_s": ana.get("t_c_s"), "n_frames": ana.get("n_frames"),
                         "final": {k: final.get(k) for k in FINAL_KEYS}},
            "benchmark": {"run": read_benchmark(bench_run), "analyze": read_benchmark(bench_analyze)}}


def write_summary_job(run_dir, analysis_json, out, campaign, point, key, label, bench_run, bench_analyze) -> None:
    """The report_summary rule: write the summary JSON of one run (refused, naming the key, for a run whose
    scene is not what its point scene resolves to now: a preset or a default changed since it ran)."""
    from ..campaign.table import check_run_is_current, scene_file

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    run = json.loads((Path(run_dir) / RUN_JSON).read_text())
    # the workflow directory: the run folder is <root>/results/campaigns/<c>/runs/<point>/<key>
    check_run_is_current(Path(run_dir), run, scene_file(Path(run_dir).parents[5], campaign, point, int(run["seed"])))
    data = make_summary(run_dir, analysis_json, campaign, point, key, label, bench_run, bench_analyze)
    out.write_text(json.dumps(data, indent=1, sort_keys=False) + "\n")


def load_summaries(data_dir: str | Path) -> dict[str, dict]:
    """Run id -> summary, from ``<data_dir>/runs/**/*.json``."""
    out = {}
    for f in sorted(Path(data_dir, "runs").rglob("*.json")):
        s = json.loads(f.read_text())
        out[s["run_id"]] = s
    return out


def stale_summary(summary: dict, scene_now) -> str | None:
    """Why a kept summary no longer stands for its run's point, or None: the first key where the scene it ran
    (``run.scene``) differs from ``scene_now`` (the point's run scene as the installed epd resolves it, a
    :class:`epd.scene.Scene`), else a file it read whose content changed, else a deck that differs from the one
    the point builds now (:func:`epd.campaign.table.deck_difference`: its deck_sha256, or for a summary made
    before deck hashes were recorded its time step and steps)."""
    from ..campaign.table import deck_difference, first_scene_difference
    from ..content import input_difference, input_files

    run = summary.get("run") or {}
    recorded = run.get("scene")
    if recorded is None:
        return None
    now = scene_now.to_dict()
    why = first_scene_difference(recorded, now, ignore=tuple(input_files(now)))  # files: by content, below
    if why is None and "inputs" in run:
        why = input_difference(run.get("inputs"), now)
    return why or deck_difference(run, scene_now)


def supersede_stale_summaries(campaigns: dict, data_dir: str | Path, dry_run: bool = False) -> list[str]:
    """Move aside every kept summary (``<data_dir>/runs/<c>/<point>/<key>.json``) whose run no longer stands for
    its point, so that its run is made again; returns one line per summary moved.

    A report is built from the summaries it keeps (committed with the page), not from run folders. A point's id
    hashes its scene as written and names its preset, so when a preset's values, a schema default or the code
    that resolves the deck (its time step, steps, tables) change, the point keeps its id and the kept summary
    would silently stand for the new setting (:func:`stale_summary` says why it no longer does). Such a summary
    moves to ``<data_dir>/superseded/<c>/<point>/<key>.json`` with the reason beside it (never deleted).
    ``campaigns``: name -> :class:`epd.campaign.spec.Campaign`; ``dry_run``: only say what would move.
    """
    from ..scene import scene_from_dict

    data_dir = Path(data_dir)
    moved = []
    for name, camp in campaigns.items():
        for r in camp.runs:
            path = data_dir / "runs" / name / r.point.id / f"{r.key}.json"
            if not path.is_file():
                continue
            check = r.point.run_scene(r.seed)
            now = scene_from_dict(check, base_dir=camp.base_path.parent)
            why = stale_summary(json.loads(path.read_text()), now)
            if why is None:
                continue
            aside = data_dir / "superseded" / name / r.point.id / path.name
            if dry_run:
                moved.append(f"report: {path}: {why}; a run (not a dry run) moves it to {aside} and makes its run again")
                continue
            aside.parent.mkdir(parents=True, exist_ok=True)
            path.replace(aside)
            aside.with_suffix(".why.txt").write_text(why + "\n")
            moved.append(f"report: {path}: {why}; moved to {aside}, its run is made again")
    return moved
