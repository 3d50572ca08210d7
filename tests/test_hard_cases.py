"""Hard cases on real scenes (shipped ``default``, 20 particles, keys overridden through scene_from_dict).

Each either runs without NaN or lost particles, or is refused at deck build, or stops with the one-line
SimulationError (scene, step, likely cause) keeping the dumps and the last restart written before it.
pH crossing the IEP during a run (charge reversal) is tests/effects/test_effect_electrolysis.py.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from lammps_helpers import deck_from
from test_run import dump_frames

from epd.errors import InputError, SimulationError
from epd.run import restart_files, run_deck


def _small(duration_s, frames=5, **changes):
    out = {"dump_interval_s": duration_s / frames, "restart_interval_s": duration_s / frames,
           "thermo_interval_s": duration_s / frames}
    changes.setdefault("domain", {"size_um": [20.0, 30.0]})  # the default scene's earlier box and current,
    return deck_from("default", particles={"count": 20},  # for which the limits below were measured
                     process={"current_density_mA_cm2": 0.2, **changes.pop("process", {}), "duration_s": duration_s},
                     outputs=out, **changes)


def _assert_clean(folder, res, n=20):
    meta = json.loads((folder / "run.json").read_text())
    assert meta["status"] == "completed" and res.natoms == n and len(res.final["id"]) == n
    assert np.isfinite(res.final["x"]).all() and np.isfinite(res.final["q"]).all()
    for _, rows in dump_frames(folder / "dump.lammpstrj"):
        assert len(rows) == n and np.isfinite(rows).all()
    return meta


def test_time_step_ten_times_over_its_limit_is_refused_with_the_limit_and_a_step():
    limit = _small(0.01).dt_limit_s  # overdamped contact gamma/k_Hertz, 5.46e-7 s
    with pytest.raises(InputError) as err:
        _small(0.01, numerics={"dt_s": 10 * limit})
    msg = str(err.value)
    # the unbonded contact binds, and an explicit dt_s takes at most 1.4x it (SOFT_CONTACT_SAFETY_MAX)
    assert "\n" not in msg and msg.startswith("numerics.dt_s:") and f"<= {1.4 * limit:.3g} s (1.4 x the limit" in msg
    assert "gamma/k_Hertz" in msg and "try dt_s: 2.7e-07" in msg


@pytest.mark.lammps
def test_time_step_forced_ten_times_over_its_limit_stops_with_the_clear_error(tmp_path):
    """numerics.allow_unstable_dt: the deck warns (header, run.json); the run stops once contacts form."""
    limit = _small(0.01).dt_limit_s
    deck = _small(0.5, frames=10, numerics={"dt_s": 10 * limit, "allow_unstable_dt": True, "preset": "fast"})
    assert deck.warnings and "UNSTABLE TIME STEP" in deck.warnings[0] and "# WARNING: UNSTABLE" in deck.text()
    with pytest.raises(SimulationError) as err:
        run_deck(deck, tmp_path / "r", progress=False, comm=None)
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith("scene 'default', step ")
    assert f"time step too large for the stiffest interaction: limit {limit:.3g} s" in msg
    assert f"dt = {10 * limit:.3g} s (numerics.dt_s {10 * limit:g}, allow_unstable_dt (preset fast)) = 10 x" in msg
    meta = json.loads((tmp_path / "r" / "run.json").read_text())
    assert meta["status"] == "failed" and "UNSTABLE TIME STEP" in meta["warnings"][0]
    failed = meta["failed_at_step"]
    kept = restart_files(tmp_path / "r")
    assert kept and kept[-1][0] < failed and f"restart/{kept[-1][1].name}" in msg
    frames = dump_frames(tmp_path / "r" / "dump.lammpstrj")
    assert len(frames) >= 2 and all(np.isfinite(rows).all() and len(rows) == 20 for _, rows in frames)


def test_overlapping_initial_particles_are_refused():
    pos = [[1.0 + 1.5 * (i % 10), 2.0 + 1.5 * (i // 10)] for i in range(20)]
    pos[7] = [pos[6][0] + 0.5, pos[6][1]]  # centre distance 0.5 um < 2a = 0.84 um
    with pytest.raises(InputError) as err:
        deck_from("default", particles={"count": 20, "positions_um": pos})
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith("particles.positions_um[7]") and "overlap" in msg
    assert "to particle 6 is 0.5 um, must be >= 0.84 um" in msg


@pytest.mark.lammps
def test_kappa_a_1000(tmp_path):
    """175 mM Mg(OH)2: 1/kappa = 0.42 nm, no barrier; the deck asks for a contact that holds the vdW
    attraction, then tables and dt stay sane (reported) and the run is clean."""
    with pytest.raises(InputError, match=r"numerics.contact_softening: 1e-05 .*>= 0.0005"):
        _small(2e-4, suspension={"mg_mM": 175.0})
    deck = _small(2e-4, suspension={"mg_mM": 175.0}, numerics={"contact_softening": 5e-4})
    ka = deck._model.bulk_kappa * 420e-9
    rep = deck.table_report
    print(f"kappa a = {ka:.0f}: dt = {deck.dt_s:.2g} s, tables {rep['n_tables']} x N = {rep['points']}, "
          f"{rep['bytes'] / 1e6:.2f} MB, worst force error {rep['max_rel_force_error']:.2e}")
    assert 950 < ka < 1050
    assert max(rep["points"]) < 5000 and rep["bytes"] < 5e6 and rep["max_rel_force_error"] <= 1e-3
    assert 2e-10 < deck.dt_s < 1e-9  # the cluster contact limit gamma/(3k), a third of the 1.7e-9 s pair limit
    res = run_deck(deck, tmp_path / "r", progress=False, comm=None)
    _assert_clean(tmp_path / "r", res)


@pytest.mark.lammps
def test_no_electrolyte_at_all(tmp_path):
    """Pure water (pH0 7, no Mg): 1/kappa = 770 nm; the 1 um table cap truncates the EDL (omitted work > 0.05 kT):
    warned (deck header, Deck.warnings, run.json) with the energy lost and the cutoff that removes it."""
    deck = _small(2e-4, suspension={"mg_mM": 0.0, "ph0": 7.0, "closure": "equilibrium"},
                  numerics={"contact_softening": 6e-4})
    m = deck._model
    assert m.bulk_kappa * 420e-9 < 1
    assert deck.warnings and deck.warnings[0].startswith("PAIR TABLES TRUNCATED: numerics.max_cutoff_nm = 1000 nm")
    assert "# WARNING: PAIR TABLES TRUNCATED" in deck.text() and "max_cutoff_nm >= " in deck.warnings[0]
    assert deck.table_report["omitted_kT"] > 1.0
    res = run_deck(deck, tmp_path / "r", progress=False, comm=None)
    meta = _assert_clean(tmp_path / "r", res)
    assert meta["warnings"] == list(deck.warnings)
    # the cap is kept, not raised: 7 um tables at 1e-3 need more than 20000 points (a user's call)
    with pytest.raises(InputError, match="needs more than 20000 table points"):
        _small(2e-5, suspension={"mg_mM": 0.0, "ph0": 7.0, "closure": "equilibrium"},
               numerics={"contact_softening": 6e-4, "max_cutoff_nm": 7000.0})


@pytest.mark.lammps
def test_field_strong_enough_to_ram_particles_into_the_cathode(tmp_path):
    """100x the paper's current (20 mA/cm^2, 3e4 V/m, drift ~0.8 mm/s): dt follows the push; all deposit."""
    deck = _small(0.01, process={"current_density_mA_cm2": 20.0})
    res = run_deck(deck, tmp_path / "r", progress=False, comm=None)
    _assert_clean(tmp_path / "r", res)
    y = res.final["x"][:, 1]
    assert y.min() < 0.45 and y.min() > 0.42 * (1 - 0.02)  # on the cathode, not through it
