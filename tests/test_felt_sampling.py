"""Real LAMMPS samples the DLVO energy, not a truncated one: pairs in a periodic box, flocculated regime.

The issue's case: a = 420 nm, zeta 35 mV (the default curve at pH 4), 1/kappa = 10 nm, effects van_der_waals,
double_layer, drag, brownian. The deck's own tables drive 8 independent pairs (``neigh_modify exclude`` between
pairs) in a 2D periodic box; -ln of the gap histogram (divided by the 2D Jacobian r) is the free energy W(h) of
the pair, which must be the analytic DLVO energy (epd.physics.dlvo, untruncated) over h = 20-200 nm to 0.15 kT,
the secondary well's depth to 0.1 kT. With the former 100 nm tables the well came out 2.3 kT too shallow.

A histogram fixes W only up to a constant; it is fitted over 20-200 nm (the far region, where V ~ 0, is reached in
~1 s excursions, too few in this budget to pin the constant to 0.1 kT). The depth is checked as the well bottom
against the 200 nm end of the range, which a truncated potential gets wrong too. 6 M steps, ~40 s on one core.
Measured here: worst |W - V| 0.05 kT, well -3.79 kT sampled vs -3.81 kT analytic.
"""

import numpy as np
import pytest
from lammps_helpers import setup_commands
from scipy.optimize import brentq

from epd.constants import K_B
from epd.deck import build_deck
from epd.lammps_runtime import new_lammps
from epd.physics import dlvo, electrochem
from epd.scene import scene_from_dict

pytestmark = pytest.mark.lammps

L_UM = 4.4  # box side: minimum-image distances up to L/2 = 2.2 um = contact + 1.36 um
PAIRS = 8
STEPS = 6_000_000
EVERY = 100


def _mg_for_debye(debye_m):
    def f(mg):
        c = electrochem.CathodeConditions.from_lab_units(4.0, mg_mM=mg, current_density_mA_cm2=0.0)
        return 1.0 / float(electrochem.local_state(c, 0.0, 0.0).kappa_per_m) - debye_m
    return brentq(f, 0.01, 10.0, xtol=1e-8)


def _scene():
    pos = []
    for k in range(PAIRS):  # two columns of pairs, 1.1 um apart in y
        x0, y0 = 0.55 + 2.2 * (k % 2), 0.55 * (k // 2) * 2 + 0.55
        pos += [[x0, y0], [x0 + 1.0, y0]]
    return scene_from_dict({
        "name": "felt_sampling", "particles": {"count": 2 * PAIRS, "positions_um": pos},
        "suspension": {"ph0": 4.0, "mg_mM": _mg_for_debye(10e-9)},
        "process": {"current_density_mA_cm2": 0.0, "duration_s": 1.0},
        "domain": {"size_um": [L_UM, L_UM]},
        "effects": ["van_der_waals", "double_layer", "drag", "brownian"], "integrator": "brownian",
        "numerics": {"seed": 7, "table_tolerance": 1e-3},
    })


def _setup(deck, folder):
    """The deck's setup in a fully periodic box, without the domain walls and the dump, pairs kept independent."""
    out = [setup_commands(deck, folder, periodic=True)]
    out += [f"group p{k} id {2 * k + 1} {2 * k + 2}" for k in range(PAIRS)]
    out += [f"neigh_modify exclude group p{k} p{j}" for k in range(PAIRS) for j in range(k + 1, PAIRS)]
    return "\n".join(out)


def test_pair_free_energy_is_the_analytic_dlvo_energy(tmp_path):
    deck = build_deck(_scene())
    m = deck._model
    b = m.bins[0]
    assert 1e9 / b.kappa_per_m == pytest.approx(10.0, rel=1e-4) and b.zeta_V == pytest.approx(0.035, abs=2e-4)
    for name, text in deck.files.items():
        (tmp_path / name).write_text(text)
    lmp = new_lammps()
    lmp.commands_string(_setup(deck, tmp_path))
    a = m.classes[0].radius_m * 1e6
    gaps = []
    for _ in range(STEPS // EVERY):
        lmp.command(f"run {EVERY} pre no post no")
        x = lmp.numpy.extract_atom("x")[: 2 * PAIRS, :2]
        ids = lmp.numpy.extract_atom("id")[: 2 * PAIRS]
        x = x[np.argsort(ids)]
        d = x[1::2] - x[0::2]
        d -= L_UM * np.round(d / L_UM)
        gaps.append(np.hypot(d[:, 0], d[:, 1]) - 2 * a)
    lmp.close()
    h_nm = np.concatenate(gaps) * 1e3
    kT = K_B * m.data["suspension"]["temperature_K"]
    edges = np.arange(10.0, 1351.0, 10.0)
    counts, _ = np.histogram(h_nm, edges)
    centre = 0.5 * (edges[1:] + edges[:-1])
    r = centre + 2 * a * 1e3
    with np.errstate(divide="ignore"):
        w = -np.log(counts / r)

    def v_bin(lo, hi):  # the analytic energy averaged over a bin as the histogram averages it
        hh = np.linspace(lo, hi, 41) * 1e-9
        v = dlvo.dlvo_energy(hh, a * 1e-6, a * 1e-6, b.zeta_V, b.zeta_V, b.kappa_per_m,
                             m.data["particles"]["hamaker_J"], m.data["suspension"]["eps_r"], m.medium.h_min_m) / kT
        rr = hh + 2 * a * 1e-6
        return -np.log(np.mean(rr * np.exp(-v)) / np.mean(rr))

    v = np.array([v_bin(lo, hi) for lo, hi in zip(edges[:-1], edges[1:], strict=True)])
    # every bin of 20-200 nm that the pairs visit (>= 400 samples: statistical error of -ln(count) <~ 0.05 kT);
    # the barrier side of the well (V > ~4 kT above the well bottom near 30 nm) is visited too rarely
    sel = (centre >= 20) & (centre <= 200) & (counts >= 400)
    assert np.count_nonzero(sel) >= 14 and centre[sel].min() <= 45  # the well and both of its sides

    def misfit(model):
        """W fitted to ``model`` by its one free constant (a histogram gives W up to a constant): |W - model|."""
        ww = w[sel] - np.mean(w[sel] - model[sel])
        return ww, np.abs(ww - model[sel])

    ws, err = misfit(v)
    for c, n, ww, vv in zip(centre[sel], counts[sel], ws, v[sel], strict=True):
        print(f"{c:6.0f} nm {n:8d} W {ww:7.3f} V {vv:7.3f}")
    k = int(np.argmax(err))
    assert err[k] <= 0.15, (centre[sel][k], ws[k], v[sel][k])
    # the secondary well's depth: its bottom against the 200 nm end of the range, and its bottom on the fitted W
    j = int(np.argmin(v[sel]))
    assert ws[j] - ws[-1] == pytest.approx(v[sel][j] - v[sel][-1], abs=0.1)
    assert ws.min() == pytest.approx(v[sel].min(), abs=0.1) and v[sel].min() < -3.5
    # the test tells: the energy of 100 nm tables (the former fixed cutoff) misfits the sample by far more
    cut = np.where(centre < 100, v - v_bin(99.999, 100.0), 0.0)
    assert np.max(misfit(cut)[1]) > 0.5
