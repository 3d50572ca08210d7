"""The reproduction report: the tiny report end to end (real Snakemake, LAMMPS, MDAnalysis) and the committed one.

Every number token of the produced markdown must be a paper number declared in config (with its
source) or an entry of numbers.json, and every numbers.json entry must recompute from the run
folders' own files (run.json, analysis.json, the Snakemake benchmark TSVs) of that invocation. The
committed docs/reproduction.md is checked the same way against docs/reproduction/data/.
This file recomputes on its own (its own tokenizer, path lookup and statistics), not with epd.report.
"""

import csv
import json
import math
import re
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = Path(sys.executable).parent / "snakemake"
PROFILE = REPO / "workflow" / "profiles" / "local"
PAPER_TXT = Path("/work/shared/paper.txt")
PAPER_NUMBERS = yaml.safe_load((REPO / "config" / "report_paper.yaml").read_text())["numbers"]
COMMITTED = REPO / "docs" / "reproduction.md"

# ------------------------------------------------------------------ independent checks


def number_tokens(md: str) -> list[str]:
    """Number tokens of the page: not the header block, code spans, link targets or Fig./Eq. references;
    digits glued to letters or '_' (psi6, 3D, Fig. 4a, point ids) are names, not numbers."""
    md = re.sub(r"<!-- header:.*?<!-- /header -->", "", md, flags=re.S)
    md = re.sub(r"`[^`]*`", "", md)
    md = re.sub(r"\]\([^)]*\)", "]", md)
    md = re.sub(r"\b(?:Figs?|Eqs?|Sec)\.\s*\d+", "", md)
    return re.findall(r"(?<![\w.])\d+(?:\.\d+)?(?:[eE][-+]?\d+)?(?![\w])", md)


def _lookup(doc, path):
    cur = doc
    for part in path:
        if not isinstance(cur, dict) or part not in cur:
            return None
        cur = cur[part]
    return None if isinstance(cur, float) and not math.isfinite(cur) else cur


def _stat(stat, vals, refs=None, match=None):
    if stat == "n":
        return len(vals)
    if stat == "count":
        return sum(v == match for v in vals)
    if stat == "value":
        got = [v for v in vals if v is not None]
        assert all(v == got[0] for v in got), f"runs disagree on a 'value': {got}"
        return got[0] if got else None
    xs = [float(v) for v in vals if isinstance(v, (int, float)) and not isinstance(v, bool)]
    if stat in ("mean_diff", "abs_mean_diff", "ratio_of_means", "diff_in_se"):
        ys = [float(v) for v in refs if isinstance(v, (int, float))]
        if not xs or not ys:
            return None
        a, b = sum(xs) / len(xs), sum(ys) / len(ys)
        if stat == "diff_in_se":
            if min(len(xs), len(ys)) < 2:
                return None
            se = math.sqrt(statistics.variance(xs) / len(xs) + statistics.variance(ys) / len(ys))
            return abs(a - b) / se if se else None
        return {"mean_diff": a - b, "abs_mean_diff": abs(a - b), "ratio_of_means": a / b if b else None}[stat]
    if not xs:
        return None
    if stat == "std":
        return statistics.stdev(xs) if len(xs) > 1 else None
    return {"mean": lambda x: sum(x) / len(x), "min": min, "max": max, "median": statistics.median,
            "sum": math.fsum}[stat](xs)


def check_entry(e, value_of):
    """``value_of(run_id, quantity)`` -> the raw value; asserts the entry's value and text."""
    if e["stat"] == "paper":
        p = PAPER_NUMBERS[e["key"]]
        assert e["value"] == p["value"] and e["text"] == f"{p['value']:g}"
        assert e["source"] and ("line" not in p or e["source"] == f"paper.txt line {p['line']}")
        if "line" in p and PAPER_TXT.is_file():
            line = PAPER_TXT.read_text().splitlines()[p["line"] - 1]
            assert f"{p['value']:g}" in line, (e["key"], p["line"])
        return
    vals = [value_of(r, e["quantity"]) for r in e["runs"]]
    refs = [value_of(r, e["quantity"]) for r in e.get("runs_ref", [])]
    raw = _stat(e["stat"], vals, refs, e.get("match"))
    if isinstance(raw, (int, float)) and not isinstance(raw, bool) and e["stat"] not in ("n", "count") and (
            e["scale"] != 1 or e["offset"] != 0):
        raw = e["scale"] * raw + e["offset"]
    if raw is None or isinstance(raw, str):
        assert e["value"] == raw, e
        assert e["text"] == ("n/a" if raw is None else raw), e
        return
    assert e["value"] == pytest.approx(raw, rel=1e-9, abs=1e-300), e
    fmt = "d" if e["stat"] in ("n", "count") else e["fmt"]
    assert e["text"] == format(raw, fmt), e


def check_page(md: str, numbers: dict):
    from collections import Counter

    texts = Counter(e["text"].lstrip("+-") for e in numbers["numbers"])
    toks = Counter(number_tokens(md))
    assert toks, "a report without numbers"
    # each occurrence needs its own entry: a number may not borrow the entry of an equal number elsewhere
    missing = sorted(f"{t} ({n} in the page, {texts[t]} entries)" for t, n in toks.items() if n > texts[t])
    assert not missing, f"numbers in the page that are neither measured nor declared: {missing[:20]}"
    # the header names the commit and the machine
    head = re.search(r"<!-- header:.*?<!-- /header -->", md, flags=re.S).group(0)
    assert re.search(r"Commit `[0-9a-f]{40}`", head) and "Machine: " in head and " cores" in head
    assert numbers["commit"] in head and numbers["machine"]["cpu"] in head


# ------------------------------------------------------------------ the tiny report, end to end


def _snakemake(wd: Path, *args, timeout=1500):
    cmd = ["timeout", "-k", "10", str(timeout), str(SNAKEMAKE), "report", "--snakefile", str(REPO / "Snakefile"),
           "--directory", str(wd), "--profile", str(PROFILE), "--configfile", str(wd / "report_tiny.yaml"), *args]
    res = subprocess.run(cmd, capture_output=True, text=True, cwd=wd)
    assert res.returncode == 0, (res.stdout + res.stderr)[-4000:]
    return res.stdout + res.stderr


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    wd = tmp_path_factory.mktemp("report")
    (wd / "config" / "scenes").mkdir(parents=True)
    shutil.copy(REPO / "config" / "scenes" / "tiny.yaml", wd / "config" / "scenes" / "tiny.yaml")
    shutil.copy(REPO / "config" / "report_tiny.yaml", wd / "report_tiny.yaml")
    t0 = time.monotonic()
    _snakemake(wd)
    print(f"tiny report: {time.monotonic() - t0:.1f} s")
    return wd


def _raw_files(wd: Path):
    """run id -> (run.json, analysis.json, benchmark rows) found in the invocation's run folders."""
    out = {}
    for rj in (wd / "results" / "campaigns").glob("*/runs/*/*/run.json"):
        folder = rj.parent
        camp, point, key = folder.parts[-4], folder.parts[-2], folder.name
        run = json.loads(rj.read_text())
        ana = json.loads((wd / "results/campaigns" / camp / "analysis" / point / key / "analysis.json").read_text())
        bench = {}
        for job in ("run", "analyze"):
            tsv = wd / "logs/benchmarks/campaigns" / camp / job / f"{point}_{key}.tsv"
            with tsv.open() as fh:
                row = next(csv.DictReader(fh, delimiter="\t"))
            bench[job] = {k: float(v) for k, v in row.items() if k in ("s", "max_rss", "mean_load", "cpu_time")}
        out[run["run_id"]] = {"run": run, "analysis": ana, "benchmark": bench}
    return out




@pytest.mark.lammps
@pytest.mark.slow
def test_tiny_report_numbers_come_from_the_runs_of_this_invocation(tiny):
    md = (tiny / "docs" / "reproduction.md").read_text()
    numbers = json.loads((tiny / "docs/reproduction/data/numbers.json").read_text())
    check_page(md, numbers)
    raw = _raw_files(tiny)
    measured = [e for e in numbers["numbers"] if e["stat"] != "paper"]
    assert len(measured) > 100
    used = {r for e in measured for r in e["runs"] + e.get("runs_ref", [])}
    assert used <= set(raw), "a number names a run that is not a run folder of this invocation"
    assert len(used) == len(raw) == 31  # every run of the tiny config is used
    for e in numbers["numbers"]:
        check_entry(e, lambda rid, q: _lookup(raw[rid], q.split(".")))
    # paper numbers appear with their source, and the Fig. 3 distances are ours minus the paper's
    keys = {e["key"] for e in numbers["numbers"] if e["stat"] == "paper"}
    assert {"fig3_stable", "fig3_flocculated", "fig3_coagulated", "fig4a_stable_below", "rcp_3d"} <= keys
    dist = [e for e in measured if "minus the paper" in e["what"]]
    assert len(dist) == 3 and {e["offset"] for e in dist} == {-80.3, -65.8, -51.6}


@pytest.mark.lammps
@pytest.mark.slow
def test_tiny_report_has_every_section_figure_and_summary(tiny):
    md = (tiny / "docs" / "reproduction.md").read_text()
    cfg = yaml.safe_load((tiny / "report_tiny.yaml").read_text())["report"]
    for sec in cfg["sections"]:
        assert f"## {sec['title']}" in md
    figs = tiny / "docs/reproduction/figures"
    for name in ("fig3_packings", "fig3_packing", "fig4a", "fig4b", "fig4c", "closures", "profiles", "three_d",
                 "polydisperse", "inertial"):
        png = figs / f"{name}.png"
        assert png.read_bytes()[:4] == b"\x89PNG", name
        assert f"(reproduction/figures/{name}.png)" in md
    # boundary table rows: one per paper boundary and row of the other axis, with a verdict
    assert md.count("| `stable below`: 0.1 | state | 0.3 |") == 1
    assert re.search(r"\| `coagulated above`: 2\.7 \| state \| 0\.3 \| [^|]+ \| (yes|no|beyond the grid) \|", md)
    # summaries: one per run, copied from its run folder
    raw = _raw_files(tiny)
    summaries = [json.loads(p.read_text()) for p in (tiny / "docs/reproduction/data/runs").rglob("*.json")]
    assert len(summaries) == 31
    for s in summaries:
        r = raw[s["run_id"]]
        assert s["scene_sha256"] == r["run"]["scene_sha256"] and s["run"]["wall_time_s"] == r["run"]["wall_time_s"]
        assert s["run"]["n_steps"] == r["run"]["n_steps"] and s["analysis"]["t_c_s"] == r["analysis"]["t_c_s"]
        assert s["analysis"]["final"]["state"] == r["analysis"]["final"]["state"]
        assert s["epd_version"] == r["run"]["epd_version"] and re.fullmatch(r"[0-9a-f]{40}", s["epd_commit"])
        assert (tiny / s["run_folder"] / "run.json").is_file()
        assert s["benchmark"]["run"]["cpu_time"] == r["benchmark"]["run"]["cpu_time"]
    # nothing to redo: runs are reused across invocations
    out = _snakemake(tiny, "-n")
    assert "Nothing to be done" in out or "campaign_run" not in out


def test_literal_numbers_in_config_prose_are_refused(tmp_path):
    from epd.errors import InputError
    from epd.report.numbers import Numbers

    N = Numbers({}, PAPER_NUMBERS)
    assert N.prose("stable below {paper:fig4a_stable_below} mM (Fig. 4a, psi6, 3D)", "x") == "stable below 0.1 mM " \
        "(Fig. 4a, psi6, 3D)"
    assert N.entries[0]["stat"] == "paper" and N.entries[0]["source"] == "paper.txt line 158"
    with pytest.raises(InputError, match="report.sections.0..text.*literal numbers"):
        N.prose("packs to 0.71 at two seconds", "report.sections[0].text")
    with pytest.raises(InputError, match="paper numbers"):
        N.prose("{paper:nope}", "x")


def test_statistics_and_their_recomputation():
    from epd.report.numbers import Numbers, recompute

    runs = {f"r{i}": {"run_id": f"r{i}", "analysis": {"final": {"packing_density": v, "state": s}}}
            for i, (v, s) in enumerate([(0.70, "stable"), (0.74, "stable"), (None, "flocculated")])}
    N = Numbers(runs, PAPER_NUMBERS)
    rs = list(runs.values())
    assert N.pm("analysis.final.packing_density", rs, ".1f", "p", 100.0) == "72.0 ± 2.8"
    assert N.stat("count", "analysis.final.state", rs, match="stable") == "2"
    assert N.stat("mean", "analysis.final.packing_density", rs, "+.1f", scale=100.0, offset=-80.3) == "-8.3"
    assert N.stat("std", "analysis.final.packing_density", rs[:1]) == "n/a"  # one value: no spread
    for e in N.entries:
        check_entry(e, lambda rid, q: _lookup(runs[rid], q.split(".")))
        assert recompute(e, runs) == pytest.approx(e["value"]) if e["value"] is not None else True


def test_boundaries_bracket_the_change_and_judge_one_grid_step():
    from epd.report.boundaries import find_brackets

    pts = [{"point": f"p{i}", "x": x, "y": 0.3, "state": s, "t_c_class": "t_c not reached"}
           for i, (x, s) in enumerate([(0.02, "stable"), (0.1, "stable"), (0.5, "flocculated"), (3.5, "coagulated")])]
    (b,) = find_brackets(pts, "x", 0.1, "state", {"stable"}, {"flocculated", "coagulated"})
    assert (b.lo, b.hi, b.row, b.verdict) == ("p1", "p2", {"y": 0.3}, "yes")
    (b,) = find_brackets(pts, "x", 2.7, "state", {"stable", "flocculated"}, {"coagulated"})
    assert (b.lo, b.hi, b.verdict) == ("p2", "p3", "yes")
    # the paper's value two grid steps away from our bracket: no
    assert find_brackets(pts, "x", 3.5, "state", {"stable"}, {"flocculated", "coagulated"})[0].verdict == "yes"
    more = [*pts, {"point": "p4", "x": 8.0, "y": 0.3, "state": "coagulated", "t_c_class": "t_c < 10 s"}]
    (b,) = find_brackets(more, "x", 8.0, "state", {"stable"}, {"flocculated", "coagulated"})
    assert (b.lo, b.hi, b.verdict) == ("p1", "p2", "no")
    (b,) = find_brackets(more, "x", 0.4, "t_c_class", {"t_c not reached"}, {"t_c < 10 s"})
    assert (b.lo, b.hi, b.verdict) == ("p3", "p4", "no")
    # no change in the grid: beyond the grid when the paper's boundary lies outside it
    (b,) = find_brackets(pts[:2], "x", 0.4, "state", {"stable"}, {"flocculated"})
    assert b.verdict == "beyond the grid" and b.lo is None
    (b,) = find_brackets(pts[:2], "x", 0.05, "state", {"stable"}, {"flocculated"})
    assert b.verdict == "no"


def test_report_configs_validate_and_expand():
    from snakemake.utils import validate

    from epd.campaign import load_campaign
    from epd.report.build import check_config, report_campaigns

    for name in ("report.yaml", "report_tiny.yaml"):
        config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
        extra = yaml.safe_load((REPO / "config" / name).read_text())
        config.update(extra)
        validate(config, schema=str(REPO / "workflow" / "schemas" / "config.schema.yaml"))
        check_config(config["report"])
        for c in report_campaigns(config["report"]):
            assert c in config["campaigns"], (name, c)
            load_campaign(c, config["campaigns"][c], workdir=REPO)
        for sec in config["report"]["sections"]:
            for b in sec.get("boundaries", []):
                assert b["paper"] in PAPER_NUMBERS
            for k in sec.get("targets", {}).values():
                assert k in PAPER_NUMBERS


# ------------------------------------------------------------------ the committed report


@pytest.mark.skipif(not COMMITTED.is_file(), reason="docs/reproduction.md is not committed yet (the lead commits it)")
def test_committed_report_numbers_come_from_its_data():
    data = REPO / "docs" / "reproduction" / "data"
    numbers = json.loads((data / "numbers.json").read_text())
    check_page(COMMITTED.read_text(), numbers)
    summaries = {}
    for p in (data / "runs").rglob("*.json"):
        s = json.loads(p.read_text())
        summaries[s["run_id"]] = s
    for e in numbers["numbers"]:
        for r in e.get("runs", []) + e.get("runs_ref", []):
            assert r in summaries, f"{e['id']}: run {r} has no summary in docs/reproduction/data"
        check_entry(e, lambda rid, q: _lookup(summaries[rid], q.split(".")))


def test_difference_in_standard_errors():
    """diff_in_se: |mean - mean_ref| / sqrt(s^2/n + s_ref^2/n_ref) (Welch), null with a single run on a side."""
    from epd.report.numbers import compute

    assert compute("diff_in_se", [1.0, 2.0, 3.0], [2.0, 3.0, 4.0]) == pytest.approx(1 / math.sqrt(2 / 3), rel=1e-12)
    assert compute("diff_in_se", [1.0, 2.0, None, 3.0], [4.0, 6.0]) == pytest.approx(3 / math.sqrt(1 / 3 + 2 / 2))
    assert compute("diff_in_se", [1.0, 2.0], [4.0]) is None  # one reference run: no spread to judge by
    assert compute("diff_in_se", [1.0, 1.0], [1.0, 1.0]) is None  # no spread at all
    assert _stat("diff_in_se", [1.0, 2.0, 3.0], [2.0, 3.0, 4.0]) == compute("diff_in_se", [1.0, 2.0, 3.0], [2.0, 3.0, 4.0])


def test_a_literal_number_in_prose_is_refused_before_any_run():
    """check_config (called when the Snakefile is read) refuses prose with a literal number, naming the field."""
    from epd.errors import InputError
    from epd.report.build import check_config

    ok = {"sections": [{"id": "a", "kind": "settings", "campaign": "x", "accurate": "y", "text": "three seeds"}]}
    check_config(ok)
    bad = {"sections": [{**ok["sections"][0], "text": "sqrt(2 D dt) below a tenth"}]}
    with pytest.raises(InputError, match=r"report.sections\[0\].text: '2' is not allowed"):
        check_config(bad)
    with pytest.raises(InputError, match="report.intro"):
        check_config({**ok, "intro": "from 74 runs"})


def _report_campaigns(name="report.yaml"):
    from epd.campaign import load_campaign
    from epd.report.build import report_campaigns

    config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    config.update(yaml.safe_load((REPO / "config" / name).read_text()))
    return {c: load_campaign(c, config["campaigns"][c], workdir=REPO) for c in report_campaigns(config["report"])}


@pytest.mark.skipif(not COMMITTED.is_file(), reason="docs/reproduction.md is not committed yet (the lead commits it)")
def test_committed_report_summaries_stand_for_their_points_now():
    """Every kept summary of the committed report ran the scene its point resolves to now. A changed preset
    or default would otherwise leave the page describing the old setting (make report rebuilds the page from
    the kept summaries and reruns nothing); here it fails, naming the key, until the runs are made again."""
    from epd.report.summary import supersede_stale_summaries

    data = REPO / "docs" / "reproduction" / "data"
    campaigns = _report_campaigns()
    runs = [data / "runs" / name / r.point.id / f"{r.key}.json" for name, camp in campaigns.items() for r in camp.runs]
    missing = [p for p in runs if not p.is_file()]
    assert len(runs) >= 80 and not missing, f"the committed report has no summary {missing[:1]}"
    stale = supersede_stale_summaries(campaigns, data, dry_run=True)  # the check make report makes, moving nothing
    assert not stale, f"{len(stale)} summaries of docs/reproduction.md are stale (first: {stale[0]}): run make report"


def test_a_stale_kept_summary_is_moved_aside_and_a_current_one_kept(tmp_path):
    """supersede_stale_summaries: a summary whose recorded scene differs from its point's (here dt_safety, as a
    preset change would make it) moves to superseded/ with the reason; a current one stays."""
    from epd.report.summary import supersede_stale_summaries
    from epd.scene import scene_from_dict

    camps = _report_campaigns("report_tiny.yaml")
    name, camp = next(iter(camps.items()))
    r_ok, r_old = camp.runs[0], camp.runs[1]
    for r, dt_safety in ((r_ok, None), (r_old, 0.123)):
        scene = scene_from_dict(r.point.run_scene(r.seed), base_dir=camp.base_path.parent).to_dict()
        if dt_safety is not None:
            scene["numerics"]["dt_safety"] = dt_safety
        path = tmp_path / "runs" / name / r.point.id / f"{r.key}.json"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps({"run_id": r.key, "run": {"scene": scene}}))
    moved = supersede_stale_summaries({name: camp}, tmp_path)
    assert len(moved) == 1 and "numerics.dt_safety was 0.123" in moved[0]
    assert (tmp_path / "runs" / name / r_ok.point.id / f"{r_ok.key}.json").is_file()
    assert not (tmp_path / "runs" / name / r_old.point.id / f"{r_old.key}.json").exists()
    aside = tmp_path / "superseded" / name / r_old.point.id / f"{r_old.key}.json"
    assert aside.is_file() and "dt_safety" in aside.with_suffix(".why.txt").read_text()
