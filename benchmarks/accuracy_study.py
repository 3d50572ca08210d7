"""What accuracy costs in time: outcomes of short depositions, one numerics knob at a time.

For each of the three paper states (paper_stable, paper_flocculated, paper_coagulated, as shipped
but smaller and shorter, see BASE) and several seeds, a reference run at the finest setting of every
knob (REFERENCE) is compared with runs that change one knob (KNOBS). Outcomes come from the
analysis as users call it (``epd analyze DUMP --json``): the final suspension state, packing
density, psi6, deposit count, primary-bound fraction and t_c. For each knob and state:

- error of each outcome = |run - reference run of the same seed|, averaged over seeds (paired:
  same placement, and the same noise unless the knob changes it), next to the seed-to-seed spread
  of the reference (standard deviation over seeds): an error below the spread is not measurable
  with this many seeds, i.e. the knob is free at this setting;
- state agreement: fraction of seeds whose final state equals the reference run's of the same seed;
- cost: CPU seconds of the whole run (deck build + LAMMPS setup + loop) and wall seconds of the
  time loop, both per simulated second (CPU time is robust on a shared machine, wall is not).

Outputs in OUT (default benchmarks/results/study): runs/<id>/result.json (one per run, reused when
the study is restarted: the study is resumable), study.csv (one row per state x knob), the Pareto
plot pareto.png (per state: CPU over the reference's vs the worst |mean paired difference| in seed
spreads), README_table.md and README_table_paired.md (the study page's tables: each setting paired with the
reference of the same seed, in spreads of the references of its own seeds, with the paired t).

The runs behind the full study's recorded rows are committed, a few kB each, in benchmarks/records/study_full
(``--report --record DIR`` writes such a record): ``--report --runs benchmarks/records/study_full --page FILE``
tabulates and plots them again without running anything and writes the table of docs/studies/accuracy.md, and
tests/test_benchmarks.py checks that the page's table is the record's, and the record current.

    nice .venv/bin/python benchmarks/accuracy_study.py --reduced   # <= 40 min of one core (2 seeds)
    .venv/bin/python benchmarks/accuracy_study.py --full -j 2      # every knob, 4 seeds, 300 particles
    .venv/bin/python benchmarks/accuracy_study.py --tiny           # seconds: the test suite runs this
    .venv/bin/python benchmarks/accuracy_study.py --report         # tables and plot from the runs so far
    .venv/bin/python benchmarks/accuracy_study.py --full --settings 0.2/kappa   # one knob (and the references)
    .venv/bin/python benchmarks/accuracy_study.py --full --settings "preset balanced" --seeds 15 16  # more pairs
    .venv/bin/python benchmarks/accuracy_study.py --full --report --runs benchmarks/records/study_full --out /tmp/s \
        --page docs/studies/_includes/study_full_paired.md          # the study page's table from the record
"""

from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import hashlib
import json
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import _common as C

STATES = {"stable": "paper_stable", "flocculated": "paper_flocculated", "coagulated": "paper_coagulated"}

# Short depositions: 10x the paper's current density, so that particles reach the cathode and the
# pH front moves within the short run (the study compares numerics, not the paper's figure).
BASE = {
    "reduced": {"count": 100, "size_um": [20.0, 30.0], "current_mA_cm2": 2.0,
                "duration_s": {"stable": 0.1, "flocculated": 0.1, "coagulated": 0.02}, "seeds": [11, 12]},
    "full": {"count": 300, "size_um": [40.0, 60.0], "current_mA_cm2": 2.0,
             "duration_s": {"stable": 0.5, "flocculated": 0.5, "coagulated": 0.1}, "seeds": [11, 12, 13, 14]},
    "tiny": {"count": 20, "size_um": [10.0, 15.0], "current_mA_cm2": 2.0,
             "duration_s": {"stable": 0.002, "flocculated": 0.002, "coagulated": 0.0005}, "seeds": [11],
             "numerics": {"state_bins": 2}},
}

#: The reference: the finest setting of each knob that the study can afford in every run. Finer
#: settings that cost setup time (table_tolerance 1e-4: 4x the table points; 16 state bins: 4x the
#: tables) are variants of the full study instead.
REFERENCE = {"dt_safety": 0.5, "table_tolerance": 1e-3, "table_max_points": 200000, "state_bins": 8,
             "callback_interval": 10}

#: (knob, setting label, change): numerics overrides, or a special key handled in scene_and_deck
KNOBS = [
    ("dt", "dt_safety 1 (the shipped dt)", {"numerics": {"dt_safety": 1.0}}),
    ("dt", "1.4 x the dt limit", {"dt_factor": 1.4}),  # the margin the soft contact takes: does a hard limit?
    ("dt", "2 x the dt limit", {"dt_factor": 2.0}),
    ("dt", "4 x the dt limit", {"dt_factor": 4.0}),
    ("table_tolerance", "1e-2", {"numerics": {"table_tolerance": 1e-2}}),
    ("table_tolerance", "1e-4", {"numerics": {"table_tolerance": 1e-4}}),
    ("state_bins", "2", {"numerics": {"state_bins": 2}}),
    ("state_bins", "16", {"numerics": {"state_bins": 16}}),
    ("callback_interval", "100", {"numerics": {"callback_interval": 100}}),
    ("callback_interval", "1000", {"numerics": {"callback_interval": 1000}}),
    ("noise", "rng uniform", {"rng": "uniform"}),
    ("well_resolution", "0.2/kappa", {"numerics": {"well_resolution_debye": 0.2}}),
    # the coarser well lets the contact limit bind: how far may dt_safety scale it there
    ("well_resolution", "0.2/kappa, dt_safety 1.4", {"numerics": {"well_resolution_debye": 0.2, "dt_safety": 1.4}}),
    ("well_resolution", "0.2/kappa, dt_safety 1.8", {"numerics": {"well_resolution_debye": 0.2, "dt_safety": 1.8}}),
    # 1.38x the contact limit stopped 2 of 24 flocculated runs with the coarse well: is 1.2x a safe cap?
    ("well_resolution", "0.2/kappa, dt_safety 1.2", {"numerics": {"well_resolution_debye": 0.2, "dt_safety": 1.2}}),
    ("h_min", "4 nm", {"numerics": {"h_min_nm": 4.0}}),
    ("h_min", "1 nm", {"numerics": {"h_min_nm": 1.0}}),
    ("cutoff", "cutoff_tolerance_kT 0.5", {"numerics": {"cutoff_tolerance_kT": 0.5}}),  # 10x the default
    ("contact_softening", "1e-4 (stiffer)", {"numerics": {"contact_softening": 1e-4}}),
    # the Fig. 3 scenes' softening (5x softer than the paper scenes'); the coagulated deposit's held overlap
    # needs the deeper tables, which change no force the particles feel
    ("contact_softening", "2e-6 (softer)", {"numerics": {"contact_softening": 2e-6, "table_inner_overlap": 0.1}}),
    ("integrator", "dem", {"integrator": "dem"}),
    ("profile", "exact ierfc", {"profile": "exact"}),
    ("closure", "equilibrium", {"closure": "equilibrium"}),
    ("preset", "preset fast", {"preset": "fast"}),
    ("preset", "preset balanced", {"preset": "balanced"}),
    # a candidate for fast: its table tolerance alone cost flocculated packing at no saving; the coarse well
    # (safe since the contact cap) buys the time back
    ("preset", "fast, tolerance 1e-3, well 0.2/kappa",
     {"preset": "fast", "numerics": {"table_tolerance": 1e-3, "well_resolution_debye": 0.2}}),
    # the same at dt_safety 1.2: it stopped 1 of 4 flocculated runs at 1.38x the contact limit
    ("preset", "fast, tolerance 1e-3, well 0.2/kappa, dt_safety 1.2",
     {"preset": "fast", "numerics": {"table_tolerance": 1e-3, "well_resolution_debye": 0.2, "dt_safety": 1.2}}),
    # candidates for both presets with the coarse well, which the Fig. 3 triplet needs for its 10-minute goal;
    # the one at dt_safety 1.2 is balanced since the 8-seed rows, the other two keep balanced's earlier dt_safety
    ("preset", "balanced, well 0.2/kappa",
     {"preset": "balanced", "numerics": {"well_resolution_debye": 0.2, "dt_safety": 1.4}}),
    ("preset", "balanced, well 0.2/kappa, dt_safety 1.2",
     {"preset": "balanced", "numerics": {"well_resolution_debye": 0.2, "dt_safety": 1.2}}),
    ("preset", "balanced before (dt_safety 1.4, well 0.1/kappa)",
     {"preset": "balanced", "numerics": {"well_resolution_debye": 0.1, "dt_safety": 1.4}}),
    ("preset", "fast, well 0.2/kappa", {"preset": "fast", "numerics": {"well_resolution_debye": 0.2}}),
]
#: the reduced study's knobs, in the order they run (the most informative first: a partial study is usable)
REDUCED_KNOBS = ["4 x the dt limit", "rng uniform", "1000", "2", "1e-2", "dt_safety 1 (the shipped dt)",
                 "2 x the dt limit", "4 nm", "preset fast", "preset balanced"]
TINY_KNOBS = {"rng uniform"}
TINY_STATES = ["stable"]

OUTCOMES = ["packing_density", "psi6", "deposit_count", "f_primary", "f_secondary", "t_c_s"]


def analyse(dump: Path) -> tuple[dict | None, str | None]:
    """Outcomes of one run from `epd analyze DUMP --json` (the users' entry point)."""
    out = subprocess.run([sys.executable, "-m", "epd.cli", "analyze", str(dump), "--json"], capture_output=True,
                         text=True)
    if out.returncode != 0:
        return None, "analysis failed: " + (out.stderr.strip().splitlines() or ["?"])[-1][:300]
    j = json.loads(out.stdout)
    fin = j["final"]
    # the state a campaign table reports: the suspension's ahead of the deposit, else (a zone too small to
    # classify) the deposit's; the zone's own is kept beside it
    return {"state": fin.get("state_resolved", fin.get("state")), "zone_state": fin.get("state"),
            "t_c_s": j.get("t_c_s"), **{k: fin.get(k) for k in OUTCOMES if k != "t_c_s"}}, None


# -- one run ----------------------------------------------------------------------------------

def scene_dict(state: str, size: str, change: dict, seed: int) -> dict:
    from epd.scene import load_scene

    b = BASE[size]
    d = load_scene(STATES[state]).to_dict()
    d["name"] = f"study_{state}"
    d["particles"]["count"] = b["count"]
    d["domain"]["size_um"] = list(b["size_um"])
    d["process"]["current_density_mA_cm2"] = b["current_mA_cm2"]
    t = b["duration_s"][state]
    d["process"]["duration_s"] = t
    d["outputs"].update(dump_interval_s=t / 8, thermo_interval_s=t / 8, restart_interval_s=t)
    d["numerics"].update(REFERENCE)
    d["numerics"].update(b.get("numerics", {}))
    d["numerics"]["seed"] = seed
    if "preset" in change:  # the preset's keys come from the preset, not from REFERENCE or the scene
        from epd.presets import PRESETS

        for key in PRESETS[change["preset"]]:
            d["numerics"].pop(key, None)
        d["numerics"]["preset"] = change["preset"]
    d["numerics"].update(change.get("numerics", {}))  # after the preset: a candidate preset's own values win
    if "integrator" in change:
        d["integrator"] = change["integrator"]
    if "closure" in change:
        d["suspension"]["closure"] = change["closure"]
    if "profile" in change:
        d["effects"] = [{"electrolysis": {"profile": change["profile"]}} if (e == "electrolysis" or (
            isinstance(e, dict) and "electrolysis" in e)) else e for e in d["effects"]]
    return d


def scene_and_deck(state: str, size: str, change: dict, seed: int):
    from epd.run import build_scene_deck
    from epd.scene import scene_from_dict

    d = scene_dict(state, size, change, seed)
    if "dt_factor" in change:  # dt above the stability limit (allowed explicitly): is the criterion tight?
        limit = build_scene_deck(scene_from_dict(d)).dt_limit_s
        d["numerics"].update(dt_s=float(change["dt_factor"]) * limit, allow_unstable_dt=True)
    deck = build_scene_deck(scene_from_dict(d))
    if change.get("rng"):
        setup = deck.setup.replace(" rng gaussian ", f" rng {change['rng']} ")
        assert setup != deck.setup, "no fix brownian ... rng gaussian in the deck"
        deck = dataclasses.replace(deck, setup=setup)
    return deck


def run_one(spec: dict, folder: Path) -> dict:
    """Run one (state, knob, seed) in this process; analyse with `epd analyze --json`."""
    from epd.errors import SimulationError
    from epd.run import run_deck

    t0 = time.perf_counter()
    c0 = time.process_time()
    res = {"spec": spec, "error": None}
    try:
        deck = scene_and_deck(spec["state"], spec["size"], spec["change"], spec["seed"])
        res["dt_s"] = deck.dt_s
        build_cpu = time.process_time() - c0
        r = run_deck(deck, folder / "run", progress=False, comm=None)
        res.update(steps=r.steps_run, loop_wall_s=r.wall_time_s, simulated_s=r.simulated_time_s,
                   build_cpu_s=build_cpu)
    except SimulationError as exc:
        res["error"] = str(exc)
    except Exception as exc:
        res["error"] = f"{type(exc).__name__}: {exc}"
    res["cpu_s"] = time.process_time() - c0
    res["wall_s"] = time.perf_counter() - t0
    dump = folder / "run" / "dump.lammpstrj"
    if res["error"] is None and dump.exists():
        res["outcomes"], err = analyse(dump)
        if err:
            res["error"] = err
    return res


def run_id(spec: dict) -> str:
    key = json.dumps(spec, sort_keys=True)
    return f"{spec['state']}_{spec['label_slug']}_s{spec['seed']}_{hashlib.sha1(key.encode()).hexdigest()[:8]}"


def _interrupted(res: dict) -> bool:
    """A recorded run that a signal stopped (epd's RunInterrupted) or whose process died before recording."""
    err = res.get("error") or ""
    return err.startswith("RunInterrupted") or err == "run process failed"


def stale_key(spec: dict, folder: Path) -> str | None:
    """Why a recorded run no longer stands for its spec, or None: the first key where the scene it ran
    (``run/run.json`` ``scene``) differs from what the spec resolves to now.

    A run's id hashes its spec, and a preset row's spec names the preset, not its values: when a
    preset's values or a schema default change, the old result would silently stand for the new
    setting (the campaign table refuses such runs for the same reason, epd.campaign.table). A code
    change that moves dt under an unchanged scene is caught too: the time step it ran (``dt_s``) is
    compared with the one the scene takes now (:func:`epd.deck.time_step_plan`; not for the dt-factor
    rows, whose explicit dt the study derives). Runs without a run.json (refused at build) have nothing
    to compare.
    """
    from epd.campaign.table import first_scene_difference
    from epd.scene import scene_from_dict

    meta = folder / "run" / "run.json"
    if not meta.exists():
        return None
    run = json.loads(meta.read_text())
    recorded = run.get("scene")
    if recorded is None:
        return None
    scene = scene_from_dict(scene_dict(spec["state"], spec["size"], spec["change"], spec["seed"]))
    derived = {"numerics.dt_s", "numerics.allow_unstable_dt"} if "dt_factor" in spec["change"] else set()
    why = first_scene_difference(recorded, scene.to_dict(), ignore=derived)
    if why:
        return why
    if not derived and run.get("dt_s") is not None:
        from epd.deck import time_step_plan

        dt_now = time_step_plan(scene)[0]
        if not math.isclose(float(run["dt_s"]), dt_now, rel_tol=1e-9):
            return f"its time step was {float(run['dt_s']):.4g} s, the same scene takes {dt_now:.4g} s now"
    return None


def reanalyse(res: dict, folder: Path) -> dict:
    """``res`` with outcomes from the analysis as it is now (an analysis fix needs no new run), recorded in
    result.json with ``reanalysed`` (the commit); unchanged when the run failed or its dump is gone."""
    dump = folder / "run" / "dump.lammpstrj"
    if res.get("error") or not dump.exists():
        return res
    outcomes, err = analyse(dump)
    if err:
        raise SystemExit(f"accuracy_study: --reanalyse: {folder.name}: {err}")
    res = {**res, "outcomes": outcomes, "reanalysed": C.git_commit()}
    (folder / "result.json").write_text(json.dumps(res, default=float))
    return res


def record(results: list[dict], runs: Path, dest: Path) -> None:
    """Copy the reported runs' result.json and run/run.json (without its table report, most of its size) to
    ``dest``: what ``--report`` and the stale-run guard read, a few kB a run. An existing record of a run is
    replaced only by the same run (same folder name: the id hashes the spec)."""
    n = 0
    for res in results:
        folder = runs / run_id(res["spec"])
        to = dest / folder.name
        (to / "run").mkdir(parents=True, exist_ok=True)
        (to / "result.json").write_text(json.dumps(res, default=float) + "\n")
        meta = folder / "run" / "run.json"
        if meta.exists():
            run = json.loads(meta.read_text())
            run.pop("table_report", None)
            (to / "run" / "run.json").write_text(json.dumps(run, indent=1, default=float) + "\n")
        n += 1
    print(f"accuracy_study: --record: {n} runs recorded in {dest}", flush=True)


def run_in_child(spec: dict, runs: Path, report_only: bool = False) -> dict | None:
    """Run one spec in a child process, or reuse its recorded result; None: ``report_only`` and no current result."""
    folder = runs / run_id(spec)
    done = folder / "result.json"
    if done.exists() and (why := stale_key(spec, folder)):
        # never delete a run: the old one moves aside, with the reason, and the spec runs again
        aside = runs.parent / "superseded" / f"{folder.name}_{time.strftime('%Y%m%dT%H%M%S')}"
        aside.parent.mkdir(parents=True, exist_ok=True)
        shutil.move(str(folder), aside)
        (aside / "superseded.txt").write_text(why + "\n")
        print(f"accuracy_study: {folder.name}: {why}; moved to {aside}"
              + ("" if report_only else ", running it again"), flush=True)
    if report_only and (not done.exists() or _interrupted(json.loads(done.read_text()))):
        return None
    if done.exists() and _interrupted(json.loads(done.read_text())):
        # stopped by a signal (the study was interrupted), not failed: run it again on restart
        done.unlink()
        shutil.rmtree(folder / "run", ignore_errors=True)
    if done.exists():
        res = json.loads(done.read_text())
        o = res.get("outcomes")
        dump = folder / "run" / "dump.lammpstrj"
        if o is not None and any(k not in o for k in OUTCOMES) and dump.exists():  # outcomes added later
            res["outcomes"], _ = analyse(dump)
            done.write_text(json.dumps(res))
        return res
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / "child.log", "w") as log:
        proc = subprocess.Popen([sys.executable, __file__, "--one", json.dumps(spec), str(folder)],
                                stdout=log, stderr=subprocess.STDOUT)
        # this child's own rusage (and its waited-for children's: the analysis): with -j > 1 the difference of
        # RUSAGE_CHILDREN before and after would also count the other runs that ended meanwhile
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
    if not done.exists():  # the child died: record it
        done.write_text(json.dumps({"spec": spec, "error": "run process failed"}))
    res = json.loads(done.read_text())
    res["child_cpu_s"] = usage.ru_utime + usage.ru_stime
    done.write_text(json.dumps(res))
    for f in ("run/dump.lammpstrj",):  # keep the folder small; the outcomes are in result.json
        p = folder / f
        if p.exists() and p.stat().st_size > 20e6:
            p.unlink()
    return res


# -- the study --------------------------------------------------------------------------------

def specs(size: str, states, only=None, seeds=None) -> list[dict]:
    """The runs of a study size: references first, then each knob seed by seed; ``only``: those setting labels,
    ``seeds``: these seeds instead of the size's (more pairs for a few rows; each row's spread is over its own seeds)."""
    allowed = {"reduced": REDUCED_KNOBS, "tiny": list(TINY_KNOBS), "full": [k[1] for k in KNOBS]}[size]
    if only:
        unknown = sorted(set(only) - {k[1] for k in KNOBS})
        if unknown:
            raise SystemExit(f"accuracy_study: --settings: {unknown[0]!r} is not a setting; one of: "
                             + ", ".join(repr(k[1]) for k in KNOBS))
        allowed = [k for k in allowed if k in only] + [k for k in only if k not in allowed]
    knobs = [("reference", "reference", {})] + sorted((k for k in KNOBS if k[1] in allowed),
                                                      key=lambda k: allowed.index(k[1]))
    out = []
    for seed in seeds or BASE[size]["seeds"]:
        for knob, label, change in knobs:
            for state in states:
                slug = "".join(ch if ch.isalnum() else "_" for ch in f"{knob}_{label}")[:40]
                out.append({"state": state, "size": size, "knob": knob, "label": label, "label_slug": slug,
                            "change": change, "seed": seed})
    # references of every seed first (the spread), then the knobs seed by seed (partial results usable)
    return sorted(out, key=lambda s: (s["knob"] != "reference", s["seed"]))


def _mean(v):
    v = [x for x in v if x is not None and not (isinstance(x, float) and math.isnan(x))]
    return sum(v) / len(v) if v else None


def _std(v):
    v = [x for x in v if x is not None]
    if len(v) < 2:
        return None
    m = sum(v) / len(v)
    return math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1))


def summarise(results: list[dict]) -> list[dict]:
    rows = []
    by = {}
    for r in results:
        s = r["spec"]
        by.setdefault((s["state"], s["knob"], s["label"]), []).append(r)
    for (state, knob, label), rr in sorted(by.items(), key=lambda kv: (kv[0][0], kv[0][1] != "reference")):
        ref = by.get((state, "reference", "reference"), [])
        ref_by_seed = {r["spec"]["seed"]: r for r in ref}
        ok = [r for r in rr if r.get("outcomes")]
        row = {"state": state, "knob": knob, "setting": label, "runs": len(rr), "failed": len(rr) - len(ok)}
        if rr and not ok:
            row["note"] = (rr[0].get("error") or "")[:160]
        sim = sum(r.get("simulated_s", 0) for r in ok)
        if sim:
            # the run's own CPU (deck build + LAMMPS, measured inside the child): child_cpu_s (the whole child, its
            # analysis included) of runs made with -j > 1 before 8d82c34 also counted other runs
            row["cpu_s_per_sim_s"] = sum(r.get("cpu_s", 0) for r in ok) / sim
            row["loop_wall_s_per_sim_s"] = sum(r.get("loop_wall_s", 0) for r in ok) / sim
        agree = [r["outcomes"]["state"] == ref_by_seed[r["spec"]["seed"]]["outcomes"]["state"] for r in ok
                 if r["spec"]["seed"] in ref_by_seed and ref_by_seed[r["spec"]["seed"]].get("outcomes")]
        row["state_agreement"] = sum(agree) / len(agree) if agree else None
        row["states"] = "/".join(sorted({r["outcomes"]["state"] for r in ok})) if ok else ""
        worst = 0.0
        # the spread of the references of this row's seeds (all of them for the reference row): a row run on
        # more seeds than another is judged against its own pairs' spread, and the rows' numbers do not change
        # when references of new seeds are added
        mine = {r["spec"]["seed"] for r in rr}
        for k in OUTCOMES:
            m = _mean([r["outcomes"].get(k) for r in ok])
            ref_vals = [r["outcomes"].get(k) for r in ref if r.get("outcomes") and r["spec"]["seed"] in mine]
            sd = _std(ref_vals)
            row[f"{k}"] = m
            # paired: each run against the reference run of the same seed (same placement and, unless
            # the knob changes the noise, the same noise), averaged over seeds
            diffs = [abs(r["outcomes"][k] - ref_by_seed[r["spec"]["seed"]]["outcomes"][k]) for r in ok
                     if r["spec"]["seed"] in ref_by_seed and ref_by_seed[r["spec"]["seed"]].get("outcomes")
                     and r["outcomes"].get(k) is not None
                     and ref_by_seed[r["spec"]["seed"]]["outcomes"].get(k) is not None]
            if diffs:
                err = sum(diffs) / len(diffs)
                row[f"{k}_err"] = err
                row[f"{k}_spread"] = sd
                if sd:
                    worst = max(worst, err / sd)
        row["worst_err_over_spread"] = worst
        rows.append(row)
    return rows


#: the paired table's outcomes: key -> (header, format of a value, scale to the shown unit)
PAIRED_OUTCOMES = {"packing_density": ("packing", "{:+.3f}", 1.0), "psi6": ("psi6", "{:+.3f}", 1.0),
                   "deposit_count": ("deposit count", "{:+.1f}", 1.0), "f_primary": ("f_primary", "{:+.3f}", 1.0),
                   "t_c_s": ("t_c", "{:+.2f} ms", 1e3)}


def _failure(errors: list[str]) -> str:
    """Why runs failed, in a table cell: the LAMMPS stop or the refusal's first clause."""
    if all("Pair distance" in e for e in errors):
        return "`Pair distance < table inner cutoff`"
    e = errors[0]
    return "refused at build: `" + e.split("InputError: ")[-1].split(";")[0] + "`" if "InputError" in e else f"`{e[:60]}`"


def paired_rows(results: list[dict]) -> list[dict]:
    """Each setting's runs paired with the reference run of the same seed (same placement and, unless the knob
    changes it, noise), per state, the reference first: ``seeds`` (paired with a reference), ``ok`` (ran),
    ``errors``, ``agree`` (state as the reference's, of ``ok``), ``keys`` (the state's outcomes: those every
    reference run defines and some run makes nonzero), per outcome ``out[key]`` = (mean difference, its spread
    of the reference over the row's seeds, paired t or None: identical runs, inf: no spread) or for the
    reference (mean, spread), ``dts`` and ``cpu_ratio`` (the runs' own CPU over their references')."""
    by: dict[tuple, dict[int, dict]] = {}
    for r in results:
        sp = r["spec"]
        by.setdefault((sp["state"], sp["knob"], sp["label"]), {})[sp["seed"]] = r
    order = [k[0] for k in KNOBS]
    rows: list[dict] = []
    for state in STATES:
        ref = by.get((state, "reference", "reference"), {})
        ref_ok = {s: r for s, r in ref.items() if r.get("outcomes")}
        if not ref_ok:
            continue
        mine = [r for k, rr in by.items() if k[0] == state for r in rr.values() if r.get("outcomes")]
        keys = [k for k in PAIRED_OUTCOMES if all(r["outcomes"].get(k) is not None for r in ref_ok.values())
                and any(r["outcomes"].get(k) for r in mine)]  # an outcome zero in every run says nothing
        settings = sorted((k for k in by if k[0] == state and k[1] != "reference"),
                          key=lambda k: (order.index(k[1]) if k[1] in order else len(order), k[2]))
        for key in [(state, "reference", "reference")] + settings:
            runs = by[key]
            seeds = sorted(set(runs) & set(ref_ok))
            ok = [s for s in seeds if runs[s].get("outcomes") and not runs[s].get("error")]
            row = {"state": key[0], "knob": key[1], "setting": key[2], "seeds": seeds, "ok": ok, "keys": keys,
                   "errors": [runs[s]["error"] for s in seeds if runs[s].get("error")],
                   "agree": sum(runs[s]["outcomes"]["state"] == ref_ok[s]["outcomes"]["state"] for s in ok), "out": {}}
            for k in keys:
                ref_vals = [ref_ok[s]["outcomes"][k] for s in seeds]  # the references of this row's seeds
                spread = _std(ref_vals)
                if key[1] == "reference":
                    row["out"][k] = (_mean(ref_vals), spread)
                    continue
                d = [runs[s]["outcomes"][k] - ref_ok[s]["outcomes"][k] for s in ok if runs[s]["outcomes"].get(k) is not None]
                if len(d) < 2:
                    continue
                m, sd = _mean(d), _std(d)
                t = None if sd == 0 and m == 0 else math.inf if not sd else m / (sd / math.sqrt(len(d)))
                row["out"][k] = (m, spread, t)
            row["dts"] = sorted({f"{runs[s]['dt_s']:.2g}" for s in seeds if runs[s].get("dt_s")})
            row["cpu_ratio"] = (sum(runs[s].get("cpu_s", 0) for s in ok) / sum(ref_ok[s].get("cpu_s", 0) for s in ok)
                                if ok else None)
            rows.append(row)
    return rows


def paired_table(results: list[dict]) -> str:
    """The study page's table of :func:`paired_rows`. A cell is the mean difference over the pairs, then in brackets
    that difference in seed spreads of the reference (its standard deviation over the row's seeds) and the paired
    t (mean / standard error of the differences; "identical runs" when every pair is equal); dt is the runs'
    time step, CPU their own over the reference's. One table per set of outcomes."""
    lines: list[str] = []
    header_keys = None
    for row in paired_rows(results):
        keys = row["keys"]
        if keys != header_keys:  # no deposit band forms in a coagulated run: another set of outcomes
            lines += ([""] if lines else []) + [
                "| " + " | ".join(["state", "knob", "setting", "runs ok", "state = ref"]
                                  + [f"{PAIRED_OUTCOMES[k][0]}: mean difference (spreads; paired t)" for k in keys]
                                  + ["dt (s)", "CPU (x ref)"]) + " |", "|" + "---|" * (7 + len(keys))]
            header_keys = keys
        ok, errors = row["ok"], row["errors"]
        cells = [f"{len(ok)}/{len(row['seeds'])}" + (f" ({len(errors)} {_failure(errors)})" if errors else ""),
                 f"{row['agree']}/{len(ok)}"]
        for k in keys:
            _, fmt, scale = PAIRED_OUTCOMES[k]
            if k not in row["out"]:
                cells.append("-")
            elif row["knob"] == "reference":
                m, spread = row["out"][k]
                cells.append(fmt.replace("+", "").format(scale * m)
                             + ("" if spread is None else " ± " + fmt.replace("+", "").format(scale * spread)))
            else:
                m, spread, t = row["out"][k]
                tt = "identical runs" if t is None else "inf" if math.isinf(t) else f"{t:+.1f}"
                rel = f"{m / spread:+.1f}" if spread else "-"
                cells.append(f"{fmt.format(scale * m)} ({rel}; {tt})")
        cpu = row["cpu_ratio"]
        cells += [", ".join(row["dts"]) or "-", "-" if not cpu else f"{cpu:.2f}"]
        lines.append(f"| {row['state']} | {row['knob']} | {row['setting']} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def report(out: Path, results: list[dict]) -> list[dict]:
    rows = summarise(results)
    cols = ["state", "knob", "setting", "runs", "failed", "states", "state_agreement", "cpu_s_per_sim_s",
            "loop_wall_s_per_sim_s", "worst_err_over_spread"] + [f"{k}_err" for k in OUTCOMES] + \
        [f"{k}_spread" for k in OUTCOMES] + OUTCOMES + ["note"]
    C.finish(out, "study", rows, cols[:10] + ["packing_density_err", "packing_density_spread", "psi6_err",
                                              "t_c_s_err", "t_c_s_spread"],
             "accuracy study: one knob at a time against the reference")
    C.write_csv(out, "study", [{c: r.get(c, "") for c in cols} for r in rows])
    # the reduced study's table (docs/studies/accuracy.md): each outcome as "mean (error vs reference)", the reference row with its seed spread
    def cell(r, k):
        m = r.get(k)
        if m is None:
            return "-"
        if r["knob"] == "reference":
            sd = r.get(f"{k}_spread")
            return f"{m:.3g}" + (f" ± {sd:.2g}" if sd is not None else "")
        e = r.get(f"{k}_err")
        return f"{m:.3g} ({e:.2g})" if e is not None else f"{m:.3g}"

    refcost = {r["state"]: r.get("cpu_s_per_sim_s") for r in rows if r["knob"] == "reference"}
    lines = ["| state | knob | setting | runs ok | state = ref | deposit count | f_primary | f_secondary | t_c (s) "
             "| worst err / spread | CPU s per sim. s (x ref) |", "|" + "---|" * 11]
    for r in rows:
        sa = r.get("state_agreement")
        cpu = r.get("cpu_s_per_sim_s")
        rc = refcost.get(r["state"])
        cost = "-" if cpu is None else f"{cpu:.0f}" + (f" (x{cpu / rc:.2f})" if rc else "")
        note = f" {r['note'][:70]}" if r.get("note") else ""
        lines.append(f"| {r['state']} | {r['knob']} | {r['setting']} | {r['runs'] - r['failed']}/{r['runs']}{note} | "
                     f"{'-' if sa is None else f'{sa:.2f}'} | {cell(r, 'deposit_count')} | {cell(r, 'f_primary')} | "
                     f"{cell(r, 'f_secondary')} | {cell(r, 't_c_s')} | {r.get('worst_err_over_spread', 0):.2f} | "
                     f"{cost} |")
    (out / "README_table.md").write_text("\n".join(lines) + "\n")
    (out / "README_table_paired.md").write_text(paired_table(results))
    pareto_plot(out / "pareto.png", paired_rows(results))
    return rows


#: the paired difference (in seed spreads of the reference) that settings finer than the reference reach with
#: 4 seeds in the full study (docs/studies/accuracy.md "What the comparison resolves"): below it a difference is not resolved
RESOLVED_SPREADS = 2.0


def pareto_plot(path: Path, prows: list[dict]) -> None:
    """Cost against accuracy, one panel per state: each setting's CPU over its references' (x, log) against its
    worst outcome difference, |mean paired difference| / the references' seed spread (y: the brackets of the
    study page's table); the band below ``RESOLVED_SPREADS`` is what finer settings move too. A setting some of whose
    runs stopped is a red cross labelled with the count; one whose runs all stopped or were refused has no point."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    states = [st for st in STATES if any(r["state"] == st for r in prows)]
    fig, axes = plt.subplots(1, max(1, len(states)), figsize=(5.2 * max(1, len(states)), 4.6),
                             layout="constrained", squeeze=False)
    for ax, state in zip(axes[0], states, strict=False):
        rows = [r for r in prows if r["state"] == state and r["knob"] != "reference" and r["ok"] and r["cpu_ratio"]]
        ax.axhspan(0, RESOLVED_SPREADS, color="0.9", zorder=0)
        ax.scatter([1.0], [0.0], marker="*", s=90, color="k", zorder=3)
        ax.annotate("reference", (1.0, 0.0), fontsize=6, xytext=(3, 3), textcoords="offset points")
        placed: list[tuple[float, float]] = []
        for r in rows:
            worst = max((abs(v[0]) / v[1] for v in r["out"].values() if v[1]), default=0.0)
            stopped = len(r["seeds"]) - len(r["ok"])
            style = dict(marker="x", color="tab:red") if stopped else dict(marker="o", color="tab:blue")
            ax.scatter([r["cpu_ratio"]], [worst], s=22, zorder=3, **style)
            label = r["setting"] + (f" ({stopped}/{len(r['seeds'])} stopped)" if stopped else "")
            # points that (nearly) coincide get their labels stacked downwards instead of printed over each other
            near = sum(abs(math.log10(r["cpu_ratio"] / x)) < 0.06 and abs(worst - y) < 0.12 for x, y in placed)
            placed.append((r["cpu_ratio"], worst))
            ax.annotate(label, (r["cpu_ratio"], worst), fontsize=5.5, xytext=(3, 2 - 7 * near), textcoords="offset points")
        outs = ", ".join(PAIRED_OUTCOMES[k][0] for k in (rows[0]["keys"] if rows else []))
        ax.set(xscale="log", ylim=(-0.2, None), xlabel="CPU (x the reference's, the same seeds)",
               ylabel=f"worst |mean paired difference| / seed spread\n({outs})", title=state)
        ax.xaxis.set_major_locator(matplotlib.ticker.FixedLocator([0.1, 0.2, 0.3, 0.5, 1, 2, 3, 5]))
        ax.xaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.text(0.01, 0.01, f"below {RESOLVED_SPREADS:g}: finer settings move as far", transform=ax.transAxes,
                fontsize=6, color="0.35", va="bottom")
    fig.suptitle("accuracy study: what each setting saves and what it moves")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "--one":
        spec, folder = json.loads(argv[1]), Path(argv[2])
        res = run_one(spec, folder)
        (folder / "result.json").write_text(json.dumps(res, default=float))
        return None
    ap = C.parser(__doc__)
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--reduced", action="store_true", help="the <= 40 min version (default)")
    g.add_argument("--full", action="store_true")
    ap.add_argument("--report", action="store_true", help="only summarise the runs already done")
    ap.add_argument("--reanalyse", action="store_true",
                    help="analyse the recorded dumps of the selected runs again (after an analysis fix), then --report")
    ap.add_argument("-j", "--jobs", type=int, default=1, help="runs in parallel (one core each)")
    ap.add_argument("--states", nargs="+", default=list(STATES), choices=list(STATES))
    ap.add_argument("--settings", nargs="+", metavar="LABEL",
                    help="only these settings (labels of KNOBS, e.g. '0.2/kappa' 'rng uniform'), with the "
                    "references: a study in pieces (it is resumable, and --report tabulates every run so far)")
    ap.add_argument("--seeds", nargs="+", type=int, metavar="SEED",
                    help="these seeds instead of the size's (e.g. more pairs for a few --settings; the references of "
                    "these seeds run too)")
    ap.add_argument("--runs", type=Path, metavar="DIR",
                    help="the run folders (default: OUT/runs); e.g. --report --runs benchmarks/records/study_full "
                    "tabulates the committed record")
    ap.add_argument("--record", type=Path, metavar="DIR",
                    help="with --report: also copy each reported run's result.json and run.json (without its table "
                    "report) to DIR, a record small enough to commit (benchmarks/records/study_full)")
    ap.add_argument("--page", type=Path, metavar="FILE",
                    help="with --report: also write the paired table to FILE, the table the study page includes "
                    "(docs/studies/_includes/study_full_paired.md)")
    args = ap.parse_args(argv)
    if args.record and not args.report:
        raise SystemExit("accuracy_study: --record needs --report (it records the runs already done)")
    size = "tiny" if args.tiny else "full" if args.full else "reduced"
    out = args.out / "study" if args.out == C.RESULTS else args.out
    if size != "reduced" and args.out == C.RESULTS:
        out = C.RESULTS / f"study_{size}"
    runs = args.runs or out / "runs"
    if args.runs and not args.runs.is_dir():
        raise SystemExit(f"accuracy_study: --runs: {args.runs} is not a folder")
    runs.mkdir(parents=True, exist_ok=True)
    todo = specs(size, TINY_STATES if size == "tiny" else args.states, args.settings, args.seeds)
    results = []
    if args.reanalyse:
        chosen = {run_id(s) for s in todo}
        n = 0
        for p in sorted(runs.glob("*/result.json")):
            if p.parent.name in chosen:
                r = run_in_child(json.loads(p.read_text())["spec"], runs, report_only=True)
                if r is not None and reanalyse(r, p.parent) is not r:
                    n += 1
        print(f"accuracy_study: --reanalyse: {n} runs analysed again", flush=True)
        args.report = True
    if args.report:
        for p in sorted(runs.glob("*/result.json")):
            r = run_in_child(json.loads(p.read_text())["spec"], runs, report_only=True)
            if r is not None:
                results.append(r)
        if not results:
            raise SystemExit(f"accuracy_study: --report: no runs in {runs}; run the study first (without --report)")
        if args.record:
            record(results, runs, args.record)
        if args.page:
            args.page.write_text(paired_table(results))
        return report(out, results)
    t0 = time.perf_counter()
    with cf.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        futs = {pool.submit(run_in_child, s, runs): s for s in todo}
        for i, f in enumerate(cf.as_completed(futs), 1):
            r = f.result()
            results.append(r)
            s = r["spec"]
            o = r.get("outcomes") or {}
            print(f"[{i}/{len(todo)} {time.perf_counter() - t0:6.0f} s] {s['state']:11s} {s['knob']:17s} "
                  f"{s['label']:28s} seed {s['seed']}: {o.get('state', '-')}, cpu {r.get('cpu_s', 0):.0f} s"
                  f"{'  ERROR ' + r['error'][:100] if r.get('error') else ''}", flush=True)
            if i % 6 == 0:
                report(out, results)
    return report(out, results)


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    main()
