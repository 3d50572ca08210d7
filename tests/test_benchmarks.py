"""Every benchmark runs at its --tiny size and writes a sane CSV and a plot (no timing is asserted).

The benchmarks live in benchmarks/ (run them all with ``make bench``); this keeps them from rotting.
"""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCH))

from _common import read_csv  # noqa: E402

# benchmark -> (CSV name, columns that must hold finite positive numbers in every row)
CASES = {
    "callback": ("callback", ["atom_steps_per_cpu_s", "ratio_to_off"]),
    "baseline": ("baseline", ["epd_atom_steps_per_s", "numpy_atom_steps_per_s", "speedup"]),
    "scaling": ("scaling", ["ns_per_atom_step", "ratio_to_smallest"]),
    "mpi": ("mpi", ["loop_speedup", "end_to_end_speedup"]),
    "startup": ("startup", ["cli_s"]),
    "tables": ("tables", ["n_near", "KiB", "atom_steps_per_s"]),
    "analysis": ("analysis", ["particle_frames_per_s", "read_particle_frames_per_s", "ratio_to_read",
                             "cpu_ratio_to_read", "tracemalloc_peak_MB"]),
    "run": ("run", ["atom_steps_per_s"]),
    "cutoff": ("cutoff", ["cutoff_h_nm", "atom_steps_per_s", "ratio_to_before"]),
    "deck_build": ("deck_build", ["build_deck_s", "lammps_read_s", "table_MB"]),
    "contact": ("contact", ["cpu_ns_per_atom_step", "step_ratio", "pair_wall_ns", "pair_ratio"]),
    "step_cost": ("step_cost", ["ns_per_atom_step", "ratio_to_plain"]),
    "callback_mpi": ("callback_mpi", ["us_per_call"]),
}


def test_every_benchmark_is_listed():
    found = {p.stem.removeprefix("bench_") for p in BENCH.glob("bench_*.py")}
    assert found == set(CASES)


@pytest.mark.parametrize("name", sorted(CASES))
def test_benchmark_tiny(name, tmp_path):
    csv_name, cols = CASES[name]
    out = subprocess.run([sys.executable, str(BENCH / f"bench_{name}.py"), "--tiny", "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    rows = read_csv(tmp_path / f"{csv_name}.csv")
    assert rows
    for r in rows:
        for c in cols:
            if r.get("case", "").startswith("hot dispatch"):  # a row of its own kind (callback)
                assert float(r["python_us_per_call"]) > 0
                continue
            v = float(r[c])
            assert math.isfinite(v) and v > 0, (c, r)
    assert (tmp_path / f"{csv_name}.png").stat().st_size > 1000


def test_accuracy_study_tiny(tmp_path):
    out = subprocess.run([sys.executable, str(BENCH / "accuracy_study.py"), "--tiny", "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    rows = read_csv(tmp_path / "study.csv")
    assert {r["setting"] for r in rows} == {"reference", "rng uniform"}
    for r in rows:
        assert r["failed"] == "0" and r["states"] == "stable"
        assert float(r["cpu_s_per_sim_s"]) > 0
    assert (tmp_path / "pareto.png").stat().st_size > 1000
    assert "| stable | noise | rng uniform | 1/1 |" in (tmp_path / "README_table.md").read_text()
    paired = (tmp_path / "README_table_paired.md").read_text()  # no outcome is defined after 2 ms: no column
    assert paired.startswith("| state | knob | setting | runs ok | state = ref | dt (s) | CPU (x ref) |\n")
    assert "| stable | noise | rng uniform | 1/1 | 1/1 | " in paired


def test_accuracy_study_runs_the_settings_asked_for(tmp_path):
    """--settings: the references and the named settings only (a study in pieces); an unknown label is named."""
    out = subprocess.run([sys.executable, str(BENCH / "accuracy_study.py"), "--tiny", "--settings", "0.2/kappa",
                          "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    rows = read_csv(tmp_path / "study.csv")
    assert {r["setting"] for r in rows} == {"reference", "0.2/kappa"}
    assert all(r["failed"] == "0" for r in rows)
    bad = subprocess.run([sys.executable, str(BENCH / "accuracy_study.py"), "--tiny", "--settings", "0.3/kappa",
                          "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert bad.returncode != 0 and "--settings: '0.3/kappa' is not a setting" in bad.stderr
    assert "Traceback" not in bad.stderr


def test_accuracy_study_reruns_an_interrupted_run_on_restart(tmp_path):
    """A run stopped by a signal (recorded as RunInterrupted) is run again when the study restarts; a finished
    one is reused."""
    cmd = [sys.executable, str(BENCH / "accuracy_study.py"), "--tiny", "--out", str(tmp_path)]
    assert subprocess.run(cmd, capture_output=True, text=True, timeout=600).returncode == 0
    results = sorted((tmp_path / "runs").glob("*/result.json"))
    assert len(results) == 2
    stopped, kept = results
    rec = json.loads(stopped.read_text())
    stopped.write_text(json.dumps({"spec": rec["spec"], "error": "RunInterrupted: interrupted by SIGTERM at step 9"}))
    kept_before = kept.read_text()
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    assert json.loads(stopped.read_text())["error"] is None and "outcomes" in json.loads(stopped.read_text())
    assert kept.read_text() == kept_before
    assert all(r["failed"] == "0" for r in read_csv(tmp_path / "study.csv"))


def test_accuracy_study_moves_a_run_whose_scene_is_not_current_aside_and_runs_it_again(tmp_path):
    """A run id hashes the spec, and a preset row names its preset, not its values: a recorded run whose scene
    (run.json) differs from what its spec resolves to now (a preset value or default changed) must not stand for
    the new setting. --report leaves it out and says why; a study run moves it aside (kept, with the reason) and
    runs it again. --report with no runs says so, without a traceback."""
    cmd = [sys.executable, str(BENCH / "accuracy_study.py"), "--tiny", "--out", str(tmp_path)]
    empty = subprocess.run(cmd + ["--report"], capture_output=True, text=True, timeout=600)
    assert empty.returncode != 0 and "--report: no runs in" in empty.stderr and "Traceback" not in empty.stderr
    assert subprocess.run(cmd, capture_output=True, text=True, timeout=600).returncode == 0
    (stale,) = (tmp_path / "runs").glob("stable_noise_*")
    meta = stale / "run" / "run.json"
    rec = json.loads(meta.read_text())
    assert rec["scene"]["numerics"]["state_bins"] == 2
    rec["scene"]["numerics"]["state_bins"] = 3  # as if the run had been made before a default changed
    meta.write_text(json.dumps(rec))

    out = subprocess.run(cmd + ["--report"], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    assert f"{stale.name}: numerics.state_bins was 3, resolves to 2 now; moved to" in out.stdout
    assert {r["setting"] for r in read_csv(tmp_path / "study.csv")} == {"reference"}
    (aside,) = (tmp_path / "superseded").iterdir()
    assert "numerics.state_bins was 3" in (aside / "superseded.txt").read_text()
    assert json.loads((aside / "run" / "run.json").read_text())["scene"]["numerics"]["state_bins"] == 3

    out = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    again = json.loads((stale / "result.json").read_text())
    assert again["error"] is None and again["outcomes"]["state"] == "stable"
    assert json.loads(meta.read_text())["scene"]["numerics"]["state_bins"] == 2
    assert {r["setting"] for r in read_csv(tmp_path / "study.csv")} == {"reference", "rng uniform"}


def test_accuracy_study_catches_a_moved_time_step_and_reanalyses_recorded_dumps(tmp_path):
    """A code change can move dt under an unchanged scene (an h_min past the barrier once made a contact look
    bonded): a run whose recorded dt_s is not the one its scene takes now is moved aside like a stale scene.
    An analysis fix needs no new run: --reanalyse replaces the outcomes from the recorded dump."""
    cmd = [sys.executable, str(BENCH / "accuracy_study.py"), "--tiny", "--out", str(tmp_path)]
    assert subprocess.run(cmd, capture_output=True, text=True, timeout=600).returncode == 0
    ref, noise = sorted((tmp_path / "runs").glob("*/result.json"), key=lambda p: "noise" in p.parent.name)
    good = json.loads(ref.read_text())["outcomes"]
    rec = json.loads(ref.read_text())
    ref.write_text(json.dumps({**rec, "outcomes": {**good, "state": "coagulated", "packing_density": 0.0}}))
    out = subprocess.run(cmd + ["--reanalyse"], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    assert "--reanalyse: 2 runs analysed again" in out.stdout
    again = json.loads(ref.read_text())
    assert again["outcomes"] == good and again["reanalysed"]

    meta = noise.parent / "run" / "run.json"
    run = json.loads(meta.read_text())
    meta.write_text(json.dumps({**run, "dt_s": 0.5 * run["dt_s"]}))
    out = subprocess.run(cmd + ["--report"], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    assert f"{noise.parent.name}: its time step was {0.5 * run['dt_s']:.4g} s, the same scene takes " in out.stdout
    assert {r["setting"] for r in read_csv(tmp_path / "study.csv")} == {"reference"}


def test_every_knob_of_the_accuracy_study_makes_a_valid_scene():
    """A knob names scene keys; one whose key the schema dropped (an old edl_cutoff_debye) would only fail when its
    runs start, hours into a full study."""
    import accuracy_study as A

    from epd.scene import scene_from_dict

    for state in A.STATES:
        for _, label, change in A.KNOBS:
            scene = scene_from_dict(A.scene_dict(state, "tiny", change, 11)).to_dict()
            for key, value in change.get("numerics", {}).items():
                assert scene["numerics"][key] == value, (state, label, key)
            if "preset" in change:
                assert scene["numerics"]["preset"] == change["preset"], (state, label)


def test_the_paired_table_gives_mean_differences_in_spreads_and_the_paired_t():
    """Two seeds by hand: reference packing 0.60, 0.70 (spread 0.0707), a setting 0.62, 0.71: differences 0.02,
    0.01, mean 0.015 = 0.2 spreads, paired t = 0.015 / (0.00707 / sqrt 2) = 3.0. A setting whose runs stopped
    says why; an outcome zero in every run (f_primary here) gets no column."""
    import accuracy_study as A

    def run(label, seed, packing, error=None, knob="noise"):
        o = None if error else {"state": "flocculated", "packing_density": packing, "psi6": 0.5, "deposit_count": 100,
                                "f_primary": 0.0, "f_secondary": 0.9, "t_c_s": None}
        return {"spec": {"state": "flocculated", "knob": knob, "label": label, "seed": seed}, "outcomes": o,
                "error": error, "dt_s": 1.4e-7, "cpu_s": 10.0 if label == "reference" else 5.0}

    results = [run("reference", 1, 0.60, knob="reference"), run("reference", 2, 0.70, knob="reference"),
               run("rng uniform", 1, 0.62), run("rng uniform", 2, 0.71),
               run("2 x the dt limit", 1, None, "LAMMPS: Pair distance < table inner cutoff", knob="dt"),
               run("2 x the dt limit", 2, None, "LAMMPS: Pair distance < table inner cutoff", knob="dt")]
    lines = A.paired_table(results).splitlines()
    assert "f_primary" not in lines[0] and lines[0].count("paired t") == 3
    ref, = [ln for ln in lines if "| reference |" in ln]
    assert "| 0.650 ± 0.071 | 0.500 ± 0.000 | 100.0 ± 0.0 | 1.4e-07 | 1.00 |" in ref
    rng, = [ln for ln in lines if "rng uniform" in ln]
    assert "| 2/2 | 2/2 | +0.015 (+0.2; +3.0) | +0.000 (-; identical runs) |" in rng and rng.endswith("| 0.50 |")
    stopped, = [ln for ln in lines if "2 x the dt limit" in ln]
    assert "| 0/2 (2 `Pair distance < table inner cutoff`) | 0/0 | - | - | - |" in stopped
    assert lines.index(stopped) < lines.index(rng)  # in the order of KNOBS: dt before noise


def test_a_rows_spread_is_over_its_own_seeds():
    """References of more seeds (--seeds) change the reference row but not a row paired on fewer seeds: its
    spread is over its own seeds' references. By hand: seeds 1, 2 as above (spread 0.0707); a reference of
    seed 3 at 0.90 makes the reference row 0.733 ± 0.153, the 2-seed row stays +0.015 (+0.2; +3.0)."""
    import accuracy_study as A

    def run(label, seed, packing, knob="noise"):
        o = {"state": "flocculated", "packing_density": packing, "psi6": 0.5, "deposit_count": 100, "f_primary": 0.0,
             "f_secondary": 0.9, "t_c_s": None}
        return {"spec": {"state": "flocculated", "knob": knob, "label": label, "seed": seed}, "outcomes": o,
                "error": None, "dt_s": 1.4e-7, "cpu_s": 10.0 if label == "reference" else 5.0}

    results = [run("reference", s, p, knob="reference") for s, p in ((1, 0.60), (2, 0.70), (3, 0.90))]
    results += [run("rng uniform", 1, 0.62), run("rng uniform", 2, 0.71)]
    lines = A.paired_table(results).splitlines()
    ref, = [ln for ln in lines if "| reference |" in ln]
    assert "| 3/3 | 3/3 | 0.733 ± 0.153 |" in ref
    rng, = [ln for ln in lines if "rng uniform" in ln]
    assert "| 2/2 | 2/2 | +0.015 (+0.2; +3.0) |" in rng and rng.endswith("| 0.50 |")  # CPU over its own seeds too
    rows = {r["setting"]: r for r in A.summarise(results)}
    assert rows["rng uniform"]["packing_density_spread"] == pytest.approx(0.0707107, rel=1e-5)
    assert rows["reference"]["packing_density_spread"] == pytest.approx(0.152753, rel=1e-5)


RECORD = BENCH / "records" / "study_full"
STUDY_TABLE = BENCH.parent / "docs" / "studies" / "_includes" / "study_full_paired.md"


@pytest.mark.slow  # about a minute: it resolves every recorded run's scene and time step again
def test_the_study_pages_table_is_the_committed_record():
    """The full study's table on docs/studies/accuracy.md (the file it includes) is what the committed record
    (benchmarks/records/study_full: the runs' result.json and run.json) gives, byte for byte, and every recorded
    run still stands for its setting: the scene and time step it ran are what its spec resolves to now (the guard
    that moves a stale run aside). A preset or default change that moves a recorded run fails here, so the
    page's numbers cannot silently stop describing the code."""
    import accuracy_study as A

    folders = sorted(p.parent for p in RECORD.glob("*/result.json"))
    assert len(folders) >= 100  # the rows made at fe3e76b and after: 92 runs + 40 of the 8-seed rows
    results = [json.loads((f / "result.json").read_text()) for f in folders]
    stale = [(f.name, why) for f, r in zip(folders, results, strict=True) if (why := A.stale_key(r["spec"], f))]
    assert not stale, (f"{len(stale)} recorded runs no longer stand for their settings (first: {stale[:2]}): run those "
                       "settings again (accuracy_study.py --full --settings LABEL), record them (--report --record "
                       "benchmarks/records/study_full) and regenerate the page's table (--page)")
    table = A.paired_table(results)
    rows = [ln for ln in table.splitlines() if ln.startswith("| stable") or ln.startswith("| flocc")]
    assert len(rows) >= 25
    assert STUDY_TABLE.read_text() == table, (
        f"{STUDY_TABLE.relative_to(BENCH.parent)} is not the record's table; regenerate it: .venv/bin/python "
        "benchmarks/accuracy_study.py --full --report --runs benchmarks/records/study_full --out /tmp/study "
        f"--page {STUDY_TABLE.relative_to(BENCH.parent)}")
    page = (BENCH.parent / "docs" / "studies" / "accuracy.md").read_text()
    assert "```{include} _includes/study_full_paired.md" in page
    # the page's hand-kept table of earlier rows repeats none of the recorded settings
    earlier = page[page.index("### The rows whose runs are not kept"):].split("\n\n")[2]
    recorded = {tuple(c.strip() for c in ln.split("|")[1:4]) for ln in rows}
    assert not recorded & {tuple(c.strip() for c in ln.split("|")[1:4]) for ln in earlier.splitlines()[2:]}


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.split("|")[1:-1]]


def test_the_presets_study_quotes_the_accuracy_studys_rows():
    """docs/studies/presets.md sums up each preset's stable and flocculated rows of the full study: its runs,
    packing and psi6 differences, spreads and paired t are those of the rows on docs/studies/accuracy.md (the
    recorded table, checked against the record above, or the table of earlier rows)."""
    page = (BENCH.parent / "docs" / "studies" / "accuracy.md").read_text()
    earlier = page[page.index("### The rows whose runs are not kept"):].split("\n\n")[2].splitlines()[2:]
    rows = {tuple(_cells(ln)[:3]): _cells(ln) for ln in STUDY_TABLE.read_text().splitlines()[2:] + earlier}
    setting = {"balanced": "preset balanced", "fast": "preset fast",
               "balanced before (until the 8-seed rows)": "balanced before (dt_safety 1.4, well 0.1/kappa)"}
    presets = (BENCH.parent / "docs" / "studies" / "presets.md").read_text()
    table = presets[presets.index("| preset | dt_safety |"):].split("\n\n")[0].splitlines()[2:]
    quoted = {_cells(ln)[0]: _cells(ln)[6] for ln in table if _cells(ln)[0] in setting}
    assert set(quoted) == set(setting)

    def number(text):  # "+0.2" -> "0.2", "-1.6" -> "-1.6": the presets page drops the plus sign
        return text.removeprefix("+")

    for name, label in setting.items():
        st, fl = rows[("stable", "preset", label)], rows[("flocculated", "preset", label)]
        runs = sum(int(r[3].split("/")[0]) for r in (st, fl)), sum(int(r[3].split("/")[1].split()[0]) for r in (st, fl))
        expect = [f"{runs[0]}/{runs[1]}"]
        for col, what in ((5, "packing"), (6, "psi6")):
            (ms, ss, ts), (mf, sf, tf) = (re.fullmatch(r"(\S+) \((\S+); (\S+)\)", r[col]).groups() for r in (st, fl))
            expect.append(f"{what} {ms}, {mf} ({number(ss).lstrip('-')}, {number(sf).lstrip('-')}; "
                          f"t {number(ts)}, {number(tf)})")
        assert quoted[name] == "; ".join(expect), f"{name}: page {quoted[name]!r}, study rows {'; '.join(expect)!r}"
