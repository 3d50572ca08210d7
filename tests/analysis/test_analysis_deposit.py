"""Deposit, front, band and regions (epd.analysis.deposit)."""

import numpy as np
import pytest
from analysis_synthetic import A, dump_2d, hex_deposit

from epd.analysis import Deposit, DepositSettings, Frame, Region, find_deposit
from epd.analysis.deposit import select
from epd.errors import InputError


def test_deposit_front_and_band(tmp_path):
    p, lx = hex_deposit(20, 10)
    loose = np.array([[5 * A, 40 * A], [15 * A, 45 * A]])  # in the suspension
    dump_2d(tmp_path / "d.lammpstrj", [(0, np.vstack([p, loose]), A, None)], lx, 60 * A)
    res = Deposit(tmp_path / "d.lammpstrj", cathode="ylo").run().results  # no run.json: name the cathode
    assert res.count[0] == 200
    top = A + 9 * np.sqrt(3) * A + A
    assert res.front_mean_m[0] == pytest.approx(top, rel=1e-6)
    assert res.front_roughness_m[0] == pytest.approx(0.0, abs=1e-12)
    assert res.band_lo_m[0] == pytest.approx(2 * A) and res.band_hi_m[0] == pytest.approx(top - 2 * A, rel=1e-6)
    assert res.last_mask[:200].all() and not res.last_mask[200:].any()


def test_gaps_of_a_stable_deposit_still_connect():
    # rows with 50 nm gaps (a deposit from a stable suspension) are one deposit at the default 0.25 a
    p, lx = hex_deposit(10, 6, gap=50e-9)
    p[:, 1] += 50e-9  # and 50 nm off the cathode
    f = Frame.from_arrays(p, A, [0, 0], [lx, 40 * A])
    assert find_deposit(f).count == 60
    assert find_deposit(f, DepositSettings(gap_factor=0.05)).count == 0  # strict contact: nothing


def test_rough_front_and_periodic_connection():
    # a column of 6 touching disks at x = 0 crossing the periodic face, plus a wall row
    lx = 20 * A
    row = np.column_stack([(np.arange(10) + 0.5) * 2 * A, np.full(10, A)])
    col = np.column_stack([np.full(5, 0.0), A + 2 * A * np.arange(1, 6)])
    col[:, 0] = (col[:, 0] - 0.2 * A) % lx  # straddles x = 0 / lx
    f = Frame.from_arrays(np.vstack([row, col]), A, [0, 0], [lx, 30 * A])
    dep = find_deposit(f)
    assert dep.count == 15
    assert dep.front_max_m == pytest.approx(12 * A)
    assert dep.front_roughness_m > 2 * A  # one tall column among 10
    assert dep.band_hi_m >= dep.band_lo_m


def test_regions():
    r = Region.parse("y=1e-6:3e-6,x=:2e-6")
    assert (r.y_min_m, r.y_max_m, r.x_min_m, r.x_max_m) == (1e-6, 3e-6, None, 2e-6)
    assert not r.is_slab and Region(y_min_m=0.0).is_slab
    f = Frame.from_arrays([[1e-6, 2e-6], [3e-6, 2e-6], [1e-6, 5e-6]], A, [0, 0], [4e-6, 6e-6])
    assert select(f, r).tolist() == [True, False, False]
    with pytest.raises(InputError, match="region"):
        Region.parse("w=1:2")
    with pytest.raises(InputError, match="y_max_m"):
        Region(y_min_m=2.0, y_max_m=1.0)
    with pytest.raises(InputError, match="selection"):
        select(f, "nowhere")
