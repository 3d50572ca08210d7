"""Profiles along y (epd.analysis.profiles)."""

import numpy as np
import pytest
from analysis_synthetic import A, dump_2d, hex_deposit, rsa

from epd.analysis import DumpTrajectory, Profiles
from epd.analysis.profiles import area_fraction_profile


def test_profiles_of_a_graded_deposit(tmp_path):
    """Hexagonal below, random loose packing above: the density gradient shows in the profiles."""
    p, lx = hex_deposit(20, 8)
    top = p[:, 1].max() + A
    q, r = rsa(0.4, lx, 30 * A, rng=np.random.default_rng(1))
    q[:, 1] += top + 0.5 * A
    path = tmp_path / "d.lammpstrj"
    frames = [(0, np.vstack([p, q]), np.r_[np.full(len(p), A), r], None)] * 2
    dump_2d(path, frames, lx, top + 40 * A)
    res = Profiles(DumpTrajectory(path)).run().results
    assert res.area_fraction.shape == (2, res.y_centers_m.size)
    w = np.diff(res.y_edges_m)
    total = np.pi * A**2 * len(p) + np.sum(np.pi * r**2)
    assert np.sum(res.area_fraction[0] * w) * lx == pytest.approx(total, rel=1e-9)  # exact split of disks
    assert res.count[0].sum() == len(p) + len(q)
    yc = res.y_centers_m
    inner = (yc > 3 * A) & (yc < top - 3 * A)
    upper = (yc > top + 6 * A) & (yc < top + 24 * A)
    np.testing.assert_allclose(res.local_density[0][inner], np.pi / (2 * np.sqrt(3)), rtol=1e-5)
    assert np.all(res.order_local[0][inner] > 0.99)
    assert np.nanmean(res.local_density[0][upper]) < 0.5
    assert np.nanmean(res.order_local[0][upper]) < 0.6
    assert np.all(res.coordination[0][inner] == 6)


def test_area_fraction_profile_of_one_disk():
    from epd.analysis import Frame

    f = Frame.from_arrays([[5.0, 5.0]], 1.0, [0, 0], [10, 10])
    prof = area_fraction_profile(f, np.arange(0, 11, 1.0))
    assert prof.sum() * 10 == pytest.approx(np.pi)
    assert prof[4] == pytest.approx(prof[5]) and prof[3] == 0.0


@pytest.mark.parametrize("every,kept", [(1, [0, 1, 2, 3, 4]), (2, [0, 2, 4]), (3, [0, 3, 4])])
def test_every_kth_frame_and_the_last_are_kept(tmp_path, every, kept):
    p, lx = hex_deposit(6, 4)
    dump_2d(tmp_path / "d.lammpstrj", [(10 * k, p, A, None) for k in range(5)], lx, 20 * A)
    res = Profiles(DumpTrajectory(tmp_path / "d.lammpstrj"), every=every).run().results
    assert res.frame.tolist() == kept and res.area_fraction.shape[0] == len(kept)
    assert res.step.tolist() == [10 * k for k in kept]
