"""What a campaign's runs cost before they run, and what is left of it (``epd plan CONFIG...``).

For each campaign: its runs and how many are done in the working directory; per point the time step,
steps and atom-steps of one run (:meth:`epd.campaign.spec.Campaign.run_plan`: the deck's own time step,
without its tables), and the CPU time left at a rate in ns per atom-step measured on the completed
single-task runs of the working directory (total loop wall over total atom-steps: the point's own runs
when it has some, else the campaign's, else the median of all campaigns' runs, good to about 2x;
``ns_per_atom_step`` to give one). Point folders under ``runs/`` that are no longer
points of the campaign (an axis value or the base scene changed) are listed with their size; nothing
is deleted.
"""

from __future__ import annotations

import json
import statistics
from dataclasses import dataclass
from pathlib import Path

from .. import contract as c
from .spec import Campaign, RunPlan
from .table import run_folder


@dataclass(frozen=True)
class PointPlan:
    """One point: its runs, those done, one run's plan (None: its deck would be refused, ``refusal`` says why)
    and the rate used."""

    id: str
    label: str
    runs: int
    done: int
    plan: RunPlan | None
    ns_per_atom_step: float | None
    rate_from: str  # "point", "campaign", "median of all", "given" or "" (no rate)
    refusal: str | None = None

    @property
    def cpu_left_s(self) -> float | None:
        if self.plan is None or self.ns_per_atom_step is None:
            return None
        return (self.runs - self.done) * self.plan.atom_steps * self.ns_per_atom_step * 1e-9


def _runs_done(root: Path, campaign: str) -> dict[str, list[tuple[float, float]]]:
    """(atom-steps, loop wall s) of every completed single-task run of ``campaign`` (``*``: all), by point id."""
    out: dict[str, list[tuple[float, float]]] = {}
    for meta in (root / "results" / "campaigns").glob(f"{campaign}/runs/p*/seed*_np1/{c.RUN_JSON}"):
        try:
            run = json.loads(meta.read_text())
            if run.get("status") == "completed" and run.get("mpi_ranks", 1) == 1 and run["wall_time_s"] > 0:
                out.setdefault(meta.parent.parent.name, []).append(
                    (float(run["natoms"]) * float(run["steps"]), float(run["wall_time_s"])))
        except (OSError, ValueError, KeyError, TypeError):
            continue  # a run folder of another epd version, or being written: not a measurement
    return out


def _ns_per_atom_step(runs: list[tuple[float, float]]) -> float | None:
    """Total wall over total atom-steps (the long runs weigh most, as in a campaign's total)."""
    steps = sum(a for a, _ in runs)
    return 1e9 * sum(w for _, w in runs) / steps if steps > 0 else None


def plan_campaign(campaign: Campaign, root: str | Path = ".", ns_per_atom_step: float | None = None) -> list[PointPlan]:
    """One PointPlan per point of ``campaign`` in the working directory ``root``."""
    root = Path(root)
    own = _runs_done(root, campaign.name)
    mine = _ns_per_atom_step([r for runs in own.values() for r in runs])
    # another campaign's scenes run at other rates (120-250 ns per atom-step here, by contacts, callback
    # interval, dimension): the median of their runs, not a total that a few long runs dominate
    every_runs = [1e9 * w / a for runs in _runs_done(root, "*").values() for a, w in runs if a > 0]
    every = statistics.median(every_runs) if every_runs else None
    out = []
    for i, p in enumerate(campaign.points, 1):
        seeds = campaign.point_seeds(p)
        done = sum((run_folder(root, campaign.name, p.id, f"seed{s}_np{p.tasks}") / c.RUN_JSON).is_file()
                   for s in seeds)
        point_rate = _ns_per_atom_step(own.get(p.id, []))
        if ns_per_atom_step is not None:
            rate, src = ns_per_atom_step, "given"
        elif point_rate is not None:
            rate, src = point_rate, "point"
        elif mine is not None:
            rate, src = mine, "campaign"
        else:
            rate, src = every, "median of all" if every is not None else ""
        out.append(PointPlan(p.id, p.label or str(i), len(seeds), done, campaign.run_plan(p.id), rate, src,
                             campaign.refusal(p.id)))
    return out


def orphan_folders(campaign: Campaign, root: str | Path = ".") -> list[tuple[Path, int]]:
    """(folder, bytes) of each point folder under ``results/campaigns/<c>/runs`` that is not a point now."""
    runs = Path(root) / "results" / "campaigns" / campaign.name / "runs"
    ids = {p.id for p in campaign.points}
    if not runs.is_dir():
        return []
    return [(d, sum(f.stat().st_size for f in d.rglob("*") if f.is_file()))
            for d in sorted(runs.iterdir()) if d.is_dir() and d.name not in ids]


def _duration(s: float | None) -> str:
    if s is None:
        return "-"
    return f"{s / 3600:.1f} h" if s >= 3600 else f"{s / 60:.1f} min" if s >= 60 else f"{s:.0f} s"


def format_plan(campaign: Campaign, points: list[PointPlan], orphans: list[tuple[Path, int]], cores: int) -> str:
    """The plan as text: one line per point, the total left, the orphaned folders."""
    lines = [f"campaign {campaign.name}: {sum(p.runs for p in points)} runs, {sum(p.done for p in points)} done"]
    w = max([5] + [len(p.label) for p in points])
    lines.append(f"  {'point':14s} {'label':{w}s} {'runs':>4s} {'done':>4s} {'dt (s)':>8s} {'steps':>9s} "
                 f"{'atom-steps':>10s} {'ns/atom-step':>20s} {'CPU left':>9s}")
    for p in points:
        if p.plan is None:
            size = f"{'-':>8s} {'-':>9s} {'-':>10s}"
        else:
            size = f"{p.plan.dt_s:8.2g} {p.plan.steps:9.3g} {p.plan.atom_steps:10.3g}"
        rate = "-" if p.ns_per_atom_step is None else f"{p.ns_per_atom_step:.0f} ({p.rate_from})"
        lines.append(f"  {p.id:14s} {p.label:{w}s} {p.runs:4d} {p.done:4d} {size} {rate:>20s} "
                     f"{_duration(p.cpu_left_s):>9s}")
    stopping = [p for p in points if p.plan is not None and p.plan.stop_s is not None]
    if stopping:
        full = sum(p.runs * p.plan.particles * (p.plan.full_steps or 0) for p in stopping if p.plan is not None)
        lines.append(f"  {len(stopping)} points (stop: decided, bulk landscape without barrier) planned to stop at "
                     f"{stopping[0].plan.stop_s:.3g} s, the decided-stop rule's expected time (docs/analysis.md); "
                     f"their full durations would be {full:.3g} atom-steps")
    for p in points:
        if p.plan is None:
            lines.append(f"  point {p.label} is refused at build: {p.refusal}")
    left = [p.cpu_left_s for p in points if p.done < p.runs]
    if not left:
        lines.append("  nothing left to run")
    elif any(x is None for x in left):
        lines.append("  CPU left: unknown (no completed run here to measure ns per atom-step; pass --ns-per-atom-step)"
                     if all(p.ns_per_atom_step is None for p in points) else "  CPU left: unknown for refused points")
    else:
        total = sum(x for x in left if x is not None)
        lines.append(f"  CPU left: {_duration(total)}, at least {_duration(total / max(1, cores))} on {cores} cores "
                     "(longest runs first; tables and analyses not counted)")
    if orphans:
        size = sum(b for _, b in orphans) / 2**20
        lines.append(f"  {len(orphans)} point folders under {orphans[0][0].parent} are no longer points of this "
                     f"campaign (an axis value or its scene changed), {size:.1f} MB, not in its table; delete them "
                     f"if unneeded: {', '.join(d.name for d, _ in orphans)}")
    return "\n".join(lines)
