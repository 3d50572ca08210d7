"""Build docs/reproduction.md from run summaries: sections, tables, figures and numbers.json.

Inputs are the report config (``config["report"]``), the campaigns' manifests and the per-run
summaries (docs/reproduction/data/): nothing here runs a simulation. Every number in the text goes
through :class:`epd.report.numbers.Numbers`, which records it in numbers.json with the statistic,
the quantity and the run ids it comes from. Prose comes from the config (no literal numbers: paper
numbers are ``{paper:KEY}``) and the page skeleton from epd/report/templates/reproduction.md.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import platform
from importlib import resources
from pathlib import Path
from string import Template

import yaml

from ..campaign.table import STATES, summarise
from ..errors import InputError
from ..provenance import git_state
from . import figures
from .boundaries import find_brackets
from .numbers import NA, Numbers, check_prose, resolve

TEMPLATE = resources.files("epd.report") / "templates" / "reproduction.md"  # package data
KINDS = ("fig3", "phase_diagram", "compare", "settings", "differences", "cost")


# ---------------------------------------------------------------- inputs

def load_paper_numbers(path: str | Path) -> dict[str, dict]:
    data = yaml.safe_load(Path(path).read_text())
    nums = data.get("numbers") if isinstance(data, dict) else None
    if not isinstance(nums, dict) or not nums:
        raise InputError("report.paper_numbers", str(path), "a YAML file with numbers: {key: {value, line|source}}")
    for k, v in nums.items():
        if not isinstance(v, dict) or not isinstance(v.get("value"), (int, float)) or not ("line" in v or "source" in v):
            raise InputError(f"report.paper_numbers.{k}", v, "{value: number, line: N (paper.txt) or source: text}")
    return nums


def machine() -> dict:
    """CPU model and cores (from /proc/cpuinfo), OS and Python."""
    model = None
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpu": model or platform.processor() or "unknown", "cores": os.cpu_count(),
            "os": f"{platform.system()} {platform.release()}", "python": platform.python_version()}


# ---------------------------------------------------------------- helpers

class Ctx:
    """One build: config, manifests, summaries grouped by campaign and point, the number registry."""

    def __init__(self, report: dict, manifests: dict[str, dict], summaries: dict[str, dict], paper: dict,
                 figures_dir: Path, md_path: Path, root: Path):
        self.report = report
        self.manifests = manifests
        self.summaries = summaries
        self.N = Numbers(summaries, paper)
        self.figures_dir = figures_dir
        self.md_path = md_path
        self.root = root
        self.costs: dict[str, list[tuple[str, list[str] | None]]] = {}
        self.by_point: dict[tuple[str, str], list[dict]] = {}
        for s in summaries.values():
            self.by_point.setdefault((s["campaign"], s["point"]), []).append(s)
        for v in self.by_point.values():
            v.sort(key=lambda s: (s["seed"] or 0, s["key"]))

    def manifest(self, campaign: str, field: str) -> dict:
        if campaign not in self.manifests:
            raise InputError(field, campaign, "a campaign of this config (its manifest is missing)")
        return self.manifests[campaign]

    def points(self, campaign: str, field: str, select: list[str] | None = None) -> list[tuple[dict, list[dict]]]:
        """(manifest point, its run summaries) in manifest order; every run must have a summary.

        ``select``: only the points with these labels (a section may use part of a campaign).
        """
        man = self.manifest(campaign, field)
        labels = [_label(p) for p in man["points"]]
        for lab in select or []:
            if lab not in labels:
                raise InputError(f"{field.rsplit('.', 1)[0]}.select", lab, "labels of campaign " + campaign + ": "
                                 + ", ".join(labels))
        out = []
        for p in man["points"]:
            if select and _label(p) not in select:
                continue
            runs = self.by_point.get((campaign, p["id"]), [])
            want = p.get("seeds", man["seeds"])
            if len(runs) != len(want):
                raise InputError(field, f"{campaign}/{p['id']}", f"{len(want)} run summaries (found {len(runs)})")
            out.append((p, runs))
        return out

    def runs(self, campaign: str) -> list[dict]:
        return [s for s in self.summaries.values() if s["campaign"] == campaign]

    def figure(self, name: str) -> Path:
        self.figures_dir.mkdir(parents=True, exist_ok=True)
        return self.figures_dir / name

    def link(self, path: Path) -> str:
        return os.path.relpath(path, self.md_path.parent)

    def prose(self, sec: dict, key: str, i: int) -> str:
        text = sec.get(key)
        return "" if not text else self.N.prose(" ".join(str(text).split()), f"report.sections[{i}].{key}")


def _label(p: dict) -> str:
    return p.get("label") or p["id"]


def _table(head: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _state_cell(N: Numbers, runs: list[dict]) -> str:
    """The majority state with its share of replicas, e.g. ``stable (3/3)``."""
    counts = {s: sum(1 for r in runs if resolve(r, "analysis.final.state_resolved") == s) for s in
              {resolve(r, "analysis.final.state_resolved") for r in runs}}
    order = {s: i for i, s in enumerate(STATES)}
    state = max(counts, key=lambda s: (counts[s], order.get(s, -1)))
    n = N.stat("count", "analysis.final.state_resolved", runs, match=state, what=f"replicas classified {state}")
    m = N.stat("n", "analysis.final.state_resolved", runs, what="replicas")
    return f"{state} ({n}/{m})"


def majority_state(runs: list[dict]) -> str:
    states = [resolve(r, "analysis.final.state_resolved") for r in runs]
    order = {s: i for i, s in enumerate(STATES)}
    return max(set(states), key=lambda s: (states.count(s), order.get(s, -1)))


def _order_metric(runs, dim):
    return "analysis.final.psi6" if dim == 2 else "analysis.final.q6"


def _setup_line(ctx: Ctx, campaign: str, sec_id: str, runs: list[dict] | None = None) -> str:
    """Particles, duration, preset and replicas of a campaign's runs (numbers from the runs)."""
    runs = ctx.runs(campaign) if runs is None else runs
    man = ctx.manifests[campaign]
    N = ctx.N
    parts = [f"campaign `{campaign}`"]
    counts = {resolve(r, "run.natoms") for r in runs}
    if len(counts) == 1:
        parts.append(N.stat("value", "run.natoms", runs, "d", "particles per run") + " particles")
    dur = {resolve(r, "run.simulated_time_s") for r in runs}
    parts.append(N.stat("max", "run.simulated_time_s", runs, ".3g", "simulated time") + " s simulated"
                 + ("" if len(dur) == 1 else " (longest)"))
    parts.append(f"preset `{man.get('preset') or 'none'}`")
    by_point: dict = {}
    for r in runs:
        by_point.setdefault(r["point"], []).append(r)
    sizes = sorted({len(v) for v in by_point.values()})
    most = max(by_point.values(), key=len)
    if len(sizes) == 1:
        parts.append(N.stat("n", "run.run_id", most, what="replicas per point") + " replicas per point")
    else:  # points with fewer replicas than others (a costly point): say the range
        least = min(by_point.values(), key=len)
        parts.append(N.stat("n", "run.run_id", least, what="fewest replicas of a point") + " to "
                     + N.stat("n", "run.run_id", most, what="most replicas of a point") + " replicas per point")
    return "Setup: " + ", ".join(parts) + "."


# ---------------------------------------------------------------- sections

def section_fig3(ctx: Ctx, sec: dict, i: int) -> str:
    N = ctx.N
    camp = sec["campaign"]
    pts = ctx.points(camp, f"report.sections[{i}].campaign")
    targets = sec.get("targets", {})
    out = [_setup_line(ctx, camp, sec["id"]), ""]
    png, why = figures.packings([(_label(p), runs[0]) for p, runs in pts], ctx.figure(f"{sec['id']}_packings.png"),
                                ctx.root)
    if png:
        out += [f"![Final deposits, one replica per state]({ctx.link(png)})", ""]
    else:
        out += [f"(No packing figure: {why}.)", ""]
    paper = {_label(p): ctx.N.paper_numbers[targets[_label(p)]]["value"] for p, _ in pts if _label(p) in targets}
    dim = resolve(pts[0][1][0], "run.dimension")
    bars = figures.replica_bars([(_label(p), runs) for p, runs in pts], ctx.figure(f"{sec['id']}_packing.png"),
                                [("analysis.final.packing_density", "deposit packing density (%)", 100.0),
                                 (_order_metric(None, dim), "psi6" if dim == 2 else "Q6", 1.0)],
                                paper=paper, title="mean ± std over replicas (dots: replicas); red: the paper")
    out += [f"![Packing density and order per state]({ctx.link(bars)})", ""]
    head = ["point", "classified (replicas)", "packing density (%)", "min-max (%)", "paper (%)",
            "ours - paper (points)", "psi6" if dim == 2 else "Q6", "t_c (s)", "deposit particles"]
    rows, means = [], {}
    for p, runs in pts:
        lab = _label(p)
        pd = "analysis.final.packing_density"
        dist = NA
        pap = NA
        if lab in targets:
            pap = N.paper(targets[lab])
            dist = N.stat("mean", pd, runs, "+.1f", f"{lab}: mean packing minus the paper's", scale=100.0,
                          offset=-ctx.N.paper_numbers[targets[lab]]["value"])
        rng = N.stat("min", pd, runs, ".1f", f"{lab}: packing min", 100.0) + "-" + N.stat(
            "max", pd, runs, ".1f", f"{lab}: packing max", 100.0)
        rows.append([lab, _state_cell(N, runs), N.pm(pd, runs, ".1f", f"{lab}: packing density (%)", 100.0), rng,
                     pap, dist, N.pm(_order_metric(None, dim), runs, ".3f", f"{lab}: order"),
                     N.pm("analysis.t_c_s", runs, ".3g", f"{lab}: t_c"),
                     N.stat("mean", "analysis.final.deposit_count", runs, ".1f", f"{lab}: deposit particles")])
        vals = [resolve(r, pd) for r in runs]
        means[lab] = None if any(v is None for v in vals) else sum(vals) / len(vals)
    out += [_table(head, rows), ""]
    # classification and ordering checks (words; the numbers are in the table)
    named = [(_label(p), majority_state(runs)) for p, runs in pts]
    ok = [lab for lab, st in named if lab == st]
    out.append("Classification: " + ", ".join(f"`{lab}` is classified **{st}**" for lab, st in named) + ". "
               + ("Every point is classified as the paper names it." if len(ok) == len(named) else
                  "Not every point is classified as the paper names it: " + ", ".join(
                      lab for lab, st in named if lab != st) + "."))
    order = sec.get("order", ["coagulated", "flocculated", "stable"])
    if all(o in means for o in order):
        if any(means[o] is None for o in order):
            verdict = "cannot be checked: " + ", ".join(o for o in order if means[o] is None) + " has no measured " \
                      "packing in every replica (no deposit band)"
        else:
            good = all(means[a] < means[b] for a, b in zip(order, order[1:]))
            verdict = "holds" if good else "does **not** hold"
        out.append(f"Ordering {' < '.join(order)} (replica means of the packing density): {verdict}.")
    out.append("")
    if sec.get("accurate"):
        acc = ctx.points(sec["accurate"], f"report.sections[{i}].accurate")
        out += [f"The same points at the accurate preset ({_setup_line(ctx, sec['accurate'], sec['id'])[7:-1]}):", ""]
        rows = []
        for p, runs in acc:
            lab = _label(p)
            rows.append([lab, _state_cell(N, runs),
                         N.pm("analysis.final.packing_density", runs, ".1f", f"{lab} accurate: packing (%)", 100.0),
                         N.pm(_order_metric(None, dim), runs, ".3f", f"{lab} accurate: order"),
                         N.pm("analysis.t_c_s", runs, ".3g", f"{lab} accurate: t_c")])
        out += [_table(["point", "classified (replicas)", "packing density (%)", "psi6" if dim == 2 else "Q6",
                        "t_c (s)"], rows), ""]
    return "\n".join(out)


def section_phase_diagram(ctx: Ctx, sec: dict, i: int) -> str:
    N = ctx.N
    camp = sec["campaign"]
    man = ctx.manifest(camp, f"report.sections[{i}].campaign")
    pts = ctx.points(camp, f"report.sections[{i}].campaign")
    axes = man["axes"]
    axis = sec.get("axis", axes[0])
    rows = []
    for p, runs in pts:
        for r in runs:
            rows.append({"point": p["id"], **{k: p["axes"].get(k) for k in axes}, "seed": r["seed"],
                         "state": resolve(r, "analysis.final.state_resolved"), "t_c_s": resolve(r, "analysis.t_c_s")})
    summ = summarise(rows, axes)
    bounds = sec.get("boundaries", [])
    marks = [(ctx.N.paper_numbers[b["paper"]]["value"], b.get("label", b["paper"])) for b in bounds]
    fig = man.get("figure") or {}
    png = figures.phase_diagram(rows, axes, ctx.figure(f"{sec['id']}.png"), fig.get("title", camp), marks,
                                xlog=fig.get("xlog"), ylog=fig.get("ylog"))
    out = [_setup_line(ctx, camp, sec["id"]), "", f"![{sec.get('title', camp)}]({ctx.link(png)})", "",
           "Dashed lines: the paper's stated boundaries. Symbols: the majority state of the replicas; fill: the "
           "median coagulation time class.", ""]
    runs_of = {p["id"]: runs for p, runs in pts}
    # the points
    head = [k.split(".")[-1] for k in axes] + ["state (replicas)", "t_c class", "t_c (s, median)"]
    body = []
    for s in summ:
        runs = runs_of[s["point"]]
        cells = [N.stat("value", f"run.scene.{k}", runs, "g", f"{k} of point {s['point']}") for k in axes]
        cells += [_state_cell(N, runs), f"`{s['t_c_class']}`",
                  N.stat("median", "analysis.t_c_s", runs, ".3g", "t_c median")]
        body.append(cells)
    out += [_table(head, body), ""]
    if bounds:
        head = ["paper's boundary", "on", *[k.split(".")[-1] for k in axes if k != axis], "ours: between",
                "within one grid step", "reason"]
        body = []
        for j, b in enumerate(bounds):
            on = b.get("on", "state")
            pv = ctx.N.paper_numbers[b["paper"]]["value"]
            for br in find_brackets(summ, axis, pv, on, set(b["below"]), set(b["above"])):
                # labels and class names are names (code spans), e.g. `t_c < 30 s above`
                ptext = f"`{b.get('label', b['paper'])}`: {N.paper(b['paper'])}"
                others = [N.stat("value", f"run.scene.{k}", [r for pid, rs in runs_of.items() for r in rs
                                                              if _same_row(summ, pid, k, v)], "g", f"{k} of the row")
                          for k, v in br.row.items()]
                if br.lo is not None:
                    ours = (N.stat("value", f"run.scene.{axis}", runs_of[br.lo], "g", "bracket low") + " and "
                            + N.stat("value", f"run.scene.{axis}", runs_of[br.hi], "g", "bracket high"))
                else:
                    ours = br.detail
                reason = "-" if br.verdict == "yes" else (ctx.N.prose(" ".join(str(b.get("reason", "")).split()),
                                                                      f"report.sections[{i}].boundaries[{j}].reason")
                                                          or "(no reason given in the config)")
                body.append([ptext, on.replace("_", " "), *others, ours, br.verdict, reason])
        out += ["Boundaries (ours: between the neighbouring grid points where the majority class changes):", "",
                _table(head, body), ""]
    return "\n".join(out)


def _same_row(summ, pid, key, value):
    return any(s["point"] == pid and s.get(key) == value for s in summ)


def section_compare(ctx: Ctx, sec: dict, i: int) -> str:
    N = ctx.N
    camp = sec["campaign"]
    man = ctx.manifest(camp, f"report.sections[{i}].campaign")
    pts = ctx.points(camp, f"report.sections[{i}].campaign", sec.get("select"))
    runs_used = [r for _, rs in pts for r in rs]
    numeric = [k for k in man["axes"] if all(isinstance(p["axes"].get(k), (int, float)) and
                                             not isinstance(p["axes"].get(k), bool) for p, _ in pts)]
    words = [k for k in man["axes"] if k not in numeric and all(isinstance(p["axes"].get(k), str) for p, _ in pts)]
    dim = resolve(pts[0][1][0], "run.dimension")
    ref = sec.get("reference")
    head = ["point", *[k.split(".")[-1] for k in words + numeric], "classified (replicas)", "packing density",
            "psi6" if dim == 2 else "Q6", "t_c (s)", "deposit particles", "wall time per run (s)"]
    if ref:
        head.insert(head.index("packing density") + 1, f"ours - {ref.get('label', ref['paper'])}")
    body = []
    for p, runs in pts:
        lab = _label(p)
        cells = [lab, *[f"`{p['axes'][k]}`" for k in words],
                 *[N.stat("value", f"run.scene.{k}", runs, "g", f"{k} of {lab}") for k in numeric],
                 _state_cell(N, runs), N.pm("analysis.final.packing_density", runs, ".3f", f"{lab}: packing")]
        if ref:
            cells.append(N.stat("mean", "analysis.final.packing_density", runs, "+.3f", f"{lab}: packing minus reference",
                                offset=-ctx.N.paper_numbers[ref["paper"]]["value"]))
        cells += [N.pm(_order_metric(None, dim), runs, ".3f", f"{lab}: order"),
                  N.pm("analysis.t_c_s", runs, ".3g", f"{lab}: t_c"),
                  N.stat("mean", "analysis.final.deposit_count", runs, ".1f", f"{lab}: deposit particles"),
                  N.stat("mean", "run.wall_time_s", runs, ".3g", f"{lab}: wall time")]
        body.append(cells)
    out = [_setup_line(ctx, camp, sec["id"], runs_used), ""]
    if ref:
        out += [f"Reference: {ref.get('label', ref['paper'])} = {N.paper(ref['paper'])}.", ""]
    out += [_table(head, body), ""]
    groups = [(_label(p), runs) for p, runs in pts]
    png = figures.replica_bars(groups, ctx.figure(f"{sec['id']}.png"),
                               [("analysis.final.packing_density", "deposit packing density", 1.0),
                                (_order_metric(None, dim), "psi6" if dim == 2 else "Q6", 1.0)],
                               reference=(ref.get("label", ref["paper"]), ctx.N.paper_numbers[ref["paper"]]["value"])
                               if ref else None, title=sec.get("title", camp))
    out += [f"![{sec.get('title', camp)}]({ctx.link(png)})", ""]
    # states that change between the compared variants (same label suffix, different prefix)
    if sec.get("pairs"):
        lines = []
        by_label = {_label(p): runs for p, runs in pts}
        for a, b in sec["pairs"]:
            if a in by_label and b in by_label:
                sa, sb = majority_state(by_label[a]), majority_state(by_label[b])
                lines.append(f"- `{a}` vs `{b}`: " + (f"same state ({sa})" if sa == sb else
                                                     f"the state changes: {sa} -> {sb}"))
        out += ["What changes between the variants:", "", *lines, ""]
    return "\n".join(out)


def section_settings(ctx: Ctx, sec: dict, i: int) -> str:
    """The settings used (preset, dt) and their error: the same points at the chosen and the accurate preset."""
    N = ctx.N
    a, b = sec["campaign"], sec["accurate"]
    pa = ctx.points(a, f"report.sections[{i}].campaign")
    pb = {_label(p): runs for p, runs in ctx.points(b, f"report.sections[{i}].accurate")}
    ma, mb = ctx.manifests[a], ctx.manifests[b]
    pa_name, pb_name = (f"preset `{m['preset']}`" if m.get("preset") else "no preset" for m in (ma, mb))
    head = ["point", f"dt (s), {pa_name}", f"dt (s), {pb_name}", "state agrees",
            "packing: abs. difference", "packing: difference / s.e.", "order: abs. difference",
            "order: difference / s.e.", "t_c: abs. difference (s)", "wall time ratio"]
    body = []
    for p, runs in pa:
        lab = _label(p)
        ref = pb.get(lab)
        if ref is None:
            continue
        dim = resolve(runs[0], "run.dimension")
        agree = "yes" if majority_state(runs) == majority_state(ref) else "no"
        body.append([lab, N.stat("value", "run.dt_s", runs, ".3g", f"{lab}: dt"),
                     N.stat("value", "run.dt_s", ref, ".3g", f"{lab}: dt (reference)"), agree,
                     N.stat("abs_mean_diff", "analysis.final.packing_density", runs, ".3f",
                            f"{lab}: packing error vs the reference preset", runs_ref=ref),
                     N.stat("diff_in_se", "analysis.final.packing_density", runs, ".2g",
                            f"{lab}: packing difference in standard errors", runs_ref=ref),
                     N.stat("abs_mean_diff", _order_metric(None, dim), runs, ".3f",
                            f"{lab}: order error vs the reference preset", runs_ref=ref),
                     N.stat("diff_in_se", _order_metric(None, dim), runs, ".2g",
                            f"{lab}: order difference in standard errors", runs_ref=ref),
                     N.stat("abs_mean_diff", "analysis.t_c_s", runs, ".3g", f"{lab}: t_c error", runs_ref=ref),
                     N.stat("ratio_of_means", "run.wall_time_s", runs, ".2f", f"{lab}: wall time ratio", runs_ref=ref)])
    return "\n".join([f"Chosen: `{a}` ({pa_name}); reference: `{b}` ({pb_name}). Differences are between replica "
                      "means; a difference / s.e. is the difference over its standard error "
                      "`sqrt(s²/n + s_ref²/n_ref)` (n/a with a single run on either side); the wall time ratio is "
                      "chosen / reference.", "", _table(head, body), ""])


def section_cost(ctx: Ctx, sec: dict, i: int) -> str:
    """CPU and wall time of every section's runs, from the Snakemake benchmark files."""
    N = ctx.N
    head = ["section", "runs", "run jobs: wall (s)", "run jobs: CPU (s)", "analyze jobs: wall (s)",
            "analyze jobs: CPU (s)", "largest run RSS (MB)"]
    body = []
    allruns: list[dict] = []
    seen = set()
    for sid, camps in ctx.costs.items():
        runs = [r for c, sel in camps for _p, rs in ctx.points(c, f"report.sections[{i}]", sel) for r in rs]
        fresh = [r for r in runs if r["run_id"] not in seen]
        seen |= {r["run_id"] for r in runs}
        allruns += fresh
        body.append([sid, N.stat("n", "run.run_id", runs, what=f"{sid}: runs"),
                     *[N.stat(st, q, runs, ".4g", f"{sid}: {q}") for st, q in
                       (("sum", "benchmark.run.s"), ("sum", "benchmark.run.cpu_time"),
                        ("sum", "benchmark.analyze.s"), ("sum", "benchmark.analyze.cpu_time"),
                        ("max", "benchmark.run.max_rss"))]])
    body.append(["**all (each run once)**", N.stat("n", "run.run_id", allruns, what="all runs"),
                 *[N.stat(st, q, allruns, ".4g", f"all: {q}") for st, q in
                   (("sum", "benchmark.run.s"), ("sum", "benchmark.run.cpu_time"),
                    ("sum", "benchmark.analyze.s"), ("sum", "benchmark.analyze.cpu_time"),
                    ("max", "benchmark.run.max_rss"))]])
    return "\n".join(["Sums over the runs of each section (a run shared by two sections counts in both rows, once "
                      "in the last). Wall and CPU time are Snakemake's benchmark of each job on this machine; n/a: "
                      "no benchmark file (a run made outside this workflow).", "", _table(head, body), ""])


SECTIONS = {"fig3": section_fig3, "phase_diagram": section_phase_diagram, "compare": section_compare,
            "settings": section_settings, "cost": section_cost, "differences": lambda ctx, sec, i: ""}


# ---------------------------------------------------------------- the page

def check_config(report: dict) -> None:
    ids = set()
    for i, sec in enumerate(report.get("sections", [])):
        kind = sec.get("kind")
        if kind not in KINDS:
            raise InputError(f"report.sections[{i}].kind", kind, "one of " + ", ".join(KINDS))
        if sec.get("id") in ids:
            raise InputError(f"report.sections[{i}].id", sec.get("id"), "distinct section ids")
        ids.add(sec.get("id"))
        if kind in ("fig3", "phase_diagram", "compare", "settings") and "campaign" not in sec:
            raise InputError(f"report.sections[{i}].campaign", None, "the campaign of the section")
        if kind == "settings" and "accurate" not in sec:
            raise InputError(f"report.sections[{i}].accurate", None, "the reference (accurate preset) campaign")
        for key in ("paper", "text"):  # refused here, before any run, not when the page is built after them
            if sec.get(key):
                check_prose(" ".join(str(sec[key]).split()), f"report.sections[{i}].{key}")
    if report.get("intro"):
        check_prose(" ".join(str(report["intro"]).split()), "report.intro")


def report_campaigns(report: dict) -> list[str]:
    """Every campaign a report section uses, in order."""
    out: list[str] = []
    for sec in report.get("sections", []):
        for k in ("campaign", "accurate"):
            if sec.get(k) and sec[k] not in out:
                out.append(sec[k])
    return out


def build(report: dict, data_dir: str | Path, md_path: str | Path, figures_dir: str | Path, repo: str | Path,
          root: str | Path = ".", paper_numbers: str | Path | None = None, date: str | None = None) -> dict:
    """Write the report markdown, its figures and numbers.json; returns the numbers document."""
    check_config(report)
    data_dir, md_path, figures_dir, root = Path(data_dir), Path(md_path), Path(figures_dir), Path(root)
    paper = load_paper_numbers(paper_numbers or report["paper_numbers"])
    from .summary import load_summaries

    summaries = load_summaries(data_dir)
    manifests = {p.stem: json.loads(p.read_text()) for p in sorted((data_dir / "campaigns").glob("*.json"))}
    ctx = Ctx(report, manifests, summaries, paper, figures_dir, md_path, root)
    body = []
    toc = []
    for i, sec in enumerate(report["sections"]):
        ctx.N.section = sec["id"]
        title = sec.get("title", sec["id"])
        if sec["kind"] != "cost":
            ctx.costs[sec["id"]] = [(c, sec.get("select") if c == sec.get("campaign") else None)
                                    for c in (sec.get("campaign"), sec.get("accurate")) if c]
        parts = [f"## {title}", ""]
        said = ctx.prose(sec, "paper", i)
        if said:
            parts += [f"**The paper:** {said}", ""]
        parts.append(SECTIONS[sec["kind"]](ctx, sec, i))
        text = ctx.prose(sec, "text", i)
        if text:
            parts += [text, ""]
        body.append("\n".join(parts))
        toc.append(f"- [{title}](#{_anchor(title)})")
    ctx.N.section = "intro"
    intro = ctx.N.prose(" ".join(str(report.get("intro", "")).split()), "report.intro")
    outputs = (str(md_path), str(md_path.with_suffix(""))) if not md_path.is_absolute() else ()
    g = git_state(repo, outputs)
    m = machine()
    date = date or _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    commits = sorted({s.get("epd_commit") or "unknown" for s in summaries.values()})
    header = "\n".join([
        "<!-- header: identification of this build, not results (the number check skips this block) -->",
        f"Generated by `{report.get('command', 'snakemake report')}` on {date}.",
        f"Commit `{g['commit'] or 'unknown'}`{' (dirty: uncommitted changes)' if g['dirty'] else ''}; "
        f"runs made by epd commit(s) {', '.join(f'`{c[:12]}`' for c in commits)}.",
        f"Machine: {m['cpu']}, {m['cores']} cores, {m['os']}, Python {m['python']}.",
        "<!-- /header -->"])
    page = Template(TEMPLATE.read_text()).substitute(
        title=report.get("title", "Reproduction report"), header=header, intro=intro, toc="\n".join(toc),
        body="\n".join(body).rstrip() + "\n", numbers=ctx.link(data_dir / "numbers.json"),
        data=ctx.link(data_dir))
    doc = {"report": str(md_path), "commit": g["commit"], "dirty": g["dirty"], "machine": m, "date": date,
           "command": report.get("command"), "paper_source": "/work/shared/paper.txt",
           "numbers": ctx.N.entries}
    md_path.parent.mkdir(parents=True, exist_ok=True)
    (data_dir / "numbers.json").write_text(json.dumps(doc, indent=1) + "\n")
    md_path.write_text(page)
    return doc


def _anchor(title: str) -> str:
    keep = "".join(c for c in title.lower() if c.isalnum() or c in " -_")
    return keep.replace(" ", "-")


def build_job(report: dict, data_dir, md, figures_dir, repo, paper, summary_files, manifest_files, log) -> None:
    """The report rule: build, after removing summaries and manifests this config no longer uses."""
    data_dir = Path(data_dir)
    keep = {Path(f).resolve() for f in [*summary_files, *manifest_files]}
    for f in [*(data_dir / "runs").rglob("*.json"), *(data_dir / "campaigns").glob("*.json")]:
        if f.resolve() not in keep:
            f.unlink()
    try:
        doc = build(report, data_dir, md, figures_dir, repo, paper_numbers=paper)
    except InputError as exc:
        Path(log).write_text(f"epd report: {exc}\n")
        raise RuntimeError(f"epd report: {exc} (log {log})") from None
    Path(log).write_text(f"wrote {md}: {len(doc['numbers'])} numbers, {len(keep)} data files\n")
