"""The campaign's aggregate table (one row per run) and the per-point summary of its replicas.

Row columns: ``point``, ``label`` (campaigns of explicit ``points:`` only), the axis keys, ``seed``, ``mpi_ranks``, ``state`` (final frame, docs/analysis.md),
``t_c_s``, ``t_c_source`` and ``t_c_class`` (simulated where the run coagulated, else predicted from the
chemistry: epd.campaign.tc; ``t_c_s`` empty beyond the prediction's horizon), ``packing_density``, ``psi6`` and ``deposit_count`` (final
frame; empty when there is no deposit band), ``simulated_time_s``, ``stopped_at_s`` (run.json
``stopped.at_time_s``: the run ended there by the decided-stop rule, docs/analysis.md -- its state is
final and t_c was measured within it, but its packing and deposit are those of a deposit stopped early;
empty for a run of its whole duration), ``wall_time_s`` (run.json) and ``run`` (the run folder).

A finished run folder also gets ``provenance.json``: the git commit (and dirty flag) of the epd
source that ran it, read when the run completed (the report's per-run summaries quote it).
"""

from __future__ import annotations

import csv
import json
import math
import os
import shutil
from collections import Counter
from pathlib import Path

from ..content import input_difference, input_files
from ..contract import RUN_JSON
from ..errors import InputError, UserError, short
from ..provenance import git_state

STATES = ("stable", "flocculated", "coagulated")
#: t_c classes of the paper's Fig. 4 (upper bounds in s); runs where t_c was not reached form a 4th
TC_CLASSES = ((10.0, "t_c < 10 s"), (30.0, "t_c < 30 s"), (math.inf, "t_c > 30 s"))
#: the 4th t_c class: runs where t_c was not reached
TC_NOT_REACHED = "t_c not reached"
FIXED = ["seed", "mpi_ranks", "state", "t_c_s", "t_c_source", "t_c_class", "packing_density", "psi6", "deposit_count",
         "simulated_time_s", "stopped_at_s", "wall_time_s", "run"]


def run_folder(root: Path, campaign: str, pid: str, key: str) -> Path:
    """Where a finished run lives: ``<root>/results/campaigns/<c>/runs/<point>/<seed..._np..>``."""
    return root / "results" / "campaigns" / campaign / "runs" / pid / key


def analysis_file(root: Path, campaign: str, pid: str, key: str) -> Path:
    return root / "results" / "campaigns" / campaign / "analysis" / pid / key / "analysis.json"


def finish_run(partial: str | Path, final: str | Path) -> Path:
    """Move a completed run folder into place (one rename), so its outputs appear only when it completed.

    Refuses (InputError) a folder whose run.json does not say ``status: completed``.
    """
    partial, final = Path(partial), Path(final)
    try:
        status = json.loads((partial / RUN_JSON).read_text()).get("status")
    except (OSError, ValueError):
        status = None
    if status != "completed":
        raise InputError("run", str(partial), f"a run folder whose {RUN_JSON} says status: completed (it says {status})")
    _write_provenance(partial)
    if final.exists():
        shutil.rmtree(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    os.replace(partial, final)
    return final


PROVENANCE_JSON = "provenance.json"


def source_commit() -> dict:
    """The git commit of the installed epd source and whether its tree is dirty (None outside git)."""
    return git_state(Path(__file__).resolve().parents[1])


def _write_provenance(folder: Path) -> None:
    from .. import __version__

    data = {"epd_version": __version__, **{f"epd_{k}": v for k, v in source_commit().items()}}
    (folder / PROVENANCE_JSON).write_text(json.dumps(data, indent=2) + "\n")


def scene_file(root: Path, campaign: str, pid: str, seed: int) -> Path:
    """The point scene a run was made from: ``<root>/results/campaigns/<c>/scenes/<point>/seed<s>.yaml``."""
    return root / "results" / "campaigns" / campaign / "scenes" / pid / f"seed{seed}.yaml"


def scene_differences(recorded, now, prefix: str = "") -> list[tuple[str, object, object]]:
    """``(key, recorded value, value now)`` for every leaf where two resolved scenes differ.

    Only keys present in both are compared: a key that a later epd added (whose default reproduces
    what runs did before it existed) is not a difference.
    """
    if isinstance(recorded, dict) and isinstance(now, dict):
        out = []
        for k in recorded:
            if k in now:
                out += scene_differences(recorded[k], now[k], f"{prefix}.{k}" if prefix else k)
        return out
    if isinstance(recorded, list) and isinstance(now, list) and len(recorded) == len(now):
        out = []
        for i, (a, b) in enumerate(zip(recorded, now, strict=True)):
            out += scene_differences(a, b, f"{prefix}[{i}]")
        return out
    return [] if recorded == now else [(prefix, recorded, now)]


def first_scene_difference(recorded, now, ignore=()) -> str | None:
    """The first difference of two resolved scenes (:func:`scene_differences`, keys in ``ignore`` left out) as
    ``"<key> was <old>, resolves to <new> now"`` (plus how many more), or None: why a recorded run or summary
    no longer stands for its scene (the report's kept summaries, the accuracy study's runs)."""
    diff = [d for d in scene_differences(recorded, now) if d[0] not in ignore]
    if not diff:
        return None
    key, old, new = diff[0]
    more = f" (and {len(diff) - 1} more)" if len(diff) > 1 else ""
    return f"{key} was {short(old)}, resolves to {short(new)} now{more}"


def deck_difference(run: dict, scene) -> str | None:
    """Why the deck a run ran (its run.json, or a kept summary's ``run``) is not the deck ``scene`` (a
    :class:`epd.scene.Scene`) builds now, or None. A run that records ``deck_sha256`` is compared by it (the
    deck's text and tables without comments: time step, steps, table values, every numerics value the deck
    states); an older one by what it records of its deck, the time step ``dt_s`` and the steps ``n_steps``
    (:func:`epd.deck.time_step_plan`, no tables built). A deck that is refused now is a difference too.
    """
    from ..deck import build_deck, time_step_plan

    old_dt, old_n = run.get("dt_s"), run.get("n_steps")
    try:
        if run.get("deck_sha256"):
            deck = build_deck(scene)
            dt_s, n_steps, sha = float(deck.dt_s), int(deck.n_steps), deck.sha256
        else:
            (dt_s, n_steps), sha = time_step_plan(scene), None
    except (UserError, ValueError, OSError) as exc:  # InputError is a ValueError
        return f"its deck is refused now ({' '.join(str(exc).split())[:200]})"
    if old_dt is not None and not math.isclose(float(old_dt), dt_s, rel_tol=1e-9):
        return f"dt_s was {float(old_dt):.6g} s ({old_n} steps), the deck built now has {dt_s:.6g} s ({n_steps} steps)"
    if old_n is not None and int(old_n) != n_steps:
        return f"n_steps was {old_n}, the deck built now has {n_steps}"
    if sha is not None and sha != run["deck_sha256"]:
        return (f"its deck (in.lammps and its tables, comments aside) differs from the one built now "
                f"(deck_sha256 {run['deck_sha256'][:12]}, now {sha[:12]})")
    return None


def check_run_is_current(folder: Path, run: dict, scene_path: Path) -> None:
    """Refuse (UserError) a run whose physics is not what its point scene asks for now.

    A point's id hashes its scene as written, and a preset is written by name; so when a preset's
    values (or a schema default) change, the point keeps its id and its old run would silently stand
    for the new setting. The scene the run resolved (``run.json`` ``scene``) is compared with what the
    installed epd resolves the point scene to now; the message names the first differing key. Then the
    files the run read (``inputs``: their sha256, :func:`epd.content.input_difference`) and the deck it ran
    (:func:`deck_difference`) are compared with what the point scene reads and builds now.
    """
    import yaml

    from ..scene import scene_from_dict

    recorded = run.get("scene")
    if recorded is None or not scene_path.is_file():
        return  # nothing to compare against (a run folder made outside a campaign)
    scene_now = scene_from_dict(yaml.safe_load(scene_path.read_text()), base_dir=scene_path.parent)
    now = scene_now.to_dict()
    files = input_files(now)  # compared by content below, not by path
    diff = [d for d in scene_differences(recorded, now) if d[0] not in files]
    if diff:
        key, old, new = diff[0]
        more = f" (and {len(diff) - 1} more)" if len(diff) > 1 else ""
        preset = (recorded.get("numerics") or {}).get("preset")
        why = (f"preset {preset} or a default changed" if preset and key.startswith("numerics.")
               else "a default changed")
        raise UserError(f"run {folder} was made with {key} = {short(old)}, but its scene {scene_path} now resolves "
                        f"it to {short(new)}{more} ({why} since the run); its outcomes belong to the old value: "
                        f"rerun it (delete the run folder, or snakemake --forcerun campaign_scene)")
    why = input_difference(run.get("inputs"), now) or deck_difference(run, scene_now)
    if why:
        raise UserError(f"run {folder} no longer stands for its scene {scene_path}: {why}; its outcomes belong to "
                        f"what it ran: rerun it (delete the run folder, or snakemake --forcerun campaign_scene)")


def tc_class(t_c_s) -> str:
    """The Fig. 4 fill class of a coagulation time (s), or :data:`TC_NOT_REACHED` for None."""
    if t_c_s is None:
        return TC_NOT_REACHED
    for hi, label in TC_CLASSES:
        if t_c_s < hi:
            return label
    return TC_CLASSES[-1][1]  # +inf: a prediction beyond its horizon


def _num(v):
    return None if v is None or (isinstance(v, float) and not math.isfinite(v)) else v


def rows(manifest: dict, root: str | Path = ".") -> list[dict]:
    """One row per run of the manifest (epd.campaign.spec.Campaign.manifest), from run.json and analysis.json."""
    from .tc import tc_columns

    root = Path(root)
    out = []
    predicted: dict = {}
    for p in manifest["points"]:
        for seed in p.get("seeds", manifest["seeds"]):
            key = f"seed{seed}_np{p['tasks']}"
            folder = run_folder(root, manifest["campaign"], p["id"], key)
            run = json.loads((folder / RUN_JSON).read_text())
            check_run_is_current(folder, run, scene_file(root, manifest["campaign"], p["id"], seed))
            ana = json.loads(analysis_file(root, manifest["campaign"], p["id"], key).read_text())
            final = ana.get("final") or {}
            label = {"label": p["label"]} if "label" in p else {}
            row = {"point": p["id"], **label, **{k: p["axes"].get(k) for k in manifest["axes"]}, "seed": seed,
                   "mpi_ranks": run.get("mpi_ranks"), "state": final.get("state_resolved", final.get("state")),
                   **tc_columns(run, _num(ana.get("t_c_s")), predicted, p["id"],
                                root / "results" / "campaigns" / manifest["campaign"] / "predicted_tc"),
                   "packing_density": _num(final.get("packing_density")),
                   "psi6": _num(final.get("psi6")), "deposit_count": final.get("deposit_count"),
                   "simulated_time_s": run.get("simulated_time_s"),
                   "stopped_at_s": (run.get("stopped") or {}).get("at_time_s"), "wall_time_s": run.get("wall_time_s"),
                   "run": str(folder.relative_to(root))}
            out.append(row)
    return out


def write_table(rows_: list[dict], axes: list[str], path: str | Path) -> Path:
    """Write the rows as CSV (empty cells for None)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    cols = ["point", *(["label"] if any("label" in r for r in rows_) else []), *axes, *FIXED]
    tmp = path.with_suffix(".csv.tmp")
    with tmp.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols)
        w.writeheader()
        for r in rows_:
            w.writerow({k: "" if r.get(k) is None else r[k] for k in cols})
    tmp.replace(path)
    return path


def read_table(path: str | Path, axes: list[str] | None = None) -> list[dict]:
    """Read an aggregate table back (numbers as float/int, empty cells as None)."""
    out = []
    with Path(path).open(newline="") as fh:
        for r in csv.DictReader(fh):
            row = {}
            for k, v in r.items():
                if v == "":
                    row[k] = None
                elif k in ("point", "label", "state", "run", "t_c_source", "t_c_class"):
                    row[k] = v
                elif k in ("seed", "mpi_ranks", "deposit_count"):
                    row[k] = int(v)
                else:
                    try:
                        row[k] = float(v)
                    except ValueError:
                        row[k] = v
            out.append(row)
    return out


def _tc_or_inf(row: dict):
    """A row's t_c; +inf for a prediction beyond its horizon (epd.campaign.tc), None where none is known."""
    if row.get("t_c_s") is not None:
        return row["t_c_s"]
    return math.inf if row.get("t_c_source") == "predicted" else None


def summarise(rows_: list[dict], axes: list[str]) -> list[dict]:
    """Per point: axis values, the majority state, its share, the median t_c of the replicas that reached it.

    ``state_agreement`` = replicas in the majority state / replicas; ``t_c_s`` is None when fewer
    than half the replicas reached t_c (the point's class is then "not reached"). Rows with a predicted t_c
    (``t_c_source``, epd.campaign.tc) always have one: beyond the prediction's horizon it counts as +inf (class
    ``t_c > 30 s``, ``t_c_s`` None).
    """
    by_point: dict[str, list[dict]] = {}
    for r in rows_:
        by_point.setdefault(r["point"], []).append(r)
    out = []
    for pid, rs in by_point.items():
        states = Counter(r["state"] for r in rs)
        # ties go to the more aggregated state (coagulated > flocculated > stable): the cautious reading
        order = {s: i for i, s in enumerate(STATES)}
        state = max(states, key=lambda s: (states[s], order.get(s, -1)))
        tcs = sorted(t for r in rs if (t := _tc_or_inf(r)) is not None)
        tc = None
        if 2 * len(tcs) >= len(rs) and tcs:
            m = len(tcs) // 2
            tc = tcs[m] if len(tcs) % 2 else 0.5 * (tcs[m - 1] + tcs[m])
        out.append({"point": pid, **{k: rs[0][k] for k in axes}, "replicas": len(rs), "state": state,
                    "state_agreement": states[state] / len(rs),
                    "t_c_s": tc if tc is None or math.isfinite(tc) else None, "t_c_class": tc_class(tc)})
    return out
