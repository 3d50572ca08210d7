"""Content identity (epd.content, docs/integrity.md): a file a scene reads enters the point id and run.json by its
bytes; a run or kept summary stands for its point only while the deck the point builds now is the one it ran."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from epd.campaign import load_campaign
from epd.content import deck_sha256, input_difference, input_hashes, without_comments

REPO = Path(__file__).resolve().parents[1]
DEFAULT_CSV = REPO / "potentials" / "zeta_ZrO2_paper_fig1.csv"
SNAKEMAKE = Path(sys.executable).parent / "snakemake"
EPD = [sys.executable, "-m", "epd.cli"]


def _csv_with_zeta_at_ph4(path: Path, zeta_mV: float) -> Path:
    """The shipped zeta curve with its pH 4 row set to ``zeta_mV`` (the issue's 35 -> 5 mV edit)."""
    lines = DEFAULT_CSV.read_text().splitlines()
    out = [f"4.0,{zeta_mV:g}" if ln.split(",")[0].strip() in ("4", "4.0") else ln for ln in lines]
    assert out != lines or zeta_mV == 35.0, "the shipped curve has a pH 4 row"
    path.write_text("\n".join(out) + "\n")
    return path


def _workdir(tmp: Path, zeta_mV: float = 35.0) -> Path:
    """A working directory: the tiny scene reading ``zeta.csv`` beside it, one point and one seed."""
    (tmp / "config" / "scenes").mkdir(parents=True)
    scene = yaml.safe_load((REPO / "config" / "scenes" / "tiny.yaml").read_text())
    scene["particles"]["zeta_csv"] = "zeta.csv"
    (tmp / "config" / "scenes" / "tiny.yaml").write_text(yaml.safe_dump(scene, sort_keys=False))
    _csv_with_zeta_at_ph4(tmp / "config" / "scenes" / "zeta.csv", zeta_mV)
    spec = {"base_scene": "config/scenes/tiny.yaml", "axes": {"suspension.mg_mM": [0.02]}, "seeds": [1],
            "resources": {"run": {"runtime_min": 10, "mem_mb": 500}}}
    (tmp / "one.yaml").write_text(yaml.safe_dump({"scenes": [], "campaigns": {"one": spec}}, sort_keys=False))
    return tmp


def _campaign(wd: Path):
    spec = yaml.safe_load((wd / "one.yaml").read_text())["campaigns"]["one"]
    return load_campaign("one", spec, workdir=wd)


def test_a_point_id_hashes_the_zeta_csv_by_content_not_by_path(tmp_path):
    wd = _workdir(tmp_path / "a")
    pid = _campaign(wd).points[0].id
    csv = wd / "config" / "scenes" / "zeta.csv"
    text = csv.read_text()
    csv.write_text(text + "\n")  # other bytes, same curve: content decides, so a new point
    assert _campaign(wd).points[0].id != pid
    csv.write_text(text)
    assert _campaign(wd).points[0].id == pid, "the same bytes give the same id"
    _csv_with_zeta_at_ph4(csv, 5.0)
    assert _campaign(wd).points[0].id != pid
    # the same content at another path is the same point
    wd2 = _workdir(tmp_path / "b")
    assert _campaign(wd2).points[0].id == pid
    # a scene that names no file keeps its id (the committed campaigns' ids stay)
    from epd.campaign import point_id

    plain = _campaign(wd).points[0].scene | {"particles": {"count": 30}}
    assert input_hashes(plain) == {}
    assert point_id(plain) == point_id(json.loads(json.dumps(plain)))


def test_input_difference_names_the_file_and_both_hashes(tmp_path):
    csv = _csv_with_zeta_at_ph4(tmp_path / "z.csv", 35.0)
    scene = {"particles": {"zeta_csv": str(csv)}}
    rec = input_hashes(scene)
    assert rec["particles.zeta_csv"]["sha256"] == __import__("hashlib").sha256(csv.read_bytes()).hexdigest()
    assert input_difference(rec, scene) is None
    _csv_with_zeta_at_ph4(csv, 5.0)
    why = input_difference(rec, scene)
    assert why.startswith(f"particles.zeta_csv {csv}: its content changed since the run read it (sha256 "
                          f"{rec['particles.zeta_csv']['sha256'][:12]}, now ")
    assert "recorded no sha256" in input_difference({}, scene)
    csv.unlink()
    assert "the file is gone" in input_difference(rec, scene)


def test_the_deck_hash_ignores_comments_and_the_data_title_but_not_a_number():
    deck = "# header, epd 0.1.0\nvariable dt equal 0.5  # time step\nrun ${n_steps}\n"
    files = {"dlvo.table": "# made by epd 0.1.0\nDLVO_1_1\n1 0.8 -0.27 -15.4\n",
             "particles.data": "LAMMPS data file (epd 0.1.0, seed 1)\n\n2 atoms\n"}
    h = deck_sha256(deck, files)
    assert without_comments(deck) == "variable dt equal 0.5\nrun ${n_steps}"
    assert deck_sha256(deck.replace("epd 0.1.0", "epd 0.2.0").replace("time step", "dt"), {
        k: v.replace("0.1.0", "0.2.0") for k, v in files.items()}) == h
    assert deck_sha256(deck.replace("0.5", "0.4"), files) != h
    assert deck_sha256(deck, {**files, "dlvo.table": files["dlvo.table"].replace("-15.4", "-23.1")}) != h
    assert deck_sha256(deck, {**files, "particles.data": files["particles.data"].replace("2 atoms", "3 atoms")}) != h


def test_a_kept_summary_that_ran_another_time_step_is_superseded(tmp_path):
    """A summary made before deck hashes existed (no deck_sha256) is compared by its dt_s and n_steps with the
    deck its point builds now (the issue's Fig. 4 summaries: 2.8e-6 s recorded, 2.2e-6 s now)."""
    from epd.deck import build_deck, time_step_plan
    from epd.report.summary import stale_summary
    from epd.scene import scene_from_dict

    camp = _campaign(_workdir(tmp_path))
    r = camp.runs[0]
    scene = scene_from_dict(r.point.run_scene(r.seed), base_dir=camp.base_path.parent)
    dt_s, n = time_step_plan(scene)
    run = {"scene": scene.to_dict(), "inputs": input_hashes(scene.data), "dt_s": dt_s, "n_steps": n}
    assert stale_summary({"run": run}, scene) is None
    why = stale_summary({"run": {**run, "dt_s": 1.25 * dt_s}}, scene)
    assert why == f"dt_s was {1.25 * dt_s:.6g} s ({n} steps), the deck built now has {dt_s:.6g} s ({n} steps)"
    assert stale_summary({"run": {**run, "n_steps": n + 1}}, scene) == f"n_steps was {n + 1}, the deck built now has {n}"
    # with a deck hash: the whole deck (here one table value) decides
    deck = build_deck(scene)
    assert stale_summary({"run": {**run, "deck_sha256": deck.sha256}}, scene) is None
    why = stale_summary({"run": {**run, "deck_sha256": "0" * 64}}, scene)
    assert why.startswith("its deck (in.lammps and its tables, comments aside) differs from the one built now "
                          "(deck_sha256 000000000000, now ")
    # a changed CSV is named with its hashes
    _csv_with_zeta_at_ph4(Path(scene.data["particles"]["zeta_csv"]), 5.0)
    assert "particles.zeta_csv" in stale_summary({"run": run}, scene_from_dict(scene.to_dict()))


def _snakemake(wd: Path, *args) -> tuple[int, str]:
    cmd = ["timeout", "-k", "10", "240", str(SNAKEMAKE), "--snakefile", str(REPO / "Snakefile"), "--directory",
           str(wd), "--profile", str(REPO / "workflow" / "profiles" / "local"), "--configfile", str(wd / "one.yaml"),
           "--cores", "1", *args]
    res = subprocess.run(cmd, capture_output=True, text=True, cwd=wd)
    return res.returncode, res.stdout + res.stderr


@pytest.mark.lammps
@pytest.mark.slow
def test_a_changed_zeta_csv_reruns_its_point_and_the_table_refuses_the_old_run(tmp_path):
    wd = _workdir(tmp_path)
    rc, out = _snakemake(wd, "results/campaigns/one/table.csv")
    assert rc == 0, out[-3000:]
    old = _campaign(wd).points[0]
    run_dir = wd / "results" / "campaigns" / "one" / "runs" / old.id / "seed1_np1"
    run = json.loads((run_dir / "run.json").read_text())
    csv = wd / "config" / "scenes" / "zeta.csv"
    assert run["inputs"] == {"particles.zeta_csv": {"path": str(csv.resolve()), "sha256": input_hashes(
        {"particles": {"zeta_csv": str(csv)}})["particles.zeta_csv"]["sha256"]}}
    assert len(run["deck_sha256"]) == 64
    rc, out = _snakemake(wd, "-n", "results/campaigns/one/table.csv")
    assert rc == 0 and "Nothing to be done" in out, out[-2000:]
    plan = subprocess.run([*EPD, "plan", "one.yaml", "--root", str(wd)], capture_output=True, text=True, cwd=wd)
    assert "1 runs, 1 done" in plan.stdout, plan.stdout + plan.stderr

    _csv_with_zeta_at_ph4(csv, 5.0)  # the edit: zeta at pH 4 from 35 to 5 mV
    new = _campaign(wd).points[0]
    assert new.id != old.id
    rc, out = _snakemake(wd, "-n", "results/campaigns/one/table.csv")
    assert rc == 0 and "campaign_run" in out and f"runs/{new.id}/seed1_np1" in out, out[-2000:]
    plan = subprocess.run([*EPD, "plan", "one.yaml", "--root", str(wd)], capture_output=True, text=True, cwd=wd)
    assert "1 runs, 0 done" in plan.stdout, plan.stdout + plan.stderr
    # the table of the old manifest (the old point id) refuses the old run, naming the file
    manifest = wd / "results" / "campaigns" / "one" / "manifest.json"
    table = subprocess.run([sys.executable, "-m", "epd.campaign", "table", str(manifest), "-o", str(tmp_path / "t.csv")],
                           capture_output=True, text=True, cwd=wd)
    lines = table.stderr.strip().splitlines()
    assert table.returncode == 1 and len(lines) == 1, table.stderr
    assert f"run {run_dir.relative_to(wd)} no longer stands for its scene" in lines[0]
    assert "particles.zeta_csv" in lines[0] and "its content changed since the run read it" in lines[0]
    assert not (tmp_path / "t.csv").exists()

    # the same run against a deck that changed (as a code change of the time step would): refused, named
    from epd.campaign.table import check_run_is_current, scene_file
    from epd.errors import UserError

    _csv_with_zeta_at_ph4(csv, 35.0)
    scene_path = scene_file(wd, "one", old.id, 1)
    check_run_is_current(run_dir, run, scene_path)  # back to the file it read: it stands again
    with pytest.raises(UserError, match=rf"dt_s was {1.5 * run['dt_s']:.6g} s .* the deck built now has {run['dt_s']:.6g} s"):
        check_run_is_current(run_dir, {**run, "dt_s": 1.5 * run["dt_s"]}, scene_path)
    with pytest.raises(UserError, match="its deck .* differs from the one built now"):
        check_run_is_current(run_dir, {**run, "deck_sha256": "f" * 64}, scene_path)
    shutil.rmtree(wd / "results")


def test_a_csv_named_by_an_axis_is_read_beside_the_base_scene_and_hashed(tmp_path):
    wd = _workdir(tmp_path)
    other = _csv_with_zeta_at_ph4(wd / "config" / "scenes" / "other.csv", 5.0)
    spec = yaml.safe_load((wd / "one.yaml").read_text())["campaigns"]["one"]
    spec["axes"] = {"particles.zeta_csv": ["zeta.csv", "other.csv"]}
    camp = load_campaign("one", spec, workdir=wd)  # the CSVs are beside the base scene, not in wd
    a, b = camp.points
    assert b.scene["particles"]["zeta_csv"] == str(other.resolve())
    assert a.id != b.id and a.id == _campaign(wd).points[0].id  # zeta.csv by content: the base point's id
