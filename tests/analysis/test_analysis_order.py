"""Bond-orientational order (epd.analysis.order) against freud (test-only dependency).

freud works in float32 and recomputes bond vectors from the positions, so the comparison uses
positions that float32 holds exactly (multiples of 2^-10, radius 0.5 box units): the neighbour
vectors are then the same to float32 rounding. The remaining difference is freud's single
precision (about 1e-6 per particle at worst, 1e-8 for the global psi6).
"""

import freud
import numpy as np
import pytest
from analysis_synthetic import A, dump_2d, hex_deposit, rsa

from epd.analysis import BondOrder, DumpTrajectory, Frame
from epd.analysis.neighbors import neighbor_list
from epd.analysis.order import global_psi, local_order, ql_from_qlm


def _dyadic_rsa(seed, fraction=0.45, L=32.0, radii=(0.5,)):
    p, r = rsa(fraction, L, L, radii_choice=radii, rng=np.random.default_rng(seed))
    return np.round(p * 1024) / 1024, r, L


def _freud_nlist(nl, n):
    vec = np.column_stack([nl.vectors, np.zeros(nl.i.size)]) if nl.vectors.shape[1] == 2 else nl.vectors
    return freud.locality.NeighborList.from_arrays(n, n, nl.i, nl.j, vec, nl.weights)


@pytest.mark.parametrize("mode,weighted", [("voronoi", True), ("voronoi-unweighted", False), ("cutoff", False),
                                           ("nearest", False)])
def test_psi6_equals_freud_hexatic(mode, weighted):
    p, r, L = _dyadic_rsa(1, radii=(0.5, 0.35))
    f = Frame.from_arrays(p, r, [0, 0], [L, L])
    nl = neighbor_list(f, mode, k=6, cutoff_factor=1.3)
    box = freud.box.Box(Lx=L, Ly=4 * L, is2D=True)  # y fixed: a tall box never wraps y
    pts = np.column_stack([p - L / 2, np.zeros(len(p))]).astype(np.float32)
    assert np.array_equal(pts[:, :2].astype(float) + L / 2, p)  # exact in float32
    hx = freud.order.Hexatic(k=6, weighted=weighted)
    hx.compute((box, pts), neighbors=_freud_nlist(nl, len(p)))
    mine = local_order(f, mode, k=6, cutoff_factor=1.3)
    ok = np.isfinite(mine)
    assert ok.sum() > 0.9 * len(p)
    diff = np.abs(mine[ok] - hx.particle_order[ok])
    # freud evaluates exp(i k atan2f(dy, dx)) in float32: k theta reaches 6 pi, whose float32 ulp is
    # 1.9e-6, so a single bond carries up to ~1e-6 of freud's own rounding. Per particle: mean
    # difference < 3e-7 and none above 3e-6; the global psi6 to 1e-6 (in fact ~1e-8).
    assert diff.mean() < 3e-7 and diff.max() < 3e-6, (diff.mean(), diff.max())
    g = np.abs(np.mean(hx.particle_order[ok]))
    assert abs(global_psi(mine) - g) < 1e-6


def test_voronoi_neighbours_of_hexagonal_lattice_are_six(tmp_path):
    p, lx = hex_deposit(10, 8)
    dump_2d(tmp_path / "d.lammpstrj", [(0, p, A, None)], lx, 30 * A)
    f = DumpTrajectory(tmp_path / "d.lammpstrj").read(0)
    nl = neighbor_list(f, "voronoi")
    inner = (f.positions_m[:, 1] > 2 * A) & (f.positions_m[:, 1] < 10 * A)
    assert np.all(nl.counts[inner] == 6)
    np.testing.assert_allclose(np.abs(local_order(f))[inner], 1.0, atol=1e-6)
    res = BondOrder(tmp_path / "d.lammpstrj", selection="all").run().results
    assert res.coordination_mean[0] > 4.5  # touching contacts (wall row and top row have fewer)


def _fcc(n, noise, seed):
    b = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    c = np.array([[i, j, k] for i in range(n) for j in range(n) for k in range(n)], float)
    q = ((c[:, None] + b[None]).reshape(-1, 3) + 0.25) * 2.0  # lattice constant 2, nn distance sqrt 2
    q += np.random.default_rng(seed).normal(0, noise, q.shape)
    return np.round(q * 1024) / 1024, 2.0 * n


@pytest.mark.parametrize("mode,weighted", [("cutoff", False), ("voronoi", True)])
def test_q6_equals_freud_steinhardt(mode, weighted):
    q, L = _fcc(4, 0.05, 3)
    f = Frame.from_arrays(q, np.sqrt(2) / 2, [0, 0, 0], [L, L, L], periodic=[True, True, True])
    nl = neighbor_list(f, mode, cutoff_factor=1.2)
    st = freud.order.Steinhardt(l=6, weighted=weighted)
    st.compute((freud.box.Box.cube(L), (q - L / 2).astype(np.float32)), neighbors=_freud_nlist(nl, len(q)))
    mine = ql_from_qlm(local_order(f, mode, cutoff_factor=1.2))
    np.testing.assert_allclose(mine, st.particle_order, atol=1e-5)
    res = BondOrder([f], selection="all", neighbors=mode, cutoff_factor=1.2).run().results
    assert abs(res.q6[0] - st.order) < 1e-5


def test_q6_of_perfect_fcc():
    q, L = _fcc(3, 0.0, 0)
    f = Frame.from_arrays(q, np.sqrt(2) / 2, [0, 0, 0], [L, L, L], periodic=[True, True, True])
    res = BondOrder([f], selection="all", neighbors="cutoff", cutoff_factor=1.1).run().results
    assert abs(res.q6[0] - 0.5745) < 1e-3
    res = BondOrder([f], selection="all", neighbors="voronoi").run().results  # 12 equal walls
    assert abs(res.q6[0] - 0.5745) < 1e-3


def test_particle_without_neighbours_is_nan():
    f = Frame.from_arrays([[1.0, 5.0], [9.0, 5.0]], 0.5, [0, 0], [20, 10])
    psi = local_order(f, "cutoff", cutoff_factor=1.5)
    assert np.isnan(psi).all() and np.isnan(global_psi(psi))
