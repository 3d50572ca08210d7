"""The potential the particles feel: table cutoff from the physics, felt landscapes of every shipped scene.

The analytic reference is epd.physics.dlvo (Eqs. 4-7, force held below h_min) evaluated directly, not through the
effects' terms; "felt" is the force LAMMPS applies (the tables, emulated to the bit by epd.tables) integrated
inward from the table cutoff.
"""

import numpy as np
import pytest

from epd.constants import K_B, ZRO2_HAMAKER
from epd.deck import build_deck
from epd.effects import make_effect
from epd.pair_potential import (
    Medium,
    ParticleState,
    cutoff_gap,
    felt_landscape,
    omitted_work_at,
    pair_potential,
    sum_pair_terms,
)
from epd.physics import dlvo
from epd.scene import load_scene, shipped_scenes

KT = K_B * 298.0
A = 420e-9
EFFECTS = [make_effect("van_der_waals"), make_effect("double_layer")]


def _floc(h_cut=None, h_min=0.4e-9):
    """The issue's flocculated pair: a = 420 nm, zeta 35 mV, 1/kappa = 10 nm."""
    s = ParticleState(A, 0.035, 1e8)
    return pair_potential(EFFECTS, s, s, Medium(ZRO2_HAMAKER, 78.5, 298.0, h_min), h_cut)


def test_cutoff_rule_bounds_the_omitted_work_and_keeps_the_secondary_well():
    s = ParticleState(A, 0.035, 1e8)
    med = Medium(ZRO2_HAMAKER, 78.5, 298.0, 0.4e-9)
    c = cutoff_gap([sum_pair_terms(EFFECTS, s, s, med)], 0.4e-9, 0.05 * KT, 1e-6)
    assert not c.capped and c.h_used_m == c.h_wanted_m
    # the rule: |V_vdW| + |V_EDL| (each monotone, so their omitted work) at the cutoff is the tolerance
    v = abs(dlvo.vdw_energy(c.h_used_m, A, A, ZRO2_HAMAKER)) + abs(dlvo.edl_energy(c.h_used_m, A, A, .035, .035, 1e8))
    assert 0.045 * KT < v <= 0.05 * KT
    assert 0.045 * KT < omitted_work_at(sum_pair_terms(EFFECTS, s, s, med), 0.4e-9, c.h_used_m) <= 0.05 * KT
    assert 500e-9 < c.h_used_m < 560e-9  # the vdW tail of 420 nm spheres, far beyond 10/kappa
    ideal = felt_landscape(_floc(None), KT)
    felt = felt_landscape(_floc(c.h_used_m), KT)
    old = felt_landscape(_floc(100e-9), KT)  # the former fixed 100 nm table end
    assert ideal.secondary_minimum_kT == pytest.approx(-3.92, abs=0.02)
    assert felt.secondary_minimum_kT == pytest.approx(ideal.secondary_minimum_kT, abs=0.05)
    assert felt.secondary_minimum_h_m == pytest.approx(ideal.secondary_minimum_h_m, rel=0.02)
    assert old.secondary_minimum_kT == pytest.approx(-1.66, abs=0.02)  # what 100 nm tables made the pair feel
    # capped: the energy lost is reported
    capped = cutoff_gap([sum_pair_terms(EFFECTS, s, s, med)], 0.4e-9, 0.05 * KT, 100e-9)
    lost = abs(dlvo.vdw_energy(100e-9, A, A, ZRO2_HAMAKER)) + dlvo.edl_energy(100e-9, A, A, .035, .035, 1e8)
    assert capped.capped and capped.omitted_J == pytest.approx(lost, rel=1e-3)  # 2.28 kT vdW + 0.02 kT EDL


def test_felt_energy_is_the_applied_force_integrated_from_the_cutoff():
    pot = _floc(500e-9)
    h = np.unique(np.concatenate([np.linspace(0.0, 0.4e-9, 101), np.geomspace(0.4e-9, 600e-9, 200001)]))
    f = pot.force(h)
    e_int = np.concatenate([np.cumsum((0.5 * (f[1:] + f[:-1]) * np.diff(h))[::-1])[::-1], [0.0]])  # int_h^inf F
    assert np.max(np.abs(e_int - pot.energy(h))) / KT < 0.01
    assert np.all(pot.energy(h[h >= 500e-9]) == 0.0) and np.all(pot.force(h[h >= 500e-9]) == 0.0)


def test_landscape_says_when_the_deepest_well_is_not_at_contact():
    # the second case: 1/kappa 2.94 nm, h_min 2 nm: a 33.6 kT well at 10.3 nm, contact behind a climb
    s = ParticleState(A, 0.035, 1 / 2.94e-9)
    med = Medium(ZRO2_HAMAKER, 78.5, 298.0, 2e-9)
    land = felt_landscape(pair_potential(EFFECTS, s, s, med, None), KT)
    assert land.secondary_minimum_kT == pytest.approx(-33.6, abs=0.2)
    assert -20.0 < land.energy_at_h_min_kT < -15.0  # uphill from the 10 nm well
    # contact (h = 0) continues the held attractive force: the deepest well is there, 37 kT uphill from 10 nm
    assert land.deepest_at_contact and 3.0 < land.barrier_kT < 5.0
    # zeta 45 mV: the held force at h_min is repulsive, contact is no well, the deepest well is at ~10 nm
    s2 = ParticleState(A, 0.045, 1 / 2.94e-9)
    land2 = felt_landscape(pair_potential(EFFECTS, s2, s2, med, None), KT)
    assert not land2.deepest_at_contact and land2.deepest_well_h_m > 5e-9
    assert "NOT at contact" in land2.summary()


def _integrated_table_energy(table, r_cut):
    """Energy (LAMMPS units) of a tabulated pair: its interpolated force integrated inward from r_cut."""
    pts = []
    for seg in table.segments:
        rk = seg.r
        q = np.sqrt(rk[:-1, None] ** 2 + (rk[1:, None] ** 2 - rk[:-1, None] ** 2) * np.linspace(0, 1, 5)[None, :])
        pts.append(q.ravel())
    r = np.unique(np.concatenate(pts + [[r_cut]]))
    r = r[(r >= table.segments[0].r_inner) & (r <= r_cut)]
    f = table.interpolate(r)[1]
    w = 0.5 * (f[1:] + f[:-1]) * np.diff(r)
    return r, np.concatenate([np.cumsum(w[::-1])[::-1], [0.0]])


@pytest.mark.parametrize("name", shipped_scenes())
def test_shipped_scene_felt_landscape_matches_analytic(name):
    """Felt (LAMMPS tables, force integrated from the cutoff) vs analytic DLVO: 0.1 kT wherever |V| > 0.1 kT."""
    deck = build_deck(load_scene(name))
    m = deck._model
    if not m.tables:  # a scene without pair effects: nothing is felt, no table, no cutoff
        assert not m.pair_effects and m.pair_cutoff is None and "felt_landscapes" not in deck.table_report
        return
    assert not deck.warnings  # shipped scenes need no truncation warning
    d = m.data
    H = d["particles"]["hamaker_J"] if any(e.name == "van_der_waals" for e in m.pair_effects) else 0.0
    edl = any(e.name == "double_layer" for e in m.pair_effects)
    kT = K_B * d["suspension"]["temperature_K"]
    S = len(m.classes)
    worst_kT = []
    for k_pair, (table, (ti, tj, _kw, r_cut, _rs)) in enumerate(zip(m.tables, m.table_pairs, strict=True)):
        (bi, ci), (bj, cj) = divmod(ti - 1, S), divmod(tj - 1, S)
        a1, a2 = m.classes[ci].radius_m, m.classes[cj].radius_m
        r_um, e_lmp = _integrated_table_energy(table, r_cut)
        h = r_um * 1e-6 - a1 - a2
        sel = h >= 0
        felt = e_lmp[sel] * 1e-15 / kT  # LAMMPS micro energy unit: 1e-15 J
        v = dlvo.dlvo_energy(h[sel], a1, a2, m.bins[bi].zeta_V * edl, m.bins[bj].zeta_V * edl,
                             0.5 * (m.bins[bi].kappa_per_m + m.bins[bj].kappa_per_m), H, d["suspension"]["eps_r"],
                             d["numerics"]["h_min_nm"] * 1e-9) / kT
        big = np.abs(v) > 0.1
        assert big.any()
        # 0.1 kT, or the table's own accuracy where the energy is hundreds of kT (a relative force tolerance
        # integrated over the well): the cutoff is not the limit there
        allowed = np.maximum(0.1, d["numerics"]["table_tolerance"] * np.abs(v[big]))
        err = np.abs(felt[big] - v[big])
        k = int(np.argmax(err / allowed))
        assert err[k] <= allowed[k], (f"{name} types {ti}-{tj}: felt vs analytic differ by {err[k]:.3f} kT at "
                                      f"h = {h[sel][big][k] * 1e9:.3g} nm (V = {v[big][k]:.4g} kT)")
        worst_kT.append(float(np.max(np.where(np.abs(v[big]) < 100, err, 0.0))))
        # the deck's reported landscape is the felt one (barrier and secondary well to 0.1 kT of the analytic)
        rep = deck.table_report["felt_landscapes"][k_pair]
        assert rep["types"] == [ti, tj]
        ana = dlvo.dlvo_landscape(a1, a2, m.bins[bi].zeta_V * edl, m.bins[bj].zeta_V * edl,
                                  0.5 * (m.bins[bi].kappa_per_m + m.bins[bj].kappa_per_m), H,
                                  d["suspension"]["eps_r"], d["suspension"]["temperature_K"],
                                  d["numerics"]["h_min_nm"] * 1e-9)
        for key in ("barrier_kT", "secondary_minimum_kT"):
            if ana.to_dict()[key] is not None and abs(ana.to_dict()[key]) > 0.1:
                assert rep[key] == pytest.approx(ana.to_dict()[key], abs=0.1), (name, ti, tj, key)
        assert rep["energy_at_h_min_kT"] == pytest.approx(ana.energy_at_h_min_kT, abs=0.1)
    assert max(worst_kT) <= 0.1  # wherever 0.1 < |V| < 100 kT: 0.1 kT, the figure


def test_felt_landscape_with_h_min_beyond_the_barrier_peak_is_flocculated_and_matches_the_analytic_one():
    """h_min = 4 nm past the barrier peak (3.69 nm at 1/kappa 7.5 nm): the held force is repulsive to contact.
    The felt landscape (uncut) puts the barrier at contact and keeps the secondary well, as epd.physics.dlvo."""
    s = ParticleState(A, 0.035, 1 / 7.5e-9)
    land = felt_landscape(pair_potential(EFFECTS, s, s, Medium(ZRO2_HAMAKER, 78.5, 298.0, 4e-9), None), KT)
    ref = dlvo.dlvo_landscape(A, A, 0.035, 0.035, 1 / 7.5e-9, eps_r=78.5, h_min=4e-9)
    assert land.regime == ref.regime == "flocculated"
    assert land.barrier_h_m == 0.0 and land.barrier_kT == pytest.approx(ref.barrier_kT, rel=1e-6)
    assert land.effective_barrier and not land.deepest_at_contact
    assert land.secondary_minimum_h_m == pytest.approx(ref.secondary_minimum_h_m, rel=1e-6)
    assert land.deepest_well_kT == pytest.approx(ref.secondary_minimum_kT, rel=1e-6)
