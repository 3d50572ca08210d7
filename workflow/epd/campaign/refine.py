"""Adaptive boundary refinement of a campaign grid: add points only between neighbours that differ.

A campaign of ``axes`` may carry a ``refine`` block (schema: workflow/schemas/config.schema.yaml)::

    refine:
      axes: [suspension.mg_mM]   # the axes to refine (default: every axis); each a {start, stop, num, scale} range
      levels: 2                  # bisections of the coarse step: the finest grid has (num - 1) 2^levels + 1 values
      by: state                  # state | tc_class | [state, tc_class]: what must differ between neighbours

The campaign's grid is the coarse grid. Refinement works in the index space of the *fine grid*, the grid of
the same axes with ``num`` replaced by ``(num - 1) 2^levels + 1`` (log axes stay log: their midpoints bisect
in log), so every point it adds is a point of that full fine grid, with the same content-hashed id: a later
full grid, or a deeper refinement, reuses every run.

Rule (:func:`refine_indices`, pure). Level 1 looks at neighbours along each refined axis at the coarse step
s = 2^levels; level l at step 2^(levels - l + 1). Where both neighbours are decided (every replica
analysed) and their classes differ, the midpoint is added; where one of them is not decided yet the pair is
pending. A point's class is its majority ``state`` over replicas (``state_resolved``, as the table's), or the
majority t_c class (simulated, else predicted: epd.campaign.tc), or both (a list: neighbours differ when
either differs, the diagram's symbol or its fill); a tie is its own class (the tied labels joined by ``|``),
which differs from both sides, so ties are refined around. ``undetermined`` is a class like
any other (we do not know that it equals its neighbour). New points lie on the lines of the coarse grid: the
boundary is located where it crosses each coarse line, to the fine step (as the report's boundary table
reads it, row by row); a boundary closed inside one coarse cell is missed, as by the coarse grid itself.

Snakemake: repeated invocations (:func:`refine_campaign` runs when the workflow loads the config). Each
invocation sees the runs completed so far, adds the midpoints those decide, and runs them; the next invocation
adds the next level. The state is the run folders alone, so an interrupted invocation loses nothing and the
refinement is the same whatever the order the runs finished in. Repeat until ``snakemake -n`` has nothing
to do (docs/phase_diagrams.md).
"""

from __future__ import annotations

import copy
import json
import math
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from ..contract import RUN_JSON
from ..errors import InputError
from .spec import Campaign, Point, load_campaign

BY = ("state", "tc_class")
MAX_LEVELS = 8

Index = tuple[int, ...]


@dataclass(frozen=True)
class RefineSpec:
    """A campaign's ``refine`` block, checked: refined axes, levels, the class compared."""

    axes: tuple[str, ...]
    levels: int
    by: tuple[str, ...]


@dataclass(frozen=True)
class Refinement:
    """The result of one refinement pass: the selected fine-grid indices, per level the points added and the
    pairs pending (a neighbour not decided yet), and whether the refinement is finished."""

    indices: frozenset
    added: tuple[int, ...]
    pending: tuple[int, ...]

    @property
    def finished(self) -> bool:
        """No pair waits for a decision: the refinement adds no more points (the last ones may still run)."""
        return not any(self.pending)


def parse_refine(spec: dict) -> RefineSpec | None:
    """The ``refine`` block of a campaign spec, checked against its axes (InputError naming the key), or None."""
    block = spec.get("refine")
    if block is None:
        return None
    if "axes" not in spec:
        raise InputError("refine", "points", "a campaign of axes (a grid) to refine")
    if not isinstance(block, dict):
        raise InputError("refine", block, "a mapping {axes, levels, by}")
    axes = tuple(block.get("axes") or spec["axes"])
    for k in axes:
        if k not in spec["axes"]:
            raise InputError("refine.axes", k, f"axes of the campaign ({', '.join(spec['axes'])})")
        ax = spec["axes"][k]
        if not (isinstance(ax, dict) and {"start", "stop", "num"} <= set(ax) and int(ax["num"]) >= 2):
            raise InputError(f"refine.axes.{k}", ax, "a range axis {start, stop, num >= 2, scale} (its fine grid "
                             "is then the same range with more values)")
    levels = block.get("levels")
    if not isinstance(levels, int) or isinstance(levels, bool) or not 1 <= levels <= MAX_LEVELS:
        raise InputError("refine.levels", levels, f"an integer 1..{MAX_LEVELS} (bisections of the coarse step)")
    by = block.get("by", "state")
    by = tuple(by) if isinstance(by, list) else (by,)
    if not by or any(b not in BY for b in by) or len(set(by)) != len(by):
        raise InputError("refine.by", block.get("by"), f"{' or '.join(BY)}, or a list of them")
    return RefineSpec(axes, levels, by)


def fine_axes_spec(spec: dict, refine: RefineSpec) -> dict:
    """The campaign's axes at the finest resolution: each refined range with (num - 1) 2^levels + 1 values."""
    axes = copy.deepcopy(spec["axes"])
    for k in refine.axes:
        axes[k]["num"] = (int(axes[k]["num"]) - 1) * 2**refine.levels + 1
    return axes


def point_class(labels: list[str]) -> str:
    """The majority label of a point's replicas; a tie is the tied labels, sorted, joined by ``|``."""
    counts = Counter(labels)
    top = max(counts.values())
    return "|".join(sorted(lab for lab, n in counts.items() if n == top))


def refine_indices(shape: tuple[int, ...], refined: tuple[int, ...], levels: int,
                   classes: Mapping[Index, str | None]) -> Refinement:
    """The fine-grid indices refinement selects (the rule in the module docstring), pure.

    ``shape``: fine-grid values per axis; ``refined``: positions of the refined axes (their fine size must be
    (n - 1) 2^levels + 1); ``classes``: the class of each decided point (None or absent: not decided). The
    coarse grid is every index with refined coordinates multiple of 2^levels.
    """
    step0 = 2**levels
    for k in refined:
        if (shape[k] - 1) % step0:
            raise InputError("refine", shape, f"fine sizes (n - 1) 2^{levels} + 1 on the refined axes")
    ranges = [range(0, n, step0) if k in refined else range(n) for k, n in enumerate(shape)]
    selected: set[Index] = set()

    def product(rs, prefix=()):
        if not rs:
            yield prefix
            return
        for i in rs[0]:
            yield from product(rs[1:], (*prefix, i))

    selected.update(product(ranges))
    added, pending = [], []
    for level in range(1, levels + 1):
        s = 2 ** (levels - level + 1)
        new: set[Index] = set()
        waiting = 0
        for p in sorted(selected):
            for k in refined:
                q = (*p[:k], p[k] + s, *p[k + 1:])
                if q not in selected:
                    continue
                a, b = classes.get(p), classes.get(q)
                if a is None or b is None:
                    waiting += 1
                elif a != b:
                    new.add((*p[:k], p[k] + s // 2, *p[k + 1:]))
        new -= selected
        selected |= new
        added.append(len(new))
        pending.append(waiting)
    return Refinement(frozenset(selected), tuple(added), tuple(pending))


@dataclass(frozen=True)
class RefinedCampaign:
    """A refined campaign (its points: coarse + added) with the refinement and the sizes it compares with."""

    campaign: Campaign
    refine: RefineSpec
    refinement: Refinement
    fine_points: int  # points of the full fine grid
    coarse_points: int
    line_points: int  # points of the fine grid on the coarse grid's lines: what refinement can reach at most
    decided: int
    coarse_lines: int = 0  # lines of the coarse grid along the refined axes (one crossing of each: levels points)


def _run_key(p: Point, seed: int) -> str:
    return f"seed{seed}_np{p.tasks}"


def _labels(root: Path, campaign: Campaign, p: Point, by: tuple[str, ...], cache: dict) -> dict | None:
    """Per criterion of ``by`` the label of every replica of ``p``, or None while one is not analysed (or not
    completed)."""
    from .table import analysis_file, check_run_is_current, run_folder, scene_file
    from .tc import tc_columns

    out: dict[str, list[str]] = {b: [] for b in by}
    for seed in campaign.point_seeds(p):
        key = _run_key(p, seed)
        folder = run_folder(root, campaign.name, p.id, key)
        ana_path = analysis_file(root, campaign.name, p.id, key)
        if not (folder / RUN_JSON).is_file() or not ana_path.is_file():
            return None
        run = json.loads((folder / RUN_JSON).read_text())
        if run.get("status") != "completed":
            return None
        check_run_is_current(folder, run, scene_file(root, campaign.name, p.id, seed))
        ana = json.loads(ana_path.read_text())
        final = ana.get("final") or {}
        if "state" in by:
            out["state"].append(str(final.get("state_resolved", final.get("state"))))
        if "tc_class" in by:
            store = root / "results" / "campaigns" / campaign.name / "predicted_tc"
            out["tc_class"].append(tc_columns(run, ana.get("t_c_s"), cache, p.id, store)["t_c_class"])
    return out


def refine_campaign(campaign: Campaign, root: str | Path = ".", validate_scenes: bool = True) -> RefinedCampaign:
    """``campaign`` with the points its ``refine`` block adds from the results under ``root`` (a campaign
    without one comes back unchanged, as a RefinedCampaign of levels 0)."""
    root = Path(root)
    try:
        refine = parse_refine(campaign.spec)
    except InputError as exc:
        raise InputError(f"campaign {campaign.name}: {exc.field}", exc.value, exc.allowed) from None
    if refine is None:
        n = len(campaign.points)
        return RefinedCampaign(campaign, RefineSpec((), 0, ("state",)), Refinement(frozenset(), (), ()), n, n, n, 0)
    fine_spec = {**campaign.spec, "axes": fine_axes_spec(campaign.spec, refine), "base_scene": str(campaign.base_path)}
    fine_spec.pop("refine")
    fine = load_campaign(campaign.name, fine_spec, validate_scenes=False)
    keys = list(campaign.spec["axes"])
    values = {k: [json.dumps(v) for v in _fine_values(fine, k)] for k in keys}
    shape = tuple(len(values[k]) for k in keys)
    by_index = {tuple(values[k].index(json.dumps(p.axes[k])) for k in keys): p for p in fine.points}
    refined = tuple(keys.index(k) for k in refine.axes)
    _check_coarse(campaign, by_index, keys, refined, refine.levels)
    classes: dict[Index, str | None] = {}
    cache: dict = {}
    # refine level by level, reading only the points each level selected
    result = refine_indices(shape, refined, refine.levels, classes)
    seen: set[Index] = set()
    while True:
        for idx in result.indices - seen:
            labels = _labels(root, campaign, by_index[idx], refine.by, cache)
            classes[idx] = " & ".join(point_class(labels[b]) for b in refine.by) if labels else None
        seen |= result.indices
        nxt = refine_indices(shape, refined, refine.levels, classes)
        if nxt.indices == result.indices:
            break
        result = nxt
    coarse_ids = {p.id for p in campaign.points}
    points = [by_index[i] for i in sorted(result.indices)]
    if validate_scenes:
        _validate_new(campaign, [p for p in points if p.id not in coarse_ids])
    step0 = 2**refine.levels
    on_lines = sum(1 for i in by_index if sum(1 for k in refined if i[k] % step0) <= 1)
    coarse_shape = [(n - 1) // step0 + 1 if k in refined else n for k, n in enumerate(shape)]
    lines = sum(math.prod(coarse_shape) // coarse_shape[k] for k in refined)
    out = Campaign(campaign.name, campaign.spec, campaign.base_path, tuple(points), campaign.seeds)
    return RefinedCampaign(out, refine, result, len(by_index), len(campaign.points), on_lines,
                           sum(1 for i in result.indices if classes.get(i) is not None), lines)


def _fine_values(fine: Campaign, key: str) -> list:
    vals: list = []
    for p in fine.points:
        if p.axes[key] not in vals:
            vals.append(p.axes[key])
    return vals


def _check_coarse(campaign: Campaign, by_index: dict, keys: list, refined: tuple, levels: int) -> None:
    """The coarse grid must be the fine grid's every 2^levels-th value (6-digit rounding could break it)."""
    step0 = 2**levels
    fine_ids = {p.id for i, p in by_index.items() if all(i[k] % step0 == 0 for k in refined)}
    missing = [p for p in campaign.points if p.id not in fine_ids]
    if missing:
        raise InputError("refine", missing[0].axes, "a coarse grid whose values are the fine grid's every "
                         f"2^{levels}-th value (change start/stop so that 6-digit rounding keeps them equal)")


def _validate_new(campaign: Campaign, points: list[Point]) -> None:
    from ..scene import scene_from_dict

    for p in points:
        check = copy.deepcopy(p.scene)
        check.get("numerics", {}).pop("preset", None)  # the preset key belongs to the run's epd (as spec.py)
        try:
            scene_from_dict(check, base_dir=campaign.base_path.parent)
        except InputError as exc:
            where = ", ".join(f"{k}={v}" for k, v in sorted(p.axes.items()))
            raise InputError(f"refine: point ({where}): {exc.field}", exc.value, exc.allowed) from None


def format_refinement(r: RefinedCampaign, cpu_per_point_s: float | None = None) -> str:
    """What ``epd plan`` says of a refinement: points now, what it can still add, the full grid it replaces."""
    if not r.refine.levels:
        return ""
    ref = r.refinement
    now = len(ref.indices)
    bound = r.line_points - now
    lines = [f"  refinement ({', '.join(r.refine.axes)}; {r.refine.levels} levels by {' and '.join(r.refine.by)}): "
             f"{now} points now "
             f"({r.coarse_points} coarse + {now - r.coarse_points} added; per level {list(ref.added)}), "
             f"{r.decided} decided; " + ("finished" if ref.finished else
                                         f"pairs waiting for runs per level {list(ref.pending)}")]
    lines.append(f"  at most {bound} more points (every coarse line at full resolution: {r.line_points}); "
                 f"the full grid at the same resolution has {r.fine_points} points "
                 f"({now}/{r.fine_points} = {now / r.fine_points:.0%} of it so far)")
    per = r.refine.levels * r.coarse_lines
    cost = f", {per * cpu_per_point_s / 3600:.1f} CPU h" if cpu_per_point_s is not None else ""
    lines.append(f"  each boundary crossing every one of the {r.coarse_lines} coarse lines once adds {per} points{cost}")
    if cpu_per_point_s is not None and bound > 0:
        lines.append(f"  those at most {bound} more points: up to {bound * cpu_per_point_s / 3600:.1f} CPU h at this "
                     "campaign's mean cost per point (their own time steps are planned once they are added)")
    return "\n".join(lines)


def refinement_cpu_per_point_s(points) -> float | None:
    """Mean CPU seconds of one point's runs over the planned points (epd.campaign.plan.PointPlan), or None when
    no point has a plan and a rate: the price ``epd plan`` puts on each point refinement may still add."""
    costs = [p.runs * p.plan.atom_steps * p.ns_per_atom_step * 1e-9 for p in points
             if p.plan is not None and p.ns_per_atom_step is not None]
    return sum(costs) / len(costs) if costs else None
