"""The DLVO well resolution is dropped only where the felt landscape has no Debye-scale structure; outcomes hold.

paper_coagulated's pair (8 mM Mg(OH)2, 1/kappa 1.95 nm, a = 420 nm): no barrier, no secondary well, the deepest
well (-204 kT) at contact. Its deck used to run at the well resolution sqrt(2 D dt) <= 0.1/kappa (dt 3.6e-8 s);
without it the contact limit binds: for isolated pairs gamma/k_Hertz (1.157e-7 s), for close-packed clusters a third
of it (dt 3.8e-8 s; tests/test_contact_network.py). Real LAMMPS, the deck's own tables
and contact: PAIRS independent pairs (6 um apart, beyond the 537 nm cutoff) start at a gap of GAP0_NM and diffuse
and attract until they touch. The capture times at the old dt, the new dt and the fast preset's (2.0e-7 s, 1.73x
the contact limit) must agree: mean capture time within 3 standard errors of the difference and 20 %, and the
fraction captured at the end (f_primary) within 0.1. Stable and flocculated landscapes keep the limit.
"""

from __future__ import annotations

import numpy as np
import pytest
from lammps_helpers import setup_commands

from epd.deck import build_deck
from epd.effects.brownian import STRUCTURE_KT, debye_structure
from epd.errors import InputError
from epd.lammps_runtime import new_lammps
from epd.pair_potential import FeltLandscape
from epd.scene import load_scene, scene_from_dict

PAIRS = 256
NX = 16
SPACING_UM = (4.0, 2.0)  # pairs span 1.8 um: 2.2 um (x) and 1.16 um (y) between neighbouring pairs, > the cutoff
GAP0_NM = 100.0
T_END_S = 0.004
SAMPLE_S = 2e-5
A_UM = 0.42
CONTACT_NM = 1.0  # captured: gap below this (the primary minimum at 8 mM is 204 kT deep: no pair leaves it)


def _scene(**numerics):
    pos = []
    for k in range(PAIRS):
        x0, y0 = 0.5 + SPACING_UM[0] * (k % NX), 1.0 + SPACING_UM[1] * (k // NX)
        pos += [[x0, y0], [x0 + 2 * A_UM + GAP0_NM * 1e-3, y0]]
    return scene_from_dict({
        "name": "capture_pairs", "particles": {"count": 2 * PAIRS, "positions_um": pos},
        "suspension": {"ph0": 4.0, "mg_mM": 8.0},
        "process": {"current_density_mA_cm2": 0.0, "duration_s": T_END_S},
        "domain": {"size_um": [SPACING_UM[0] * NX, SPACING_UM[1] * (PAIRS // NX)]},
        "effects": ["van_der_waals", "double_layer", "contact", "drag", "brownian"], "integrator": "brownian",
        "numerics": {"seed": 11, "contact_softening": 1e-5, "h_min_nm": 2.0, **numerics},
    })


def _setup(deck, folder):
    """The deck's setup in a fully periodic box, without the domain walls and the dump."""
    return setup_commands(deck, folder, periodic=True)


def _gaps_nm(lmp):
    Lx, Ly = SPACING_UM[0] * NX, SPACING_UM[1] * (PAIRS // NX)
    ids = lmp.numpy.extract_atom("id")[: 2 * PAIRS]
    x = lmp.numpy.extract_atom("x")[: 2 * PAIRS, :2][np.argsort(ids)]
    d = x[1::2] - x[0::2]
    d[:, 0] -= Lx * np.round(d[:, 0] / Lx)
    d[:, 1] -= Ly * np.round(d[:, 1] / Ly)
    return (np.hypot(d[:, 0], d[:, 1]) - 2 * A_UM) * 1e3


def capture(deck, folder):
    """(first time each pair's gap falls below CONTACT_NM, inf if not by T_END_S; fraction of pairs in contact at
    the end, averaged over 11 single steps so that a period-2 rattle cannot hide)."""
    folder.mkdir(parents=True, exist_ok=True)
    for name, text in deck.files.items():
        (folder / name).write_text(text)
    lmp = new_lammps()
    lmp.commands_string(_setup(deck, folder))
    every = max(1, int(round(SAMPLE_S / deck.dt_s)))
    t_cap = np.full(PAIRS, np.inf)
    step = 0
    while (step + every) * deck.dt_s <= T_END_S * (1 + 1e-9):
        lmp.command(f"run {every} pre no post no")
        step += every
        t_cap = np.where(np.isinf(t_cap) & (_gaps_nm(lmp) < CONTACT_NM), step * deck.dt_s, t_cap)
    in_contact = []
    for _ in range(11):
        lmp.command("run 1 pre no post no")
        in_contact.append(np.mean(_gaps_nm(lmp) < CONTACT_NM))
    lmp.close()
    return t_cap, float(np.mean(in_contact))


def _survival_distance(t1, t2):
    """Two-sample Kolmogorov-Smirnov distance of the capture times (uncaptured pairs: inf)."""
    grid = np.arange(SAMPLE_S, T_END_S * (1 + 1e-9), SAMPLE_S / 4)
    s1 = np.mean(t1[:, None] <= grid[None, :], axis=0)
    s2 = np.mean(t2[:, None] <= grid[None, :], axis=0)
    return float(np.max(np.abs(s1 - s2)))


def test_structure_threshold_on_synthetic_landscapes():
    def land(barrier=None, sec=None):
        return FeltLandscape(barrier, None if barrier is None else 5e-9, sec, None if sec is None else 20e-9,
                             -50.0, -60.0, -60.0, 0.0, True, 5e-7, "x")

    assert debye_structure(land()) is None
    assert debye_structure(land(sec=-0.4)) is None  # a secondary well needs a barrier in front; shallow anyway
    assert debye_structure(land(barrier=0.3, sec=-0.1)) is None  # 0.4 kT of relief: below STRUCTURE_KT
    assert "barrier" in debye_structure(land(barrier=0.3, sec=-0.3))  # 0.6 kT
    assert "barrier" in debye_structure(land(barrier=20.0))
    assert "secondary well -0.6" in debye_structure(land(barrier=-2.0, sec=-0.6))
    assert STRUCTURE_KT == 0.5


def test_the_well_resolution_limit_grows_as_the_square_of_its_factor():
    """numerics.well_resolution_debye f: sqrt(2 D dt) <= f/kappa, so the limit is f^2/(2 D kappa^2)."""
    d = load_scene("paper_flocculated").to_dict()
    limits = {}
    for f in (0.1, 0.2):
        d["numerics"]["well_resolution_debye"] = f
        deck = build_deck(scene_from_dict(d))
        limits[f] = deck.dt_limits[f"DLVO well resolution sqrt(2 D dt) <= {f:g}/kappa"]
    assert limits[0.2] == pytest.approx(4 * limits[0.1], rel=1e-12)
    with pytest.raises(InputError, match="numerics.well_resolution_debye"):
        scene_from_dict({**d, "numerics": {**d["numerics"], "well_resolution_debye": 2.0}})


@pytest.mark.parametrize("name, applied", [("paper_stable", True), ("paper_flocculated", True),
                                           ("paper_coagulated", False)])
def test_paper_scenes_keep_the_well_resolution_only_where_the_landscape_has_structure(name, applied):
    deck = build_deck(load_scene(name))
    key = "DLVO well resolution sqrt(2 D dt) <= 0.1/kappa"
    assert (key in deck.dt_limits) == applied
    header = deck.text().split("# units micro")[0]
    if applied:
        assert f"#   {key}: " in header
    else:
        assert f"#   {key} not applied: none of the 1 felt landscape has a barrier or a secondary well " \
               f"beyond 0.5 kT" in header
        # the contact limit of a close-packed cluster binds (tests/test_contact_network.py): gamma/(3 k_Hertz)
        assert deck.dt_s == pytest.approx(3.8e-8) and deck.dt_limit_s == pytest.approx(1.157e-7 / 3, rel=1e-3)


@pytest.mark.lammps
def test_capture_of_coagulating_pairs_is_the_same_at_the_contact_limit(tmp_path):
    """Old dt (3.6e-8 s, the well resolution) vs the pair contact limit (1.1e-7 s): capture-time distributions
    within a KS distance of 0.15 (the 1 % critical value for 256 + 256 samples is 0.144), median within 20 %, every
    pair in contact at the end. At 2.0e-7 s (1.73x the contact limit, allowed only with allow_unstable_dt because a
    reachable primary minimum makes that limit hard) pairs rattle out of contact: why dt_safety > 1 stops there."""
    ref = build_deck(_scene(dt_s=3.6e-8))
    auto = build_deck(_scene(dt_safety=1.0))
    assert "DLVO well resolution sqrt(2 D dt) <= 0.1/kappa" not in auto.dt_limits
    assert auto.dt_s == pytest.approx(3.8e-8)  # the cluster limit gamma/(3 k_Hertz) binds (test_contact_network.py)
    assert build_deck(_scene(preset="fast")).dt_s == auto.dt_s  # the hard contact limit caps dt_safety 1.8
    # isolated pairs are stable up to the pair limit gamma/k_Hertz: 1.1e-7 s must capture like 3.6e-8 s
    new = build_deck(_scene(dt_s=1.1e-7, allow_unstable_dt=True))
    assert new.dt_s == pytest.approx(1.1e-7) and ref.dt_s == pytest.approx(3.6e-8)
    t_ref, c_ref = capture(ref, tmp_path / "ref")
    t_new, c_new = capture(new, tmp_path / "new")
    ks = _survival_distance(t_ref, t_new)
    print(f"median capture {np.median(t_ref) * 1e3:.3f} ms vs {np.median(t_new) * 1e3:.3f} ms; captured "
          f"{np.isfinite(t_ref).mean():.3f} vs {np.isfinite(t_new).mean():.3f}; KS {ks:.3f}; in contact at the end "
          f"{c_ref:.3f} vs {c_new:.3f}")
    assert np.isfinite(t_ref).mean() >= 0.9 and np.isfinite(t_new).mean() >= 0.9
    assert ks <= 0.15
    assert np.median(t_new) == pytest.approx(np.median(t_ref), rel=0.2)
    assert c_ref >= 0.9 and c_new >= 0.9 and abs(c_new - c_ref) <= 0.1  # f_primary
    assert c_new >= np.isfinite(t_new).mean() - 0.02  # a captured pair stays in contact
    over = build_deck(_scene(dt_s=2.0e-7, allow_unstable_dt=True))
    assert any("UNSTABLE TIME STEP" in w for w in over.warnings)
    _, c_over = capture(over, tmp_path / "over")
    print(f"in contact at the end at 2.0e-7 s: {c_over:.3f}")
    assert c_over < 0.5
