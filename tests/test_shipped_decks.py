"""The committed decks of the shipped scenes equal what the generator writes today.

Regenerate with ``.venv/bin/python -m epd.deck`` after changing a scene or the generator.
"""

import json

import pytest
from lammps_helpers import deck_from, setup_lammps

from epd.deck import shipped_files
from epd.scene import shipped_scenes


@pytest.mark.parametrize("name", shipped_scenes())
def test_shipped_deck_in_sync(repo_root, name):
    for rel, text in shipped_files(name).items():
        p = repo_root / rel
        assert p.is_file(), f"{rel} missing: run python -m epd.deck"
        if rel.endswith(".tables.json"):  # compare parameters and checksums
            assert json.loads(p.read_text()) == json.loads(text), f"{rel} out of date: run python -m epd.deck"
        else:
            assert p.read_text() == text, f"{rel} out of date: run python -m epd.deck"
    assert (repo_root / "lammps_inputs" / name / "in.lammps").is_file()


@pytest.mark.lammps
@pytest.mark.parametrize("name", shipped_scenes())
def test_shipped_deck_runs_without_a_lammps_warning(tmp_path, monkeypatch, name):
    """A newcomer's first run prints no LAMMPS warning: each shipped deck, set up in LAMMPS and run for a few
    steps (with a no-op callback), writes no WARNING line into log.lammps."""
    deck = deck_from(name)
    lmp = setup_lammps(deck, tmp_path, monkeypatch, log=tmp_path / "log.lammps")
    lmp.command("run 20")
    charges = deck.files["particles.data"].split("\nCharges\n")[1].split()
    q = lmp.numpy.extract_atom("q")[: lmp.extract_setting("nlocal")]
    assert lmp.get_natoms() == len(charges) // 2
    # the charges of the data file's Charges section are in LAMMPS (fix property/atom q)
    assert sorted(q) == pytest.approx(sorted(float(c) for c in charges[1::2]), rel=1e-9)
    lmp.close()
    log = (tmp_path / "log.lammps").read_text()
    assert "read_data" in log and not [ln for ln in log.splitlines() if ln.startswith("WARNING")], log[-3000:]
