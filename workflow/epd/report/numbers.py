"""Every number of the reproduction report, recorded where it is rendered (numbers.json).

A number is either *measured* (a statistic of one quantity over named runs) or *declared* (a paper
number from config/report_paper.yaml, with its source line). Measured entries say how to recompute
them from the runs' files alone:

- ``quantity``: a dotted path into a run summary, which mirrors the run's files:
  ``run.<key>`` (run.json, e.g. ``run.wall_time_s``, ``run.scene.suspension.mg_mM``),
  ``analysis.<key>`` (analysis.json, e.g. ``analysis.final.packing_density``, ``analysis.t_c_s``),
  ``benchmark.run.<col>`` / ``benchmark.analyze.<col>`` (the Snakemake benchmark TSV of the run's jobs);
- ``stat``: ``mean``, ``std`` (sample, n >= 2), ``min``, ``max``, ``median``, ``sum``, ``value`` (all
  runs agree), ``n`` (runs), ``count`` (runs whose value equals ``match``), ``mean_diff`` / ``abs_mean_diff``
  / ``ratio_of_means`` / ``diff_in_se`` (against the runs ``runs_ref``; ``diff_in_se`` is ``|mean - mean_ref|`` over
  its standard error sqrt(s^2/n + s_ref^2/n_ref), Welch's, null unless both sides have two runs or more);
- the rendered value is ``scale * stat + offset``, formatted with ``fmt`` (a format spec) into ``text``.

Statistics skip runs whose value is null (e.g. no deposit band): ``n`` and ``count`` count all runs.
A statistic of no value is null and renders as ``n/a``.
"""

from __future__ import annotations

import math
import re
import statistics

from ..errors import InputError

NA = "n/a"
STATS = ("mean", "std", "min", "max", "median", "sum", "value", "n", "count", "mean_diff", "abs_mean_diff",
         "ratio_of_means", "diff_in_se")

#: what counts as a number in prose: digits not glued to letters, digits or "_" (psi6, 3D, 4a and run ids
#: are names), outside figure/equation references; the test has its own copy of this rule on purpose
_TOKEN = re.compile(r"(?<![\w.])\d+(?:\.\d+)?(?:[eE][-+]?\d+)?(?![\w])")
_REFS = re.compile(r"\b(?:Figs?|Eqs?|Sec)\.\s*\d+")


def number_tokens(text: str) -> list[str]:
    """The number tokens of a prose string (no placeholders): used to refuse literal numbers in config prose."""
    text = re.sub(r"\{paper:[A-Za-z0-9_]+\}", "", text)
    return _TOKEN.findall(_REFS.sub("", text))


def check_prose(text: str, field: str) -> None:
    """Refuse config prose holding a literal number (InputError naming ``field`` and the number)."""
    toks = number_tokens(text)
    if toks:
        raise InputError(field, toks[0], "prose without literal numbers: write {paper:KEY} for a paper number "
                         "(config/report_paper.yaml); measured numbers come from the runs")


def resolve(summary: dict, quantity: str):
    """The value of ``quantity`` (dotted path) in a run summary; None where it is missing or null."""
    cur = summary
    for part in quantity.split("."):
        if not isinstance(cur, dict) or part not in cur:
            return None
        cur = cur[part]
    if isinstance(cur, float) and not math.isfinite(cur):
        return None
    return cur


def _num(vals):
    return [float(v) for v in vals if isinstance(v, (int, float)) and not isinstance(v, bool)]


def compute(stat: str, values: list, ref_values: list | None = None, match=None):
    """A statistic of ``values`` (one per run; None skipped except by n and count)."""
    if stat not in STATS:
        raise InputError("stat", stat, "one of " + ", ".join(STATS))
    if stat == "n":
        return len(values)
    if stat == "count":
        return sum(1 for v in values if v == match)
    if stat == "value":
        distinct = {repr(v) for v in values if v is not None}
        if len(distinct) > 1:
            raise InputError("stat value", sorted(distinct), "runs that agree on the value")
        vs = [v for v in values if v is not None]
        return vs[0] if vs else None
    xs = _num(values)
    if stat in ("mean_diff", "abs_mean_diff", "ratio_of_means", "diff_in_se"):
        ys = _num(ref_values or [])
        if not xs or not ys:
            return None
        a, b = statistics.fmean(xs), statistics.fmean(ys)
        if stat == "diff_in_se":
            if len(xs) < 2 or len(ys) < 2:
                return None
            se = math.sqrt(statistics.variance(xs) / len(xs) + statistics.variance(ys) / len(ys))
            return abs(a - b) / se if se > 0 else None
        if stat == "ratio_of_means":
            return a / b if b else None
        return abs(a - b) if stat == "abs_mean_diff" else a - b
    if not xs:
        return None
    if stat == "std":
        return statistics.stdev(xs) if len(xs) >= 2 else None
    return {"mean": statistics.fmean, "min": min, "max": max, "median": statistics.median, "sum": math.fsum}[stat](xs)


def fmt_value(value, fmt: str) -> str:
    if value is None:
        return NA
    if isinstance(value, str):
        return value
    return format(value, fmt)


class Numbers:
    """The registry of one report build: each rendered number goes through it and becomes an entry."""

    def __init__(self, summaries: dict[str, dict], paper: dict[str, dict]):
        self.summaries = summaries  # run id -> summary
        self.paper_numbers = paper  # key -> {value, unit, line|source, quote}
        self.entries: list[dict] = []
        self.section = ""

    def _add(self, entry: dict) -> str:
        entry = {"id": f"n{len(self.entries) + 1:04d}", "section": self.section, **entry}
        self.entries.append(entry)
        return entry["text"]

    def stat(self, stat: str, quantity: str, runs: list[dict], fmt: str = ".3g", what: str = "",
             scale: float = 1.0, offset: float = 0.0, runs_ref: list[dict] | None = None, match=None) -> str:
        """Render one statistic of ``quantity`` over the summaries ``runs`` (and record it)."""
        vals = [resolve(r, quantity) for r in runs]
        refs = [resolve(r, quantity) for r in runs_ref] if runs_ref is not None else None
        raw = compute(stat, vals, refs, match)
        value = _scaled(raw, stat, scale, offset)
        text = fmt_value(value, "d" if stat in ("n", "count") else fmt)
        entry = {"text": text, "value": value, "stat": stat, "quantity": quantity,
                 "runs": [r["run_id"] for r in runs], "fmt": fmt, "scale": scale, "offset": offset, "what": what}
        if runs_ref is not None:
            entry["runs_ref"] = [r["run_id"] for r in runs_ref]
        if match is not None:
            entry["match"] = match
        return self._add(entry)

    def pm(self, quantity: str, runs: list[dict], fmt: str = ".3f", what: str = "", scale: float = 1.0) -> str:
        """``mean ± std`` of a quantity over replicas (``mean`` alone when fewer than two have a value)."""
        m = self.stat("mean", quantity, runs, fmt, f"{what} (mean over replicas)", scale)
        if m == NA:
            return NA
        s = self.stat("std", quantity, runs, fmt, f"{what} (std over replicas)", scale)
        return m if s == NA else f"{m} ± {s}"

    def paper(self, key: str) -> str:
        """A declared paper (or reference) number, as the paper writes it."""
        if key not in self.paper_numbers:
            raise InputError("{paper:...}", key, "a key of the report's paper numbers: " + ", ".join(self.paper_numbers))
        p = self.paper_numbers[key]
        text = f"{p['value']:g}"
        src = f"paper.txt line {p['line']}" if "line" in p else p.get("source", "")
        return self._add({"text": text, "value": p["value"], "stat": "paper", "key": key, "unit": p.get("unit", ""),
                          "source": src, "quote": p.get("quote", "")})

    def prose(self, text: str, field: str) -> str:
        """Config prose with its ``{paper:KEY}`` placeholders filled; a literal number is refused."""
        check_prose(text, field)
        return re.sub(r"\{paper:([A-Za-z0-9_]+)\}", lambda m: self.paper(m.group(1)), text)


def recompute(entry: dict, summaries: dict[str, dict], paper: dict[str, dict] | None = None):
    """The value of a numbers.json entry recomputed from the run summaries (or the paper numbers)."""
    if entry["stat"] == "paper":
        return None if paper is None else paper[entry["key"]]["value"]
    runs = [summaries[r] for r in entry["runs"]]
    vals = [resolve(r, entry["quantity"]) for r in runs]
    refs = [resolve(summaries[r], entry["quantity"]) for r in entry["runs_ref"]] if "runs_ref" in entry else None
    raw = compute(entry["stat"], vals, refs, entry.get("match"))
    return _scaled(raw, entry["stat"], entry["scale"], entry["offset"])


def _scaled(raw, stat: str, scale: float, offset: float):
    """``scale * raw + offset`` for numeric statistics (an int stays an int without scale or offset)."""
    if isinstance(raw, bool) or not isinstance(raw, (int, float)) or stat in ("n", "count"):
        return raw
    if scale == 1.0 and offset == 0.0:
        return raw
    return scale * raw + offset
