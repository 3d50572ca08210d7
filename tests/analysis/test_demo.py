"""``epd demo`` (``make demo``) prints the headline numbers of a real run: the packing
density and psi6 of the deposit and the state ahead of it, and draws the deposit."""

import json
import re

import pytest

from epd.cli import main

NUM = r"([0-9]+\.[0-9]+)"


@pytest.mark.lammps  # through main(["demo"]): the collection-time marking cannot see which command runs
@pytest.mark.slow
def test_demo_prints_numeric_packing_psi6_and_state(repo_root, tmp_path, capsys):
    out = tmp_path / "demo"
    assert main(["demo", "-o", str(out), "--no-progress"]) == 0
    cap = capsys.readouterr()
    text = cap.out
    phi = re.search(rf"deposit packing density {NUM} \(area fraction of its band, (\d+) particles\)", text)
    psi = re.search(rf"deposit psi6 {NUM}", text)
    state = re.search(r"suspension ahead of the deposit: (\w+)", text)
    assert phi and psi and state, text
    final = json.loads((out / "analysis" / "analysis.json").read_text())["final"]
    # the printed numbers are the analysis' (and physical: a dense, ordered deposit of a stable suspension)
    assert float(phi.group(1)) == round(final["packing_density"], 3) and int(phi.group(2)) == final["n_band"] >= 20
    assert float(psi.group(1)) == round(final["psi6"], 3)
    assert state.group(1) == final["state"] == "stable"
    assert 0.6 < final["packing_density"] < 0.91 and final["psi6"] > 0.7
    assert re.search(r"after 1 s: \d+ of 140 particles in the deposit", text)
    # a clean first run: LAMMPS warns of nothing (and epd run says nothing of warnings)
    log = (out / "run" / "log.lammps").read_text()
    assert "read_data" in log and not [ln for ln in log.splitlines() if ln.startswith("WARNING")]
    assert "LAMMPS warning" not in cap.out + cap.err
    assert (out / "deposit.png").stat().st_size > 10_000
    # Getting started quotes the demo's headline: it must be what the demo prints (rerun and paste when it changes)
    page = (repo_root / "docs" / "getting-started.md").read_text()
    headline = [ln for ln in text.splitlines()
                if ln.startswith(("  after 1 s:", "  deposit packing density", "  deposit psi6", "  suspension ahead"))]
    assert len(headline) == 4, text
    assert "```text\n" + "\n".join(headline) + "\n```" in page, \
        "docs/getting-started.md does not quote the demo's headline:\n" + "\n".join(headline)
    # a second demo into the same folder analyses the completed run again and never overwrites it
    before = (out / "run" / "dump.lammpstrj").stat().st_mtime_ns
    assert main(["demo", "-o", str(out), "--no-progress"]) == 0
    again = capsys.readouterr().out
    assert "holds a completed run of this deck" in again and phi.group(0) in again
    assert (out / "run" / "dump.lammpstrj").stat().st_mtime_ns == before
