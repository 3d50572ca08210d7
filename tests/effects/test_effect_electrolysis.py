"""Effect electrolysis in real LAMMPS: after a run, every particle's state is what the pH model gives.

A small scene from the shipped ``default`` (20 particles) with the water-equilibrium closure at pH0 4 and
4 mA/cm^2 (20x the paper's 0.2 mA/cm^2, so the cathode surface passes the ZrO2 IEP pH 6.3 at 0.42 ms
instead of 0.17 s; the pH crossing time scales as 1/j^2): in 0.96 ms the pH next to the cathode rises to
about 9, so the particles nearest to it reverse their zeta and their drift charge during the run, the
far ones keep pH ~4. Contacts are stiffened (softening 1e-4, tables from 7 % overlap) so that particles
that coagulate near the IEP stay within the tables (the deck refuses softer contacts, see test_deck).

At every dump frame (each on a callback step, t = step x dt) the dump's type, q, d_pH, d_zeta_V and
d_kappa_per_m of each particle are compared with an independent evaluation of
epd.physics.electrochem.local_state at the particle's y, the default zeta curve, the Henry mobility and
the deck's reference field E_ref of ``fix efield``: q |E_ref| (qe2f = 1) = gamma mu(zeta, kappa, a) E(y, t).
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from lammps_helpers import deck_from

from epd import lammps_units as U
from epd.physics import electrochem, mobility
from epd.physics.zeta import ZetaCurve

DT = 2.4e-9  # s, under the deck's limit (the cluster contact limit gamma/(3 k_Hertz) = 3.2e-9 s at softening 5e-5)
EVERY = 200  # callback interval (steps)
DUMP = 200 * EVERY  # steps between frames (a callback step)
J = 4.0  # mA/cm^2
COLS = ["id", "type", "x", "y", "z", "radius", "q", "d_pH", "d_zeta_V", "d_kappa_per_m"]


def _frames(path):
    lines = path.read_text().splitlines()
    out, i = [], 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            step, n = int(lines[i + 1]), int(lines[i + 3])
            assert lines[i + 8].split()[2:] == COLS
            rows = np.array([[float(v) for v in ln.split()] for ln in lines[i + 9:i + 9 + n]])
            out.append((step, rows))
            i += 9 + n
        else:
            i += 1
    return out


@pytest.fixture(scope="module")
def iep_run(tmp_path_factory):
    from epd.run import run_deck

    deck = deck_from(
        "default", particles={"count": 20}, suspension={"ph0": 4.0, "mg_mM": 0.02, "closure": "equilibrium"},
        process={"duration_s": 10 * DUMP * DT, "current_density_mA_cm2": J},
        domain={"size_um": [20.0, 30.0], "suspension": {"y_min_um": 0.5, "fraction": 0.15}},  # as measured
        numerics={"dt_s": DT, "contact_softening": 5e-5, "table_inner_overlap": 0.11, "state_bins": 4,
                  "callback_interval": EVERY},
        outputs={"dump_interval_s": DUMP * DT, "restart_interval_s": 10 * DUMP * DT,
                 "thermo_interval_s": DUMP * DT})
    assert deck.n_steps == 10 * DUMP and deck.dump_every == DUMP and deck.callback.every == EVERY
    folder = tmp_path_factory.mktemp("iep") / "r"
    res = run_deck(deck, folder, progress=False, comm=None)
    return deck, folder, res


@pytest.mark.lammps
def test_state_equals_the_ph_model_at_each_particle(iep_run):
    deck, folder, res = iep_run
    m = deck._model
    cond = electrochem.CathodeConditions.from_lab_units(4.0, mg_mM=0.02, current_density_mA_cm2=J,
                                                        closure="equilibrium", profile="linear")
    zeta_curve = ZetaCurve.default()
    e_ref = float(re.search(r"variable drift_E_ref\s+equal\s+(\S+)", deck.text()).group(1))  # V/um, along y
    assert e_ref < 0 and "fix drift all efield 0.0 ${drift_E_ref} 0.0" in deck.text()
    a = 420e-9
    gamma = float(mobility.stokes_drag(a, 1e-3))
    frames = _frames(folder / "dump.lammpstrj")
    assert [s for s, _ in frames] == list(range(0, 10 * DUMP + 1, DUMP))
    worst = dict(pH=0.0, zeta=0.0, kappa=0.0, q=0.0, force=0.0)
    for step, rows in frames:
        assert rows.shape == (20, len(COLS)) and np.isfinite(rows).all()
        t = step * DT
        y = rows[:, 3] * 1e-6
        st = electrochem.local_state(cond, y, t)
        ph = np.asarray(st.pH)
        zeta = np.asarray(zeta_curve(ph))
        kappa = np.asarray(st.kappa_per_m)
        mu = mobility.electrophoretic_mobility(zeta, kappa, a, 1e-3, 78.0)
        f_drift = gamma * mu * np.asarray(st.field_V_m)  # N, toward the cathode for mu > 0
        q_model = U.force_to_lammps(f_drift) / abs(e_ref)
        worst["pH"] = max(worst["pH"], float(np.max(np.abs(rows[:, 7] - ph))))
        worst["zeta"] = max(worst["zeta"], float(np.max(np.abs(rows[:, 8] - zeta))))
        worst["kappa"] = max(worst["kappa"], float(np.max(np.abs(rows[:, 9] / kappa - 1))))
        worst["q"] = max(worst["q"], float(np.max(np.abs(rows[:, 6] - q_model) / np.abs(q_model).max())))
        # the force fix efield applies, q E_ref (qe2f = 1 in units micro), is the local drift force
        f_lammps = U.efield_force_from_lammps(rows[:, 6], e_ref)
        worst["force"] = max(worst["force"], float(np.max(np.abs(-f_lammps - f_drift) / np.abs(f_drift).max())))
        # type = the state bin of the local pH (one size class)
        b = np.clip(np.searchsorted(m.bin_edges, ph, side="right") - 1, 0, len(m.bins) - 1)
        edge = np.min(np.abs(ph[:, None] - m.bin_edges[None, :]), axis=1) < 1e-9
        np.testing.assert_array_equal(rows[~edge, 1], b[~edge] + 1)
    print(f"worst |dpH| {worst['pH']:.2e}, |dzeta| {worst['zeta']:.2e} V, kappa rel {worst['kappa']:.2e}, "
          f"q rel {worst['q']:.2e}, drift force rel {worst['force']:.2e}")
    assert worst["pH"] < 1e-7
    assert worst["zeta"] < 1e-9  # V
    assert worst["kappa"] < 1e-8
    assert worst["q"] < 1e-7 and worst["force"] < 1e-7


@pytest.mark.lammps
def test_ph_crossing_the_iep_reverses_the_charge_near_the_cathode(iep_run):
    deck, folder, res = iep_run
    meta = json.loads((folder / "run.json").read_text())
    assert meta["status"] == "completed" and res.natoms == 20 and len(res.final["id"]) == 20
    assert np.isfinite(res.final["x"]).all() and np.isfinite(res.final["q"]).all()
    frames = _frames(folder / "dump.lammpstrj")
    first, last = frames[0][1], frames[-1][1]
    assert (first[:, 6] > 0).all() and (first[:, 8] > 0).all()  # t = 0: bulk pH 4, zeta +35 mV
    iep = ZetaCurve.default().iep_pH
    rev = last[:, 7] > iep
    assert rev.sum() >= 3 and (~rev).sum() >= 3, "some particles pass the IEP, others not"
    # charge reversal: past the IEP zeta < 0 and the drift charge has the other sign
    assert (last[rev, 8] < 0).all() and (last[rev, 6] < 0).all()
    assert (last[~rev, 8] > 0).all() and (last[~rev, 6] > 0).all()
    # the reversed ones are the particles nearest to the cathode
    assert last[rev, 3].max() < last[~rev, 3].min()
    assert np.all([len(r) == 20 for _, r in frames])
