"""State bins merged where the felt potentials agree (epd.deck.state_bins): what the merge allows, what the
callback uses, and (real LAMMPS) that a merged run applies the unmerged potentials to the stated tolerance."""

import numpy as np
import pytest
from lammps_helpers import deck_from, scene_dict, setup_lammps

from epd import lammps_units as U

COAG = scene_dict("paper_coagulated")


def _coag(**numerics):
    return deck_from("paper_coagulated", numerics={**COAG["numerics"], **numerics})


def _felt_kT(model, ti, tj, h):
    return model.felt_pair(ti, tj).energy(h) / model.medium.kT


def test_coagulated_bins_merge_within_the_tolerance():
    merged, equal = _coag()._model, _coag(state_merge_tolerance_kT=0.0)._model
    tol = merged.data["numerics"]["state_merge_tolerance_kT"]
    assert len(equal.bins) == 8 and len(merged.bins) == 1  # pH 4.000-4.009: one bin is enough at 1 kT
    rep = merged.bin_merge
    assert rep.requested == 8 and rep.used == 1 and rep.groups == (tuple(range(8)),)
    assert 0.0 < rep.max_felt_difference_kT <= tol
    # independently, on a denser grid than the merge used, with the merged cutoff (what the merged deck applies):
    # every original pair of bins vs the merged pair; 2 % of the tolerance for the grid and the cutoff change
    h = np.concatenate([np.linspace(0, merged.medium.h_min_m, 50), np.geomspace(merged.medium.h_min_m,
                                                                                 merged.pair_cut.h_used_m, 4000)])
    v_m = _felt_kT(merged, 1, 1, h)
    worst = max(float(np.max(np.abs(v_m - _felt_kT(equal, i, j, h))))
                for i in range(1, 9) for j in range(i, 9))
    assert worst <= 1.02 * tol, worst
    assert worst == pytest.approx(rep.max_felt_difference_kT, rel=0.02)
    # the merged bin spans the whole range, its state is the centre's
    b = merged.bins[0]
    assert (b.ph_lo, b.ph_hi) == (equal.bins[0].ph_lo, equal.bins[-1].ph_hi)
    assert b.ph == pytest.approx(0.5 * (b.ph_lo + b.ph_hi), abs=1e-12)
    assert merged.table_report["n_tables"] == 1 and equal.table_report["n_tables"] == 36
    assert merged.table_report["bytes"] < equal.table_report["bytes"] / 20
    assert merged.table_report["state_bins"]["used"] == 1


def test_no_merge_keeps_the_bins_and_the_tables_exactly():
    """paper_stable: neighbouring bins differ by ~15 kT, so nothing merges and the deck is the unmerged one."""
    d, d0 = deck_from("paper_stable"), deck_from("paper_stable", numerics={
        **scene_dict("paper_stable")["numerics"], "state_merge_tolerance_kT": 0.0})
    assert d._model.bin_merge.used == 8 and d._model.bins == d0._model.bins
    assert {k: v for k, v in d.files.items() if k.endswith(".table")} == \
        {k: v for k, v in d0.files.items() if k.endswith(".table")}


def test_partial_merge_groups_are_contiguous_and_the_callback_types_by_them():
    deck = _coag(state_merge_tolerance_kT=0.3)
    m, equal = deck._model, _coag(state_merge_tolerance_kT=0.0)._model
    groups = m.bin_merge.groups
    assert 1 < len(groups) < 8 and [i for g in groups for i in g] == list(range(8))
    assert m.bin_merge.max_felt_difference_kT <= 0.3
    for b, g in zip(m.bins, groups, strict=True):
        assert (b.ph_lo, b.ph_hi) == (equal.bins[g[0]].ph_lo, equal.bins[g[-1]].ph_hi)
    # the callback's map: edges are the merged ones; a particle's type is the merged bin of its pH
    handler = deck.callback.handlers[0]
    np.testing.assert_array_equal(handler.edges, m.bin_edges)
    assert len(handler.edges) == len(m.bins) + 1
    group_of = {i: n for n, g in enumerate(groups) for i in g}
    y = np.linspace(0.0, 20e-6, 400)
    seen = set()
    for t in (0.001, 0.01, 0.1, 0.3, 1.0, 2.0):
        typ, _, ph, _, _ = handler.state(y, t, np.full(y.size, m.classes[0].radius_m))
        k_equal = np.clip(np.searchsorted(equal.bin_edges, ph, side="right") - 1, 0, 7)
        np.testing.assert_array_equal(typ, [m.type_id(group_of[int(k)], 1) for k in k_equal])
        seen |= set(typ.tolist())
    assert len(seen) > 1  # the heights and times span more than one merged bin


def test_flat_ph_range_uses_one_bin():
    """No current: the pH cannot change, one state bin whatever numerics.state_bins says."""
    deck = _coag(state_bins=16)
    assert len(deck._model.bins) == 1  # here already by merging
    # without current there is no field to drift in (a given drift field would be ignored with electrolysis)
    effects = [e for e in COAG["effects"] if e != "drift"]
    flat = deck_from("paper_coagulated", process={**COAG["process"], "current_density_mA_cm2": 0.0}, effects=effects,
                     numerics={**COAG["numerics"], "state_bins": 16, "state_merge_tolerance_kT": 0.0})
    assert len(flat._model.bins) == 1 and flat.table_report["n_tables"] == 1


def test_header_and_report_say_what_was_merged():
    text = _coag().text()
    assert "8 equal bins merged into 1" in text and "numerics.state_merge_tolerance_kT = 1 kT" in text


@pytest.mark.lammps
def test_lammps_merged_forces_match_the_unmerged_ones(tmp_path, monkeypatch):
    """Two particles in LAMMPS, every pair of the 8 equal bins vs the merged bin: the applied energy differs by at
    most the tolerance (1 kT) and the force by at most 1 % of the largest |F| on the probed gaps."""
    kw = dict(effects=["van_der_waals", "double_layer", "drag", "electrolysis"], suspension=COAG["suspension"],
              process=COAG["process"], particles={**scene_dict("two_particles")["particles"], "radius_nm": 420.0})
    dm = deck_from("two_particles", numerics={**COAG["numerics"], "h_min_nm": 2.0}, **kw)
    de = deck_from("two_particles", numerics={**COAG["numerics"], "h_min_nm": 2.0, "state_merge_tolerance_kT": 0.0},
                   **kw)
    mm, me = dm._model, de._model
    assert len(me.bins) == 8 and len(mm.bins) == 1
    kT = mm.medium.kT
    a = mm.classes[0].radius_m
    h = np.concatenate([[0.5e-9, 2e-9], np.geomspace(2.5e-9, 0.9 * mm.pair_cut.h_used_m, 25)])

    def measure(deck, folder, type_pairs):
        folder.mkdir()
        lmp = setup_lammps(deck, folder, monkeypatch)
        out = {}
        for t1, t2 in type_pairs:
            lmp.command(f"set atom 1 type {t1}")
            lmp.command(f"set atom 2 type {t2}")
            e, f = [], []
            for hh in h:
                lmp.command("set atom 1 x 10.0 y 10.0")
                lmp.command(f"set atom 2 x {10.0 + (2 * a + hh) * 1e6:.12f} y 10.0")
                lmp.command("run 0 post no")
                tag = lmp.numpy.extract_atom("id")
                i2 = int(np.nonzero(tag == 2)[0][0])
                f.append(float(U.force_from_lammps(lmp.numpy.extract_atom("f")[i2, 0])))
                e.append(float(U.energy_from_lammps(lmp.get_thermo("pe"))))
            out[(t1, t2)] = (np.array(e), np.array(f))
        lmp.close()
        return out

    pairs = [(i, j) for i in range(1, 9) for j in range(i, 9)]
    unmerged = measure(de, tmp_path / "equal", pairs)
    merged = measure(dm, tmp_path / "merged", [(1, 1)])[(1, 1)]
    f_scale = max(float(np.max(np.abs(f))) for _, f in unmerged.values())
    de_kT = max(float(np.max(np.abs(merged[0] - e))) for e, _ in unmerged.values()) / kT
    df = max(float(np.max(np.abs(merged[1] - f))) for _, f in unmerged.values()) / f_scale
    assert 0.0 < de_kT <= mm.data["numerics"]["state_merge_tolerance_kT"] * 1.02, de_kT
    assert df <= 0.01, df
