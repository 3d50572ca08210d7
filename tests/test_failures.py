"""Hard cases the driver must survive or refuse with one clear SimulationError (scene, step, cause).

Built on the hand-written deck of test_run.py; the cases that need the deck side's scenes (kappa a
= 1000, no electrolyte, the shipped field/pH scenes) run once ``epd.deck.build_deck`` exists.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from test_run import dump_frames, mini_deck

from epd.errors import SimulationError

# 60 particles in columns, linear contacts k = 2 strength = 2 nN/um: gamma/k = 3.95 us
STIFF = dict(n=60, strengths=(1.0, 1.0, 1.0), push=0.05, callback_every=None, jitter=0.05, wall_k=5.0,
             restart_every=100, dump_every=50, thermo_every=50)
LIMIT_S = 7.9 / 2.0 * 1e-6


def _run(deck, folder, **kw):
    from epd.run import run_deck

    return run_deck(deck, folder, progress=False, comm=None, **kw)


@pytest.mark.lammps
def test_stable_time_step_runs(tmp_path):
    res = _run(mini_deck(dt_us=1.0, n_steps=300, **STIFF), tmp_path / "r")
    assert np.isfinite(res.final["x"]).all() and len(res.final["id"]) == 60


@pytest.mark.lammps
@pytest.mark.parametrize("with_limit", [True, False])
def test_time_step_ten_times_over_its_limit_is_a_clear_error(tmp_path, with_limit):
    deck = mini_deck(dt_us=10 * LIMIT_S * 1e6, n_steps=1000, dt_limit_s=LIMIT_S if with_limit else None, **STIFF)
    with pytest.raises(SimulationError) as err:
        _run(deck, tmp_path / "r")
    msg = str(err.value)
    assert "\n" not in msg and "'mini'" in msg and "step " in msg
    assert "time step too large" in msg
    if with_limit:
        assert "limit 3.95e-06 s" in msg and "try 1.98e-06 s" in msg
    else:
        assert "try 3.95e-06 s" in msg
    meta = json.loads((tmp_path / "r" / "run.json").read_text())
    assert meta["status"] == "failed" and meta["failed_at_step"] > 0
    # no NaN reached the dump
    for _, rows in dump_frames(tmp_path / "r" / "dump.lammpstrj"):
        assert np.isfinite(rows).all()


@pytest.mark.lammps
def test_failure_keeps_dumps_and_the_last_restart(tmp_path):
    """Stable for 200 steps; resumed with a 40x stronger push and a soft wall: the error names the kept restart."""
    deck = mini_deck(dt_us=1.0, n_steps=1000, **STIFF)
    _run(deck, tmp_path / "r", steps=200)
    from epd.run import resume_deck

    strong = mini_deck(dt_us=1.0, n_steps=1000, **{**STIFF, "wall_k": 0.05, "push": 2.0})
    with pytest.raises(SimulationError) as err:
        resume_deck(strong, tmp_path / "r", progress=False, comm=None)
    msg = str(err.value)
    assert "rammed into the cathode" in msg
    from epd.run import restart_files

    kept = restart_files(tmp_path / "r")
    assert [s for s, _ in kept] == [100, 200] and f"restart/{kept[-1][1].name}" in msg
    assert [s for s, _ in dump_frames(tmp_path / "r" / "dump.lammpstrj")][:5] == [0, 50, 100, 150, 200]


@pytest.mark.lammps
def test_field_ramming_particles_into_the_cathode(tmp_path):
    deck = mini_deck(n=20, push=2.0, wall_k=0.05, dt_us=1.0, callback_every=None, n_steps=1000, jitter=0.05)
    with pytest.raises(SimulationError, match=r"step \d+ .*rammed into the cathode"):
        _run(deck, tmp_path / "r")


@pytest.mark.lammps
def test_overlapping_initial_particles(tmp_path):
    pos = [(5.0, 5.0, 0.0), (5.05, 5.0, 0.0), (8.0, 5.0, 0.0)]
    # soft contact: survives, the pair separates
    res = _run(mini_deck(positions=pos, n_steps=500, callback_every=None), tmp_path / "soft")
    x = res.final["x"]
    assert np.isfinite(x).all() and abs(x[1, 0] - x[0, 0]) > 0.5
    # stiff contact: a clear error naming the pair
    with pytest.raises(SimulationError, match=r"overlap in the initial configuration \(ids 1 and 2"):
        _run(mini_deck(positions=pos, strengths=(50.0, 50.0, 50.0), n_steps=500, callback_every=None),
             tmp_path / "stiff")


@pytest.mark.lammps
def test_non_finite_values_are_caught_even_when_lammps_goes_on(tmp_path):
    """A NaN charge under fix efield makes NaN forces and positions; LAMMPS itself does not stop."""

    def poison(ctx):
        if ctx.step == 50:
            ctx.q[:] = np.nan

    deck = mini_deck(n=1, positions=[(5.0, 5.0, 0.0)], n_steps=200, handlers=[poison], restart_every=100,
                     extra="fix field all efield 0.0 1.0 0.0\n")
    with pytest.raises(SimulationError, match=r"step 100 .*non-finite values: 1 positions and 1 forces"):
        _run(deck, tmp_path / "r")
    assert (tmp_path / "r" / "restart").exists()
    from epd.run import restart_files

    assert not restart_files(tmp_path / "r"), "bad state must not be saved"


@pytest.mark.lammps
def test_charge_reversal_during_a_run(tmp_path):
    """q changes sign mid-run (pH crossing the IEP): the drift reverses and the run goes on."""
    c = 0.01  # pC; with E = 1 V/um fix efield applies 0.01 nN

    def reverse(ctx):
        ctx.q[:] = c if ctx.step < 200 else -c

    deck = mini_deck(n=1, positions=[(5.0, 10.0, 0.0)], n_steps=400, handlers=[reverse], dump_every=200,
                     extra="fix field all efield 0.0 1.0 0.0\n")
    res = _run(deck, tmp_path / "r")
    step_dy = c / 7.9 * 2.0  # um per step
    frames = dump_frames(tmp_path / "r" / "dump.lammpstrj")
    y = {s: rows[0, 3] for s, rows in frames}
    # 200 steps up (one less if fix efield came before the callback fix), then as many down
    assert y[200] - y[0] == pytest.approx(200 * step_dy, abs=1.01 * step_dy)
    assert abs(res.final["x"][0, 1] - 10.0) <= 1.01 * step_dy
    assert res.final["q"][0] == -c
