"""Table writer: measured interpolation errors, consistency, and the LAMMPS file format."""

import numpy as np
import pytest

from epd.constants import K_B
from epd.errors import InputError
from epd.physics.dlvo import dlvo_energy, dlvo_force
from epd.tables import PairSpec, knots, table_file_text, tabulate_pairs

A = 420e-9
KT = K_B * 298


def _spec(debye_m, split=True, key="P"):
    k = 1 / debye_m
    return PairSpec(key, lambda r: dlvo_force(r - 2 * A, A, A, 0.035, 0.035, k),
                    lambda r: dlvo_energy(r - 2 * A, A, A, 0.035, 0.035, k),
                    r_inner=2 * A - 5e-9, r_cut=2 * A + 300e-9,
                    r_split=2 * A + 20e-9 if split else None, force_floor=KT / debye_m, r_kink=2 * A + 0.4e-9)


@pytest.mark.parametrize("debye_nm", [38.0, 10.0, 2.7])
@pytest.mark.parametrize("tol", [1e-2, 1e-3])
def test_tables_meet_requested_force_tolerance(debye_nm, tol):
    spec = _spec(debye_nm * 1e-9)
    (tab,), n = tabulate_pairs([spec], rel_tol=tol)
    assert tab.max_rel_force_error <= tol
    # independent check on a fine random sample, well region included (barrier, secondary minimum)
    r = np.random.default_rng(1).uniform(spec.r_inner, spec.r_cut, 200_000)
    _, f = tab.interpolate(r)
    fe = spec.force(r)
    err = np.abs(f - fe) / np.maximum(np.abs(fe), spec.force_floor)
    assert err.max() <= tol * 1.05


def test_tightening_tolerance_costs_points():
    _, n1 = tabulate_pairs([_spec(10e-9)], rel_tol=1e-2)
    _, n2 = tabulate_pairs([_spec(10e-9)], rel_tol=1e-3)
    assert all(b > a for a, b in zip(n1, n2))


def test_energy_consistent_with_force_and_zero_at_cutoff():
    spec = _spec(10e-9)
    (tab,), _ = tabulate_pairs([spec], rel_tol=1e-3)
    # work done by the tabulated force equals the tabulated energy drop (E and F are consistent)
    for r1, r2 in [(2 * A + 1e-9, 2 * A + 10e-9), (2 * A + 10e-9, 2 * A + 200e-9)]:
        r = np.linspace(r1, r2, 400_001)
        e, f = tab.interpolate(r)
        work = np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(r))
        assert work == pytest.approx(e[0] - e[-1], rel=2e-3, abs=1e-3 * KT)
    e_cut, _ = tab.interpolate(np.array([spec.r_cut * (1 - 1e-12)]))
    assert abs(e_cut[0]) < 1e-3 * KT
    # difference of energies equals the analytic one
    ea, _ = tab.interpolate(np.array([2 * A + 5e-9, 2 * A + 60e-9]))
    ref = spec.energy(np.array([2 * A + 5e-9, 2 * A + 60e-9]))
    assert (ea[1] - ea[0]) == pytest.approx(ref[1] - ref[0], rel=1e-3)


def test_shared_n_across_pairs_and_file_format():
    specs = [_spec(38e-9, key="A"), _spec(2.7e-9, key="B")]
    tabs, n = tabulate_pairs(specs, rel_tol=1e-2)
    assert [s.n for s in tabs[0].segments] == n == [s.n for s in tabs[1].segments]
    text = table_file_text(tabs, level=1, header="test")
    lines = text.splitlines()
    i = lines.index("A")
    n_far, lo, hi = lines[i + 1].split()[1], float(lines[i + 1].split()[3]), float(lines[i + 1].split()[4])
    assert lines[i + 1].split()[2] == "RSQ" and int(n_far) == n[1]
    rows = np.array([[float(x) for x in ln.split()] for ln in lines[i + 3:i + 3 + n[1]]])
    np.testing.assert_allclose(rows[:, 1], knots(lo, hi, n[1]), rtol=1e-15)
    assert hi == pytest.approx(specs[0].r_cut, rel=1e-15)


def test_kink_is_a_knot():
    spec = _spec(10e-9)
    (tab,), _ = tabulate_pairs([spec], rel_tol=1e-3)
    near = tab.segments[0]
    assert np.min(np.abs(near.r - spec.r_kink)) < 1e-12 * spec.r_kink
    assert near.r_inner <= spec.r_inner


def test_unreachable_tolerance_is_a_clear_error():
    with pytest.raises(InputError, match="numerics.table_tolerance"):
        tabulate_pairs([_spec(10e-9, split=False)], rel_tol=1e-7, n_max=2001)
    with pytest.raises(InputError, match="numerics.table_tolerance"):
        tabulate_pairs([_spec(10e-9)], rel_tol=2.0)
