"""The catalogue of issues 8 and 24 through the real CLI: for each bad input or misuse, the exit code, one line
on stderr naming the cause (never a traceback), no file that existed before changed and no lock file left.

The catalogue is machine-readable: CASES (epd commands: argv, exit code, words of the line), ANALYZE_CASES
(bad dumps), CONFIG_CASES (bad campaign configs, each refused alike by `epd plan` and by Snakemake) and
OTHER_CASES (the named tests below: signals, launchers, sizes). docs/integrity.md states their counts, which
test_the_docs_count_the_catalogue checks.

The runs themselves (interrupts, busy folders, full disks) are in test_signals and test_run_folder; this
file drives every command with the inputs a careful user tried, one subprocess each.
"""

from __future__ import annotations

import gzip
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

EPD = [sys.executable, "-m", "epd.cli"]
REPO = Path(__file__).resolve().parents[1]
SCENES = REPO / "workflow" / "epd" / "scenes"
SNAKEMAKE = Path(sys.executable).parent / "snakemake"
CORES = len(os.sched_getaffinity(0))


def _epd(*args, env=None, timeout=120, cwd=None):
    return subprocess.run([*EPD, *map(str, args)], capture_output=True, text=True, timeout=timeout, check=False,
                          env={**os.environ, **(env or {})}, cwd=cwd)


def _snapshot(root: Path) -> dict:
    return {str(p.relative_to(root)): (p.stat().st_size, p.stat().st_mtime_ns, p.read_bytes()[:4096])
            for p in sorted(root.rglob("*")) if p.is_file() and p.name != ".epd.lock"}


def _locks(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob(".epd.lock")}


def _tiny_campaign() -> dict:
    doc = yaml.safe_load((REPO / "config" / "campaigns" / "tiny.yaml").read_text())
    campaign = doc["campaigns"]["tiny"]
    campaign.pop("mpi_points")
    return campaign


def _points(c: dict) -> None:
    c.pop("axes")
    c["points"] = [{"label": "a"}, {"label": "b", "suspension.mg_mM": 1.0}]


# bad campaign configs: (id, change of the tiny campaign (a function of its dict) or the config's text, words of
# the line). Each is a file cfg_<id>.yaml of the work folder; `epd plan` (CASES) and `snakemake -n`
# (test_snakemake_refuses_the_bad_configs_with_the_same_line) must give the same line.
_DUPLICATE = """scenes: []
campaigns:
  tiny:
    base_scene: config/scenes/tiny.yaml
    axes:
      suspension.mg_mM: [0.02, 3.5]
      suspension.mg_mM: [0.1]
    seeds: [1]
"""
CONFIG_CASES = [
    ("duplicate-axis", _DUPLICATE, ["line 7", "duplicate key 'suspension.mg_mM' (first at line 6)"]),
    ("set-and-axis", lambda c: c.update(set={"suspension.mg_mM": 1.0}),
     ["set.suspension.mg_mM: 1.0", "a key not also given by axes"]),
    ("set-holds-an-axis", lambda c: c.update(set={"suspension": {"mg_mM": 1.0}}),
     ["set.suspension", "axes set suspension.mg_mM"]),
    ("set-overridden-by-every-point", lambda c: (_points(c), c.update(set={"suspension.ph0": 5.0}),
                                                 [p.update({"suspension.ph0": 4.0}) for p in c["points"]]),
     ["set.suspension.ph0: 5.0", "points set suspension.ph0 at every point"]),
    ("points-set-one-key-twice", lambda c: (_points(c), c["points"].append({"suspension": {"ph0": 3}, "suspension.ph0": 4})),
     ["points.suspension.ph0", "inside another key"]),
    ("seeds-empty", lambda c: c.update(seeds=[]), ["campaigns.tiny.seeds: []", "at least 1 item"]),
    ("seeds-negative", lambda c: c.update(seeds=[-1]), ["campaigns.tiny.seeds[0]: -1", ">= 1"]),
    ("seeds-string", lambda c: c.update(seeds=["a"]), ["campaigns.tiny.seeds[0]: 'a'", "of type integer"]),
    ("seeds-float", lambda c: c.update(seeds=[1.0]), ["seeds: [1.0]", "a non-empty list of integers"]),
    ("seeds-twice", lambda c: c.update(seeds=[1, 1]), ["seeds: [1, 1]", "distinct seeds"]),
    ("axis-empty", lambda c: c.update(axes={"suspension.mg_mM": []}),
     ["campaigns.tiny.axes.suspension.mg_mM: []", "at least 1 item"]),
    ("axis-values-empty", lambda c: c.update(axes={"suspension.mg_mM": {"values": []}}),
     ["axes.suspension.mg_mM.values: []", "at least 1 item"]),
    ("million-points", lambda c: c.update(axes={"suspension.mg_mM": {"start": 0.01, "stop": 10, "num": 1000},
                                                "domain.suspension.fraction": {"start": 0.1, "stop": 0.3, "num": 1000}}),
     ["1000 x 1000 points x 2 seeds = 2000000 runs", "at most max_runs = 1000 runs"]),
    ("max-runs-zero", lambda c: c.update(max_runs=0), ["campaigns.tiny.max_runs: 0", ">= 1"]),
    ("axis-num-zero", lambda c: c.update(axes={"suspension.mg_mM": {"start": 1, "stop": 2, "num": 0}}),
     ["axes.suspension.mg_mM.num: 0", ">= 1"]),
    ("axis-infinite-start", lambda c: c.update(axes={"suspension.mg_mM": {"start": float("inf"), "stop": 2, "num": 3}}),
     ["axes.suspension.mg_mM", "finite start and stop"]),
    ("log-axis-from-zero", lambda c: c.update(axes={"suspension.mg_mM": {"start": 0, "stop": 2, "num": 3, "scale": "log"}}),
     ["axes.suspension.mg_mM", "start and stop > 0 for scale: log"]),
    ("axis-not-a-scene-key", lambda c: c.update(axes={"suspension.bogus": [1, 2]}),
     ["point (suspension.bogus=1)", "unknown key"]),
    ("axis-value-out-of-range", lambda c: c.update(axes={"suspension.mg_mM": [1.0, 1e9]}),
     ["point (suspension.mg_mM=1000000000.0)", "0 <= x <= 1000 mM"]),
    ("unknown-key", lambda c: c.update(bogus=1), ["campaigns.tiny.bogus", "known keys only"]),
    ("preset-unknown", lambda c: c.update(preset="bogus"), ["campaigns.tiny.preset: 'bogus'", "one of fast, balanced"]),
    ("steps-huge", lambda c: c.update(steps=10**30), ["campaigns.tiny.steps", "<= 10000000000"]),
    ("tasks-zero", lambda c: c.update(tasks=0), ["campaigns.tiny.tasks: 0", ">= 1"]),
    ("reserved-key", lambda c: c.update(set={"numerics.seed": 3}), ["numerics.seed", "not a campaign key"]),
    ("label-twice", lambda c: (_points(c), c["points"][1].update(label="a")), ["points[1].label: 'a'", "distinct labels"]),
    ("point-seed-not-the-campaigns", lambda c: (_points(c), c["points"][1].update(label="b", seeds=[7])),
     ["points[1].seeds: [7]", "seeds of the campaign's [1, 2]"]),
    ("mpi-point-not-an-axis", lambda c: c.update(mpi_points=[{"suspension.ph0": 3}]),
     ["mpi_points.suspension.ph0: 3", "a key of axes"]),
    ("base-scene-missing", lambda c: c.update(base_scene="nope.yaml"), ["base_scene: 'nope.yaml'", "existing scene"]),
    ("base-scene-nested-deep", lambda c: c.update(base_scene="deep.yaml"),
     ["base_scene", "deep.yaml", "nested deeper than 64 levels"]),
    ("base-scene-duplicate-key", lambda c: c.update(base_scene="duplicate.yaml"),
     ["base_scene", "duplicate key 'process'"]),
    ("base-scene-binary", lambda c: c.update(base_scene="binary.yaml"), ["base_scene", "binary"]),
    ("campaign-null", lambda c: c.clear(), ["campaigns.tiny: None", "of type object"]),
    # the decided-stop rule and the boundary refinement (docs/analysis.md, docs/phase_diagrams.md)
    ("stop-unknown", lambda c: c.update(stop="bogus"), ["campaigns.tiny.stop: 'bogus'", "one of duration, decided"]),
    ("stop-in-set", lambda c: c.update(set={"process.stop": "decided"}), ["set.process.stop", "not a campaign key"]),
    ("refine-axis-not-an-axis", lambda c: c.update(refine={"axes": ["suspension.ph0"], "levels": 1, "by": "state"}),
     ["refine.axes: 'suspension.ph0'", "axes of the campaign"]),
    ("refine-levels-zero", lambda c: c.update(refine={"axes": ["suspension.mg_mM"], "levels": 0, "by": "state"}),
     ["campaigns.tiny.refine.levels: 0", ">= 1"]),
    ("refine-by-unknown", lambda c: c.update(refine={"axes": ["suspension.mg_mM"], "levels": 1, "by": "bogus"}),
     ["campaigns.tiny.refine.by: 'bogus'", "one of state, tc_class"]),
    ("refine-points", lambda c: (_points(c), c.update(refine={"axes": ["suspension.mg_mM"], "levels": 1, "by": "state"})),
     ["refine: 'points'", "a campaign of axes"]),
]


def _scene_text(name: str) -> str:
    return (SCENES / f"{name}.yaml").read_text()


def _scene_data(name: str) -> dict:
    return yaml.safe_load(_scene_text(name))


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    """A finished run, a deck folder, bad scene and data files, and a plain file."""
    w = tmp_path_factory.mktemp("catalogue")
    proc = _epd("run", "two_particles", "-o", w / "run", "--steps", "100", "--no-progress")
    assert proc.returncode == 0, proc.stderr
    shutil.copytree(w / "run", w / "run_corrupt")
    meta = json.loads((w / "run_corrupt" / "run.json").read_text())
    restart = w / "run_corrupt" / meta["last_restart"]
    data = restart.read_bytes()
    restart.write_bytes(data[:500] + os.urandom(300) + data[800:])  # a few hundred corrupted bytes
    shutil.copytree(w / "run", w / "run_garbage")
    (w / "run_garbage" / "run.json").write_text("{garbage")
    (w / "a_file").write_text("not a folder\n")
    (w / "binary.yaml").write_bytes(bytes(range(256)) * 20)
    (w / "zeta.csv").write_bytes(b"\x89PNG\r\n\x1a\n" + os.urandom(500))
    two = _scene_text("two_particles")
    (w / "binary_zeta.yaml").write_text(two.replace("particles:", f"particles:\n  zeta_csv: {w / 'zeta.csv'}", 1))
    (w / "duplicate.yaml").write_text(two + "\nprocess: {current_density_mA_cm2: 5.0, duration_s: 0.001}\n")
    laughs = 'lol0: &l0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]\n'
    for i in range(1, 10):
        laughs += f"lol{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * 9) + "]\n"
    (w / "laughs.yaml").write_text(laughs + "name: bomb\ndescription: *l9\n")
    (w / "long_value.yaml").write_text(two.replace("name: two_particles", "name: " + "x" * 200_000, 1))
    (w / "huge.yaml").write_text(two + "\n# " + "y" * 30_000_000 + "\n")
    # variants of the default scene built from its data, so they keep saying the one thing they test
    radius5um = _scene_data("default")
    radius5um["particles"]["size_classes"] = [{"radius_nm": 5000, "fraction": 1.0}]
    radius5um["domain"]["size_um"] = [40.0, 60.0]  # wide enough for 5 um particles: y_min_um is what is wrong
    (w / "radius5um.yaml").write_text(yaml.safe_dump(radius5um))
    tolerance = _scene_data("default")
    tolerance["numerics"].update(table_tolerance=0.001, table_max_points=1000)
    (w / "tolerance.yaml").write_text(yaml.safe_dump(tolerance))
    shutil.copy(Path(__file__).resolve().parents[1] / "config" / "campaigns" / "tiny.yaml", w / "campaigns.yaml")
    (w / "empty.lammpstrj").write_text("")
    (w / "notadump.lammpstrj").write_text("hello\nworld\n")
    shutil.copy(w / "binary.yaml", w / "binary.lammpstrj")
    nan = (w / "run" / "dump.lammpstrj").read_text().splitlines()
    nan[-1] = " ".join(["nan" if i in (2, 3) else v for i, v in enumerate(nan[-1].split())])
    (w / "nan.lammpstrj").write_text("\n".join(nan) + "\n")
    # issue 24
    (w / "deep.yaml").write_text("name: deep\nx: " + "[" * 10_000 + "]" * 10_000 + "\n")
    for tag, row in (("inf", "inf,30"), ("1e300", "1e300,30"), ("m1e300", "-1e300,30"), ("zeta1e300", "5,1e300")):
        (w / f"zeta_{tag}.csv").write_text(f"pH,zeta_mV\n2,40\n{row}\n9,-20\n")
        (w / f"zeta_{tag}.yaml").write_text(two.replace("particles:", f"particles:\n  zeta_csv: {w / f'zeta_{tag}.csv'}", 1))
    head = (w / "run" / "dump.lammpstrj").read_text().splitlines()[:9]
    head[3] = "0"
    (w / "zero_atoms.lammpstrj").write_text("\n".join(head) + "\n")
    head[3] = "-3"
    (w / "negative_atoms.lammpstrj").write_text("\n".join(head) + "\n")
    frame = (w / "run" / "dump.lammpstrj").read_text().splitlines()[:11]  # the first frame: 2 atoms
    (w / "duplicate_ids.lammpstrj").write_text("\n".join([*frame[:10], "1" + frame[10][1:]]) + "\n")
    far = frame[9].split()
    far[2] = "1e300"
    (w / "far_atom.lammpstrj").write_text("\n".join([*frame[:9], " ".join(far), frame[10]]) + "\n")
    (w / "dump.lammpstrj.gz").write_bytes(gzip.compress((w / "run" / "dump.lammpstrj").read_bytes()))
    (w / "foreign").mkdir()
    (w / "foreign" / "notes.txt").write_text("the user's own file\n")
    proc = _epd("analyze", w / "run" / "dump.lammpstrj", "-o", w / "analysis")
    assert proc.returncode == 0, proc.stderr
    (w / "config" / "scenes").mkdir(parents=True)
    shutil.copy(REPO / "config" / "scenes" / "tiny.yaml", w / "config" / "scenes" / "tiny.yaml")
    for name, change, _ in CONFIG_CASES:
        if isinstance(change, str):
            text = change
        else:
            campaign = _tiny_campaign()
            change(campaign)
            text = yaml.safe_dump({"scenes": [], "campaigns": {"tiny": campaign or None}}, sort_keys=False)
        (w / f"cfg_{name}.yaml").write_text(text)
    return w


@pytest.fixture(scope="module")
def read_only(tmp_path_factory):
    mnt = tmp_path_factory.mktemp("ro")
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m,ro", "tmpfs", str(mnt)], capture_output=True,
                          text=True, check=False)
    if proc.returncode != 0:
        pytest.skip(f"cannot mount a read-only tmpfs here (needs root): {proc.stderr.strip()[:200]}")
    yield mnt
    subprocess.run(["umount", "-l", str(mnt)], check=False)


# (id, argv with {w} for the work folder, exit code, words the line must contain)
CASES = [
    # a run folder belongs to one run
    ("rerun-into-finished", ["run", "two_particles", "-o", "{w}/run"], 2, ["holds run", "--resume", "--overwrite"]),
    ("shorter-rerun-other-scene", ["run", "drift", "-o", "{w}/run", "--steps", "10"], 2, ["holds run"]),
    ("deck-over-run-folder", ["deck", "drift", "-o", "{w}/run"], 2, ["is a run folder"]),
    ("deck-over-run-folder-overwrite", ["deck", "drift", "-o", "{w}/run", "--overwrite"], 2, ["is a run folder"]),
    ("resume-corrupted-restart", ["run", "--resume", "{w}/run_corrupt"], 2, ["corrupted"]),
    ("resume-garbage-run-json", ["run", "--resume", "{w}/run_garbage"], 2, ["run.json cannot be read"]),
    ("resume-not-a-run", ["run", "--resume", "{w}/nothing"], 2, ["--resume", "run folder"]),
    ("resume-with-overwrite", ["run", "--resume", "{w}/run", "--overwrite"], 2, ["--overwrite"]),
    # bounded inputs
    ("steps-huge", ["run", "two_particles", "-o", "{w}/new", "--steps", "99999999999999999999"], 2, ["--steps"]),
    ("steps-zero", ["run", "two_particles", "-o", "{w}/new", "--steps", "0"], 2, ["--steps"]),
    ("steps-not-int", ["run", "two_particles", "-o", "{w}/new", "--steps", "abc"], 2, ["--steps", "invalid int"]),
    ("np-zero", ["run", "two_particles", "-o", "{w}/new", "--np", "0"], 2, ["--np"]),
    ("np-huge", ["run", "two_particles", "-o", "{w}/new", "--np", "1000000"], 2, ["--np"]),
    ("billion-laughs", ["run", "{w}/laughs.yaml", "-o", "{w}/new"], 2, ["aliases"]),
    ("duplicate-key", ["run", "{w}/duplicate.yaml", "-o", "{w}/new"], 2, ["duplicate key 'process'"]),
    ("long-value", ["deck", "{w}/long_value.yaml", "-o", "{w}/new"], 2, ["name", "200000 chars"]),
    ("huge-file", ["deck", "{w}/huge.yaml", "-o", "{w}/new"], 2, ["scene", "at most"]),
    # files that are not what they claim
    ("binary-scene", ["run", "{w}/binary.yaml", "-o", "{w}/new"], 2, ["binary"]),
    ("binary-zeta-csv", ["deck", "{w}/binary_zeta.yaml", "-o", "{w}/new"], 2, ["particles.zeta_csv", "binary"]),
    ("radius-5um", ["deck", "{w}/radius5um.yaml", "-o", "{w}/new"], 2, ["domain.suspension.y_min_um"]),
    ("table-tolerance", ["deck", "{w}/tolerance.yaml", "-o", "{w}/new"], 2,
     ["numerics.table_tolerance", "against 5.00e-04 = the tolerance over 2 table levels"]),
    # -o at a file or /dev/null
    ("run-o-file", ["run", "two_particles", "-o", "{w}/a_file"], 2, ["is a file"]),
    ("deck-o-file", ["deck", "two_particles", "-o", "{w}/a_file"], 2, ["is a file"]),
    ("analyze-o-file", ["analyze", "{w}/run/dump.lammpstrj", "-o", "{w}/a_file"], 2, ["a_file"]),
    ("run-o-devnull", ["run", "two_particles", "-o", "/dev/null"], 2, ["/dev/null"]),
    ("deck-o-devnull", ["deck", "two_particles", "-o", "/dev/null"], 2, ["/dev/null"]),
    ("analyze-o-devnull", ["analyze", "{w}/run/dump.lammpstrj", "-o", "/dev/null"], 2, ["/dev/null"]),
    ("figure-o-devnull", ["figure", "zeta", "-o", "/dev/null"], 2, ["/dev/null"]),
    # plots
    ("potential-plot-missing-folder", ["potential", "--plot", "{w}/missing/v.png"], 2, ["does not exist"]),
    ("potential-plot-extension", ["potential", "--plot", "{w}/v.svgz"], 2, ["unknown file type"]),
    ("ph-plot-missing-folder", ["ph", "--plot", "{w}/missing/ph.png"], 2, ["does not exist"]),
    # epd plan: config files and options
    ("plan-missing-config", ["plan", "{w}/missing.yaml"], 2, ["missing.yaml", "No such file"]),
    ("plan-binary-config", ["plan", "{w}/binary.yaml"], 2, ["not UTF-8"]),
    ("plan-a-scene-not-a-config", ["plan", "{w}/radius5um.yaml"], 2, ["radius5um.yaml", "no campaigns"]),
    ("plan-unknown-campaign", ["plan", "{w}/campaigns.yaml", "--campaign", "nope"], 2, ["--campaign", "'nope'", "tiny"]),
    ("plan-rate-negative", ["plan", "{w}/campaigns.yaml", "--ns-per-atom-step", "-1"], 2, ["--ns-per-atom-step", "> 0"]),
    ("plan-cores-zero", ["plan", "{w}/campaigns.yaml", "--cores", "0"], 2, ["--cores", ">= 1"]),
    ("plan-root-missing", ["plan", "{w}/campaigns.yaml", "--root", "{w}/missing"], 2, ["--root", "existing folder"]),
    ("plan-rate-infinite", ["plan", "{w}/campaigns.yaml", "--ns-per-atom-step", "inf"], 2,
     ["--ns-per-atom-step", "finite"]),
    # issue 24: scenes and their files
    ("scene-nested-10000-deep", ["deck", "{w}/deep.yaml", "-o", "{w}/new"], 2,
     ["deep.yaml", "(line 2): nested deeper than 64 levels"]),
    ("run-scene-nested-10000-deep", ["run", "{w}/deep.yaml", "-o", "{w}/new"], 2, ["nested deeper than 64 levels"]),
    ("zeta-csv-ph-inf", ["deck", "{w}/zeta_inf.yaml", "-o", "{w}/new"], 2,
     ["particles.zeta_csv", "zeta_inf.csv: line 3: pH", "from 0 to 14 (not inf)"]),
    ("zeta-csv-ph-1e300", ["deck", "{w}/zeta_1e300.yaml", "-o", "{w}/new"], 2,
     ["zeta_1e300.csv: line 3: pH", "(not 1e300)"]),
    ("zeta-csv-ph-minus-1e300", ["deck", "{w}/zeta_m1e300.yaml", "-o", "{w}/new"], 2,
     ["zeta_m1e300.csv: line 3: pH", "(not -1e300)"]),
    ("zeta-csv-zeta-1e300", ["run", "{w}/zeta_zeta1e300.yaml", "-o", "{w}/new"], 2,
     ["zeta_zeta1e300.csv: line 3: zeta_mV", "+-300 mV (not 1e300)"]),
    # issue 24: dumps
    ("analyze-zero-atoms", ["analyze", "{w}/zero_atoms.lammpstrj"], 2, ["zero_atoms.lammpstrj", "frame 0: 0 atoms"]),
    ("analyze-gzip", ["analyze", "{w}/dump.lammpstrj.gz"], 2, ["dump.lammpstrj.gz", "a gzip-compressed file"]),
    ("analyze-negative-atoms", ["analyze", "{w}/negative_atoms.lammpstrj"], 2, ["frame 0: -3 atoms"]),
    ("analyze-duplicate-ids", ["analyze", "{w}/duplicate_ids.lammpstrj"], 2,
     ["dump atom ids: 'id 1 on 2 atoms'", "distinct ids", "duplicate_ids.lammpstrj"]),
    ("analyze-coordinate-1e300", ["analyze", "{w}/far_atom.lammpstrj"], 2,
     ["far_atom.lammpstrj", "frame 0: non-finite coordinates"]),
    ("analyze-bin-width-1e-300", ["analyze", "{w}/run/dump.lammpstrj", "--bin-width-um", "1e-300"], 2,
     ["--bin-width-um", "at most 100000 bins"]),
    # issue 24: output folders (never overwritten, no run inside a run, no lock left behind)
    ("analyze-o-foreign-folder", ["analyze", "{w}/run/dump.lammpstrj", "-o", "{w}/foreign"], 2,
     ["notes.txt", "which epd analyze did not write"]),
    ("analyze-o-previous-analysis", ["analyze", "{w}/run/dump.lammpstrj", "-o", "{w}/analysis"], 2,
     ["holds a previous analysis", "frames.csv", "pass --overwrite"]),
    ("analyze-o-run-folder-overwrite", ["analyze", "{w}/run/dump.lammpstrj", "-o", "{w}/run", "--overwrite"], 2,
     ["run.json", "which epd analyze did not write"]),
    ("analyze-overwrite-without-o", ["analyze", "{w}/run/dump.lammpstrj", "--overwrite"], 2, ["--overwrite", "-o DIR"]),
    ("run-o-inside-run", ["run", "two_particles", "-o", "{w}/run/sub", "--steps", "10"], 2,
     ["run/sub", "is inside the run folder", "it has run.json"]),
    ("deck-o-inside-run", ["deck", "two_particles", "-o", "{w}/run/restart/sub"], 2, ["is inside the run folder"]),
    ("run-o-foreign-folder", ["run", "two_particles", "-o", "{w}/foreign", "--steps", "10"], 2, ["is not empty"]),
    ("deck-o-foreign-folder", ["deck", "two_particles", "-o", "{w}/foreign"], 2, ["is not empty"]),
    ("resume-a-foreign-folder", ["run", "--resume", "{w}/foreign"], 2, ["--resume", "run folder"]),
    # issue 24: bounded launches
    ("np-above-cores", ["run", "two_particles", "-o", "{w}/new", "--np", str(CORES + 1)], 2,
     [f"--np: {CORES + 1} is not allowed", f"at most {CORES} ranks", "cores"]),
    ("np-above-slurm-tasks", ["run", "two_particles", "-o", "{w}/new", "--np", "2"], 2,
     ["--np: 2 is not allowed", "at most 1 ranks", "SLURM_NTASKS=1"], {"SLURM_JOB_ID": "7", "SLURM_NTASKS": "1"}),
    *[(f"plan-config-{name}", ["plan", f"{{w}}/cfg_{name}.yaml", "--root", "{w}"], 2, words)
      for name, _, words in CONFIG_CASES],
    # usage
    ("run-no-args", ["run"], 2, ["epd run"]),
    ("unknown-command", ["frobnicate"], 2, ["invalid choice"]),
]

# bad dumps for `epd analyze`: the analysis (another helper's) owns the messages; the CLI's one error
# path must turn whatever it raises into one line with a non-zero code
ANALYZE_CASES = [
    ("analyze-empty", ["analyze", "{w}/empty.lammpstrj"]),
    ("analyze-binary", ["analyze", "{w}/binary.lammpstrj"]),
    ("analyze-not-a-dump", ["analyze", "{w}/notadump.lammpstrj"]),
    ("analyze-nan", ["analyze", "{w}/nan.lammpstrj"]),
    ("analyze-step-0", ["analyze", "{w}/run/dump.lammpstrj", "--step", "0"]),
    ("analyze-start-after-stop", ["analyze", "{w}/run/dump.lammpstrj", "--start", "5", "--stop", "2"]),
]


def _check(work, argv, env=None):
    before, locks = _snapshot(work), _locks(work)
    t0 = time.monotonic()
    proc = _epd(*[a.format(w=work) for a in argv], env=env)
    elapsed = time.monotonic() - t0
    # one error line; `epd analyze` may precede it with its one-line notes on what it could not know
    lines = [ln for ln in proc.stderr.strip().splitlines() if not ln.startswith("epd analyze: note: ")]
    assert "Traceback" not in proc.stderr, proc.stderr[-3000:]
    assert len(lines) == 1, proc.stderr[-3000:]
    assert len(lines[0]) < 700, f"{len(lines[0])} characters"
    assert _snapshot(work) == before, "a file that existed before changed"
    assert _locks(work) == locks, f"a refused command left a lock file: {sorted(_locks(work) - locks)}"
    assert not (work / "new").exists() and not (work / "missing").exists(), "nothing is created on refusal"
    return proc, lines[0], elapsed


@pytest.mark.parametrize(("argv", "code", "words", "env"), [(*c[1:4], c[4] if len(c) > 4 else None) for c in CASES],
                         ids=[c[0] for c in CASES])
def test_catalogue(work, argv, code, words, env):
    proc, line, elapsed = _check(work, argv, env=env)
    assert proc.returncode == code, line
    assert line.startswith("epd") and "error:" in line, line
    for w in words:
        assert w in line, line
    assert elapsed < 60


@pytest.mark.parametrize("argv", [c[1] for c in ANALYZE_CASES], ids=[c[0] for c in ANALYZE_CASES])
def test_analyze_bad_dumps_are_one_line(work, argv):
    proc, line, _ = _check(work, argv)
    # a bad frame after good ones is a failed analysis (exit 1; the frames before it are written), else bad input
    partial = "nan.lammpstrj" in " ".join(argv)
    assert proc.returncode == (1 if partial else 2), line
    assert line.startswith("epd analyze: error:"), line


def test_debug_shows_the_traceback(work):
    proc = _epd("--debug", "run", work / "binary.yaml", "-o", work / "new")
    assert proc.returncode != 0 and "Traceback" in proc.stderr


@pytest.mark.parametrize("cmd", ["run", "deck", "analyze", "figure"])
def test_output_on_a_read_only_filesystem(work, read_only, cmd):
    argv = {"run": ["run", "two_particles", "-o", f"{read_only}/r"],
            "deck": ["deck", "two_particles", "-o", f"{read_only}/r"],
            "analyze": ["analyze", "{w}/run/dump.lammpstrj", "-o", f"{read_only}/r"],
            "figure": ["figure", "zeta", "-o", f"{read_only}/zeta.png"]}[cmd]
    proc, line, _ = _check(work, argv)
    assert proc.returncode == 2, line
    assert "Read-only file system" in line or "not writable" in line or "read-only" in line, line


def test_launcher_that_epd_cannot_join_is_refused(work):
    """PMI_SIZE=2 as a launcher would set it, but this process is a singleton: refuse, do not run 1 of 2."""
    proc, line, _ = _check(work, ["run", "two_particles", "-o", "{w}/new", "--steps", "10"],
                           env={"PMI_SIZE": "2", "PMI_RANK": "0"})
    assert proc.returncode == 2 and "cannot join the launcher's MPI" in line
    proc, line, _ = _check(work, ["run", "two_particles", "-o", "{w}/new", "--steps", "10"],
                           env={"SLURM_STEP_ID": "0", "SLURM_NTASKS": "3", "SLURM_PROCID": "0"})
    assert proc.returncode == 2 and "srun SLURM_NTASKS=3" in line
    proc, line, _ = _check(work, ["run", "two_particles", "-o", "{w}/new", "--steps", "10"],
                           env={"OMPI_COMM_WORLD_SIZE": "4", "OMPI_COMM_WORLD_RANK": "0"})
    assert proc.returncode == 2 and "OMPI_COMM_WORLD_SIZE=4" in line
    # a batch script is one process even with SLURM_NTASKS set: it runs (serially), no refusal
    from epd.run.mpi import detect_launch

    assert not detect_launch({"SLURM_NTASKS": "4", "SLURM_PROCID": "0", "SLURM_JOB_ID": "7"}).parallel
    assert detect_launch({"SLURM_STEP_ID": "0", "SLURM_STEP_NUM_TASKS": "2", "SLURM_PROCID": "1"}).rank == 1
    proc, line, _ = _check(work, ["run", "two_particles", "-o", "{w}/new", "--np", "2"],
                           env={"PMI_SIZE": "2", "PMI_RANK": "0"})
    assert proc.returncode == 2 and "--np 2" in line and "already one of 2 tasks" in line
    # a second task of such a launch prints nothing (only task 0 speaks)
    proc = _epd("run", "two_particles", "-o", work / "new", "--steps", "10",
                env={"PMI_SIZE": "2", "PMI_RANK": "1"})
    assert proc.returncode == 2 and proc.stderr == ""


# -- issue 24: the cases that are not one refused command line ------------------------------------------------

def _plan_core(line: str, config: Path) -> str:
    """What `epd plan` says without its prefix and the config file's name: the part Snakemake must say too."""
    core = line.removeprefix("epd plan: error: ")
    return core.removeprefix(f"{config}: ")


def _snakemake_dry_run(workdir: Path, config: Path):
    cmd = [str(SNAKEMAKE), "--snakefile", str(REPO / "Snakefile"), "--directory", str(workdir), "--cores", "1",
           "--configfile", str(config), "-n"]
    return _measured(cmd, cwd=workdir)


def _measured(cmd, cwd=None, env=None):
    """(exit code, stdout + stderr, wall s, peak RSS MB) of one process, its own rusage (os.wait4)."""
    t0 = time.monotonic()
    with subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                          env={**os.environ, **(env or {})}) as proc:
        out = proc.stdout.read()
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
    return proc.returncode, out, time.monotonic() - t0, usage.ru_maxrss / 1024


@pytest.fixture(scope="module")
def sm_work(work, tmp_path_factory):
    """A working directory for Snakemake (its .snakemake/ stays out of the catalogue's folder): the configs and
    the base scenes they name."""
    w = tmp_path_factory.mktemp("snakemake")
    shutil.copytree(work / "config", w / "config")
    for p in [*work.glob("cfg_*.yaml"), work / "deep.yaml", work / "duplicate.yaml", work / "binary.yaml"]:
        shutil.copy(p, w / p.name)
    return w


@pytest.mark.slow
@pytest.mark.parametrize(("name", "words"), [(c[0], c[2]) for c in CONFIG_CASES], ids=[c[0] for c in CONFIG_CASES])
def test_snakemake_refuses_the_bad_configs_with_the_same_line(sm_work, name, words):
    config = sm_work / f"cfg_{name}.yaml"
    plan = _epd("plan", config, "--root", sm_work)
    assert plan.returncode == 2, plan.stderr
    core = _plan_core(plan.stderr.strip(), config)
    code, out, _, _ = _snakemake_dry_run(sm_work, config)
    assert code != 0, out[-3000:]
    assert f"config: {core}" in out, f"epd plan: {core}\nsnakemake:\n{out[-3000:]}"
    assert "Traceback" not in out and "AttributeError" not in out and "jsonschema" not in out, out[-3000:]
    for w in words:
        assert w in core


def test_a_million_points_are_refused_before_anything_is_expanded(work):
    """1000 x 1000 points (issue 24: `epd plan` over 60 s and 717 MB): the campaign loader refuses them within a
    second and a few MB, and `epd plan` as fast and as small as a config the schema refuses, side by side."""
    import tracemalloc

    from epd.campaign import load_campaign
    from epd.errors import InputError

    spec = yaml.safe_load((work / "cfg_million-points.yaml").read_text())["campaigns"]["tiny"]
    tracemalloc.start()
    t0 = time.perf_counter()
    with pytest.raises(InputError, match="2000000 runs"):
        load_campaign("tiny", spec, workdir=work)
    elapsed = time.perf_counter() - t0
    peak_mb = tracemalloc.get_traced_memory()[1] / 2**20
    tracemalloc.stop()
    assert elapsed < 1.0 and peak_mb < 5.0, (elapsed, peak_mb)

    million = work / "cfg_million-points.yaml"
    baseline = work / "cfg_seeds-empty.yaml"  # refused by the schema, nothing loaded
    runs: dict[Path, list] = {}
    for config in (baseline, million) * 3:
        code, out, wall, rss = _measured([*EPD, "plan", str(config), "--root", str(work)])
        assert code == 2 and "Traceback" not in out, out[-2000:]
        runs.setdefault(config, []).append((wall, rss))
    wall_base, rss_base = min(w for w, _ in runs[baseline]), min(r for _, r in runs[baseline])
    wall, rss = min(w for w, _ in runs[million]), max(r for _, r in runs[million])
    # generous bounds on a shared, loaded machine (an interpreter start alone took 1-5 s there)
    assert wall - wall_base < 3.0, (wall, wall_base)
    assert rss - rss_base < 5.0, (rss, rss_base)
    assert wall < 60 and rss < 300, (wall, rss)


@pytest.mark.slow
def test_snakemake_refuses_a_million_points_before_anything_is_expanded(sm_work):
    """`snakemake -n` of 1000 x 1000 points (issue 24: 1.2 GB and 120 s): as fast and small as a refused schema."""
    runs = {}
    for name in ("seeds-empty", "million-points", "seeds-empty", "million-points"):
        code, out, wall, rss = _snakemake_dry_run(sm_work, sm_work / f"cfg_{name}.yaml")
        assert code != 0, out[-2000:]
        assert ("max_runs = 1000" if name == "million-points" else "seeds: []") in out, out[-2000:]
        runs.setdefault(name, []).append((wall, rss))
    wall_base, rss_base = min(w for w, _ in runs["seeds-empty"]), min(r for _, r in runs["seeds-empty"])
    wall, rss = min(w for w, _ in runs["million-points"]), max(r for _, r in runs["million-points"])
    assert wall - wall_base < 5.0, (wall, wall_base)
    assert rss - rss_base < 10.0, (rss, rss_base)
    assert wall < 120 and rss < 500, (wall, rss)


@pytest.mark.lammps
def test_sigterm_during_the_deck_build_is_one_line(tmp_path):
    """SIGTERM while the tables are computed (a fresh cache: several seconds) ends like Ctrl-C: one line, 143."""
    proc = subprocess.Popen([*EPD, "deck", "paper_stable", "-o", str(tmp_path / "deck")], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env={**os.environ, "EPD_CACHE_DIR": str(tmp_path / "c")})
    time.sleep(1.5)
    assert proc.poll() is None, "the deck was built before the signal: the test needs a longer build"
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    assert err.strip().splitlines() == ["epd deck: error: interrupted (SIGTERM)"], err
    assert not (tmp_path / "deck").exists()


def test_a_foreign_dump_says_t_c_is_unknown(work, tmp_path):
    """Without run.json or interaction options no pair is known to be bound: t_c is unknown, not 'not reached'."""
    shutil.copy(work / "run" / "dump.lammpstrj", tmp_path / "foreign.lammpstrj")
    proc = _epd("analyze", tmp_path / "foreign.lammpstrj")
    assert proc.returncode == 0, proc.stderr
    last = proc.stdout.strip().splitlines()[-1]
    assert "t_c" in last and "unknown (no interaction parameters" in last and "not reached" not in last, last
    proc = _epd("analyze", tmp_path / "foreign.lammpstrj", "--zeta-mV", "30", "--debye-length-nm", "10")
    assert proc.returncode == 0 and proc.stdout.strip().splitlines()[-1].endswith("not reached"), proc.stdout


def test_more_ranks_than_cores_under_mpirun_are_refused(work):
    """The campaign's MPI path (mpirun -n N epd run): N ranks on a node of fewer cores stop before LAMMPS starts."""
    from epd.lammps_runtime import mpi_environment, venv_lib_dir

    mpirun = venv_lib_dir().parent / "bin" / "mpirun"
    before, locks = _snapshot(work), _locks(work)
    proc = subprocess.run([str(mpirun), "-np", str(CORES + 1), *EPD, "run", "two_particles", "-o",
                           str(work / "new"), "--steps", "10"], capture_output=True, text=True, timeout=120,
                          env={**os.environ, **mpi_environment()}, check=False)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1, proc.stderr[-2000:]
    assert f"launched as {CORES + 1} ranks on this node (MPI_LOCALNRANKS={CORES + 1})" in lines[0], lines[0]
    assert f"at most {CORES} can run at once" in lines[0], lines[0]
    assert not (work / "new").exists() and _snapshot(work) == before and _locks(work) == locks


def test_analyze_overwrite_replaces_only_its_own_previous_analysis(work, tmp_path):
    """--overwrite removes the previous analysis (also its per-dump sub-folders: no stale table is left)."""
    dump = work / "run" / "dump.lammpstrj"
    out = tmp_path / "a"
    assert _epd("analyze", dump, dump, "-o", out).returncode == 0
    assert sorted(p.name for p in out.iterdir()) == ["run_dump", "run_dump_2"]
    proc = _epd("analyze", dump, "-o", out, "--overwrite")
    assert proc.returncode == 0, proc.stderr
    assert f"-o {out}: --overwrite removed the previous analysis (12 files)" in proc.stderr
    assert sorted(p.name for p in out.iterdir()) == sorted(
        ["analysis.json", "bonds.csv", "clusters.csv", "frames.csv", "particles.csv", "profiles.csv"])
    assert json.loads((out / "analysis.json").read_text())["n_frames"] == 2


# the named tests (CONFIG_CASES are counted by their own list: they parametrise the Snakemake test)
OTHER_CASES = [
    "test_debug_shows_the_traceback",
    "test_output_on_a_read_only_filesystem",
    "test_launcher_that_epd_cannot_join_is_refused",
    "test_a_million_points_are_refused_before_anything_is_expanded",
    "test_snakemake_refuses_a_million_points_before_anything_is_expanded",
    "test_sigterm_during_the_deck_build_is_one_line",
    "test_a_foreign_dump_says_t_c_is_unknown",
    "test_more_ranks_than_cores_under_mpirun_are_refused",
    "test_analyze_overwrite_replaces_only_its_own_previous_analysis",
]


def test_the_docs_count_the_catalogue():
    """docs/integrity.md states the size of each list of the catalogue; the lists are the source."""
    import re

    text = (REPO / "docs" / "integrity.md").read_text()
    section = text.split("## Catalogue of hostile inputs", 1)[1].split("\n## ", 1)[0]
    stated = {m.group(1): int(m.group(2)) for m in re.finditer(r"^\| `(\w+)` \| (\d+) \|", section, re.M)}
    lists = {"CASES": CASES, "ANALYZE_CASES": ANALYZE_CASES, "CONFIG_CASES": CONFIG_CASES, "OTHER_CASES": OTHER_CASES}
    assert stated == {k: len(v) for k, v in lists.items()}
    total = re.search(r"(\d+) cases in all", section)
    assert total is not None and int(total.group(1)) == sum(map(len, lists.values()))
    assert all(name in globals() for name in OTHER_CASES)
