"""``epd analyze`` (epd.commands.analyze): JSON contract, CSV tables, corrupt dumps, bad input."""

import csv
import json

import numpy as np
import pytest
from analysis_synthetic import A, dump_2d, hex_deposit, write_run_json

from epd.cli import main


def _csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture
def run_folder(tmp_path):
    p, lx = hex_deposit(20, 10)
    rng = np.random.default_rng(0)
    susp = np.column_stack([rng.uniform(0, lx, 30), np.linspace(30 * A, 70 * A, 30)])
    frames = [(500 * k, np.vstack([p, susp]), A, None) for k in range(3)]
    folder = tmp_path / "run"
    folder.mkdir()
    write_run_json(folder, dt_s=1e-5, debye_length_m=38e-9)
    dump_2d(folder / "dump.lammpstrj", frames, lx, 80 * A)
    return folder


def test_json_contract(run_folder, capsys):
    assert main(["analyze", str(run_folder / "dump.lammpstrj"), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert len(doc["frames"]) == 3
    for f in doc["frames"]:
        for key in ("time_s", "packing_density", "psi6", "deposit_count", "state"):
            assert key in f
    fin = doc["final"]
    assert fin == doc["frames"][-1]
    assert fin["time_s"] == pytest.approx(1000 * 1e-5) and fin["deposit_count"] == 200
    assert abs(fin["packing_density"] - 0.9069) < 0.002 and fin["psi6"] > 0.99
    assert fin["state"] == "stable" and doc["t_c_s"] is None and "t_c_s" in doc
    assert doc["interaction"]["source"] == "run.json" and doc["dt_s"] == 1e-5


def test_tables_and_text(run_folder, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["analyze", str(run_folder / "dump.lammpstrj"), "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "stable" in text and "t_c" in text
    for name in ("frames.csv", "profiles.csv", "clusters.csv", "particles.csv", "bonds.csv", "analysis.json"):
        assert (out / name).is_file(), name
    rows = _csv(out / "frames.csv")
    assert len(rows) == 3 and float(rows[-1]["packing_density"]) == pytest.approx(0.9069, abs=0.002)
    parts = _csv(out / "particles.csv")
    assert len(parts) == 230 and sum(int(r["in_deposit"]) for r in parts) == 200
    assert json.loads((out / "analysis.json").read_text())["n_frames"] == 3


def test_corrupt_dump_reports_and_keeps_good_frames(run_folder, tmp_path, capsys):
    dump = run_folder / "dump.lammpstrj"
    lines = dump.read_text().splitlines(keepends=True)
    dump.write_text("".join(lines[:-50]))  # the last frame is cut short
    out = tmp_path / "out"
    assert main(["analyze", str(dump), "--json", "-o", str(out)]) == 1
    cap = capsys.readouterr()
    assert f"{dump}: frame 2 (step 1000): truncated" in cap.err
    doc = json.loads(cap.out)
    assert len(doc["frames"]) == 2 and doc["error"].startswith(str(dump))
    assert len(_csv(out / "frames.csv")) == 2


def test_own_dump_without_run_json(tmp_path, capsys):
    p, lx = hex_deposit(10, 6)
    dump_2d(tmp_path / "mine.dump", [(0, p, A, None)], lx, 30 * A)
    argv = ["analyze", str(tmp_path / "mine.dump"), "--dt-s", "1e-6", "--zeta-mV", "30", "--debye-length-nm", "5",
            "--json"]
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["interaction"]["zeta_V"] == pytest.approx(0.03)
    assert doc["interaction"]["kappa_per_m"] == pytest.approx(2e8) and doc["interaction"]["source"] == "arguments"


def test_two_dumps_and_region(run_folder, tmp_path, capsys):
    d = str(run_folder / "dump.lammpstrj")
    assert main(["analyze", d, d, "--region-um", "y=1:7", "--json", "-o", str(tmp_path / "o")]) == 0
    docs = json.loads(capsys.readouterr().out)
    assert isinstance(docs, list) and len(docs) == 2
    assert docs[0]["options"]["selection"]["y_min_m"] == pytest.approx(1e-6)
    assert len(list((tmp_path / "o").iterdir())) == 2


@pytest.mark.parametrize("argv,msg", [
    (["--region-um", "q=1:2"], "--region-um"),
    (["--contact-gap", "-1"], "--contact-gap"),
    (["--run-json", "/nonexistent/run.json"], "--run-json"),
])
def test_bad_input_is_a_user_error(run_folder, capsys, argv, msg):
    assert main(["analyze", str(run_folder / "dump.lammpstrj"), *argv]) == 2
    assert msg in capsys.readouterr().err


def test_missing_dump(tmp_path, capsys):
    assert main(["analyze", str(tmp_path / "none.dump")]) == 2
    assert "DUMP" in capsys.readouterr().err


def test_scene_supplies_the_interaction(tmp_path, capsys):
    """Without run.json, --scene takes dt, dimension and the bulk interaction from the scene's deck."""
    p, lx = hex_deposit(10, 6)
    dump_2d(tmp_path / "mine.dump", [(0, p, A, None), (100, p, A, None)], lx, 30 * A)
    assert main(["analyze", str(tmp_path / "mine.dump"), "--scene", "paper_stable", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["interaction"]["source"] == "scene paper_stable"
    assert doc["interaction"]["h_min_m"] == pytest.approx(2e-9)  # the scene's numerics.h_min_nm
    assert doc["dt_s"] > 0 and doc["frames"][1]["time_s"] == pytest.approx(100 * doc["dt_s"])
    assert main(["analyze", str(tmp_path / "mine.dump"), "--scene", "no_such_scene"]) == 2
    assert "--scene" in capsys.readouterr().err
