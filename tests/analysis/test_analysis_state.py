"""Suspension state and coagulation time (epd.analysis.state) on synthetic dumps of the three
states of the paper (Fig. 3): a hexagonal deposit with, ahead of it,
(a) a dilute repulsive suspension (1/kappa = 38 nm) -> stable;
(b) flocs of particles at the secondary-minimum gap 60 nm (1/kappa = 10 nm) -> flocculated;
(c) DLA clusters in contact (1/kappa = 2.7 nm) -> coagulated."""

import numpy as np
import pytest
from analysis_synthetic import A, dla, dump_2d, hex_deposit, write_run_json

from epd.analysis import CoagulationTime, DepositAnalysis, DumpTrajectory, StateCriteria, SuspensionState
from epd.analysis.state import coagulation_time, resolve_state
from epd.errors import InputError

LX, LY = 40 * A * 1.0, 120 * A


def _deposit():
    p, lx = hex_deposit(20, 8)
    assert abs(lx - LX) < 1e-12
    return p


def _dilute(rng, n=60, y0=30 * A, y1=110 * A, min_gap=3 * A):
    pts = []
    while len(pts) < n:
        q = np.array([rng.uniform(0, LX), rng.uniform(y0, y1)])
        ok = True
        for r in pts:
            d = q - r
            d[0] -= LX * round(d[0] / LX)
            if np.hypot(*d) < 2 * A + min_gap:
                ok = False
                break
        if ok:
            pts.append(q)
    return np.array(pts)


def _floc(centre, gap):
    """A 7-particle hexagonal floc: neighbours at surface gap ``gap``."""
    d = 2 * A + gap
    ang = np.arange(6) * np.pi / 3
    return np.vstack([centre, centre + d * np.column_stack([np.cos(ang), np.sin(ang)])])


def _write(tmp_path, name, zone, debye, frames=None):
    folder = tmp_path / name
    folder.mkdir()
    write_run_json(folder, dt_s=1e-5, debye_length_m=debye)
    dep = _deposit()
    frames = frames or [(0, np.vstack([dep, zone]), A, None)]
    return dump_2d(folder / "dump.lammpstrj", frames, LX, LY)


def test_stable(tmp_path):
    path = _write(tmp_path, "stable", _dilute(np.random.default_rng(1)), 38e-9)
    a = DepositAnalysis(path).run()
    fin = a.final
    assert fin["state"] == "stable", fin
    assert fin["deposit_count"] == 160 and fin["n_zone"] == 60 and fin["f_bound"] == 0.0
    assert fin["regime_dlvo"] == "stable"
    assert abs(fin["packing_density"] - 0.9069) < 0.002 and fin["psi6"] > 0.99
    assert a.t_c_s is None
    # the synthetic deposit is in contact (primary bonds), but a determined zone state is never replaced
    assert fin["deposit_state"] == "coagulated" and fin["state_resolved"] == "stable" and fin["state_source"] == "zone"


def test_flocculated(tmp_path):
    centres = [(6 * A + 14 * A * i, 40 * A + 16 * A * j) for i in range(3) for j in range(4)]
    zone = np.vstack([_floc(np.array(c), 60e-9) for c in centres])
    path = _write(tmp_path, "floc", zone, 10e-9)
    fin = DepositAnalysis(path).run().final
    assert fin["state"] == "flocculated", fin
    assert fin["f_secondary"] == 1.0 and fin["f_primary"] == 0.0
    assert fin["regime_dlvo"] == "flocculated"
    assert fin["n_clusters"] >= 12  # 12 flocs (+ the deposit)


def test_coagulated(tmp_path):
    clusters = [dla(40, seed=s) + [20 * A, 45 * A + 30 * A * s] for s in range(3)]
    zone = np.vstack(clusters)
    zone[:, 0] %= LX
    path = _write(tmp_path, "coag", zone, 2.7e-9)
    fin = DepositAnalysis(path).run().final
    assert fin["state"] == "coagulated", fin
    assert fin["f_primary"] == 1.0 and fin["regime_dlvo"] == "coagulated"
    assert fin["largest_cluster"] == 160  # the deposit; the 3 DLA clusters of 40 are separate
    assert fin["n_clusters"] == 4


def test_coagulation_time_is_interpolated(tmp_path):
    """20 pairs ahead of the deposit; frame k has 4k of them in contact: f_primary = 0, .2, .4, .6, .8."""
    rng = np.random.default_rng(3)
    centres = _dilute(rng, n=20, min_gap=8 * A)
    dep = _deposit()
    frames = []
    for k in range(5):
        zone = []
        for m, c in enumerate(centres):
            gap = 0.0 if m < 4 * k else 1.5 * A
            zone += [c, c + [2 * A + gap, 0.0]]
        frames.append((1000 * k, np.vstack([dep, np.array(zone) % [LX, np.inf]]), A, None))
    path = _write(tmp_path, "tc", None, 2.7e-9, frames=frames)
    tr = DumpTrajectory(path)
    st = SuspensionState(tr).run().results
    np.testing.assert_allclose(st.f_primary, [0, 0.2, 0.4, 0.6, 0.8])
    assert list(st.state) == ["stable", "stable", "stable", "coagulated", "coagulated"]  # no secondary bonds
    # threshold 0.5 is crossed halfway between t = 0.02 s and 0.03 s (dt 1e-5 s, 1000 steps/frame)
    assert st.t_c_s == pytest.approx(0.025, rel=1e-9) and st.t_c_frame == 3 and st.t_c_step == pytest.approx(2500)
    ct = CoagulationTime(tr, threshold=0.3).run().results
    assert ct.t_c_s == pytest.approx(0.015, rel=1e-9)
    allp = CoagulationTime(tr, threshold=0.9, population="all").run().results
    assert allp.fraction_primary[0] == pytest.approx(160 / 200)  # the touching deposit counts here
    a = DepositAnalysis(tr).run()
    assert a.t_c_s == pytest.approx(0.025) and [f["state"] for f in a.rows][-1] == "coagulated"


def test_criteria():
    c = StateCriteria()
    assert c.classify(0.6, 0.6, 10) == "coagulated"
    assert c.classify(0.1, 0.35, 10) == "flocculated"  # (f_primary, f_secondary, n_zone)
    assert c.classify(0.4, 0.1, 10) == "stable"
    assert c.classify(1.0, 1.0, 3) == "undetermined"
    with pytest.raises(InputError, match="coagulated_fraction"):
        StateCriteria(coagulated_fraction=1.5)
    assert coagulation_time([0, 1, 2], [0.1, 0.2, 0.3], 0.5) == (None, None)
    assert coagulation_time([0, 1, 2], [0.7, 0.8, 0.9], 0.5) == (0.0, 0)


@pytest.mark.parametrize("debye, gap, state, f_primary, f_secondary", [
    (38e-9, 60e-9, "stable", 0.0, 0.0),  # gaps outside every well: the pairs repelled each other
    (10e-9, 60e-9, "flocculated", 0.0, 1.0),  # the secondary-minimum gap, as the flocs above
    (2.7e-9, 0.0, "coagulated", 1.0, 0.0),  # primary contacts
])
def test_state_of_a_deposit_with_nothing_ahead(tmp_path, debye, gap, state, f_primary, f_secondary):
    """Every particle deposited: the zone is empty (undetermined); the deposit's bonds give its state."""
    p, lx = hex_deposit(20, 8, gap=gap)
    folder = tmp_path / state
    folder.mkdir()
    write_run_json(folder, dt_s=1e-5, debye_length_m=debye)
    path = dump_2d(folder / "dump.lammpstrj", [(0, p, A, None)], lx, LY)
    fin = DepositAnalysis(path).run().final
    assert fin["deposit_count"] == 160 and fin["n_zone"] == 0
    assert fin["state"] == "undetermined" and fin["f_primary"] is None  # unchanged: the zone's state
    assert fin["deposit_state"] == state, fin
    assert fin["deposit_f_primary"] == f_primary and fin["deposit_f_secondary"] == f_secondary
    assert fin["state_resolved"] == state and fin["state_source"] == "deposit"


def test_resolve_state():
    assert resolve_state("flocculated", "coagulated") == ("flocculated", "zone")
    assert resolve_state("unknown", "unknown") == ("unknown", "zone")
    assert resolve_state("undetermined", "stable") == ("stable", "deposit")
    assert resolve_state("undetermined", "undetermined") == ("undetermined", None)
