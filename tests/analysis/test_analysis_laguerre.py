"""Laguerre tessellation (epd.analysis.laguerre): cells tile the box, match a brute-force
power-distance assignment for mixed radii, and reduce to Voronoi for equal radii."""

import numpy as np
import pytest
from analysis_synthetic import rsa
from scipy.spatial import Voronoi

from epd.analysis.laguerre import power_diagram


def _pixel_cells(p, r, L, periodic, m):
    """Brute force: each pixel to the particle of least power distance |x - p|^2 - r^2."""
    d = p.shape[1]
    axes = [(np.arange(m[k]) + 0.5) / m[k] * L[k] for k in range(d)]
    g = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, d)
    own = np.empty(len(g), dtype=int)
    for s in range(0, len(g), 20000):
        gg = g[s : s + 20000]
        pw = np.zeros((len(gg), len(p)))
        for k in range(d):
            dx = gg[:, None, k] - p[None, :, k]
            if periodic[k]:
                dx -= L[k] * np.round(dx / L[k])
            pw += dx**2
        own[s : s + 20000] = np.argmin(pw - r[None, :] ** 2, axis=1)
    return np.bincount(own, minlength=len(p)) * np.prod(L) / len(g)


def test_bidisperse_cells_match_brute_force_power_assignment():
    rng = np.random.default_rng(3)
    L = np.array([20.0, 30.0])
    p, r = rsa(0.35, L[0], L[1], radii_choice=(0.6, 1.2), rng=rng)
    pd = power_diagram(p, r, [0, 0], L, [True, False])
    assert np.isclose(pd.measure.sum(), L.prod(), rtol=1e-12)  # cells tile the box (periodic x, walls in y)
    pix = _pixel_cells(p, r, L, [True, False], (1000, 1500))
    rel = np.abs(pix - pd.measure) / pd.measure
    assert np.median(rel) < 1e-3 and rel.max() < 0.01, (np.median(rel), rel.max())  # pixel size 0.02


def test_equal_radii_is_voronoi():
    rng = np.random.default_rng(5)
    L = np.array([12.0, 12.0])
    p, r = rsa(0.3, L[0], L[1], radii_choice=(0.5,), rng=rng)
    pd = power_diagram(p, r, [0, 0], L, [True, False])
    # reference: scipy Voronoi of 3 x-periodic copies plus y-mirrors, cells of the middle copy
    imgs = [p + [s * L[0], 0] for s in (-1, 0, 1)]
    base = np.concatenate(imgs)
    allp = np.concatenate([base, base * [1, -1], base * [1, -1] + [0, 2 * L[1]]])
    vor = Voronoi(allp)
    n = len(p)
    ref = np.empty(n)
    for k in range(n):
        reg = vor.regions[vor.point_region[n + k]]
        v = vor.vertices[reg]
        x, y = v[:, 0], v[:, 1]
        o = np.argsort(np.arctan2(y - y.mean(), x - x.mean()))
        x, y = x[o], y[o]
        ref[k] = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    np.testing.assert_allclose(pd.measure, ref, rtol=1e-9)


def test_3d_cells_tile_the_box_and_fcc_cells_are_exact():
    rng = np.random.default_rng(7)
    L = np.array([8.0, 10.0, 8.0])
    p = rng.random((150, 3)) * L
    r = rng.uniform(0.2, 0.4, 150)
    pd = power_diagram(p, r, [0, 0, 0], L, [True, False, True])
    assert np.isclose(np.nansum(pd.measure), L.prod(), rtol=1e-9)
    assert not np.isnan(pd.measure).any()
    # FCC, lattice constant 2: rhombic-dodecahedral cells of volume 2^3/4 = 2 with 12 equal walls
    b = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    c = np.array([[i, j, k] for i in range(3) for j in range(3) for k in range(3)], float)
    q = ((c[:, None] + b[None]).reshape(-1, 3) + 0.25) * 2.0
    pd = power_diagram(q, np.full(len(q), 0.5), [0, 0, 0], [6, 6, 6], [True, True, True])
    np.testing.assert_allclose(pd.measure, 2.0, rtol=1e-9)
    big = pd.weights > 1e-9
    assert np.all(np.bincount(pd.i[big], minlength=len(q)) == 12)


@pytest.mark.parametrize("margin", [0.5, 50.0])
def test_result_does_not_depend_on_the_initial_margin(margin):
    rng = np.random.default_rng(11)
    L = np.array([15.0, 40.0])
    p, r = rsa(0.05, L[0], L[1], radii_choice=(0.5, 0.8), rng=rng)  # dilute: large cells
    ref = power_diagram(p, r, [0, 0], L, [True, False], margin=L.max())
    pd = power_diagram(p, r, [0, 0], L, [True, False], margin=margin)
    np.testing.assert_allclose(pd.measure, ref.measure, rtol=1e-9)


def test_tiled_triangulation_gives_the_cells_of_one_triangulation():
    """A dense deposit (mixed radii) under a dilute suspension and an empty box top, in 40 tiles: the same cells
    (measures to 1e-9 relative), the same neighbour pairs with non-zero walls and the same wall sizes as one
    triangulation of every point."""
    rng = np.random.default_rng(3)
    nx, ny = 40, 30
    r_, c_ = np.divmod(np.arange(nx * ny), nx)
    dep = np.column_stack([(c_ + 0.5 * (r_ % 2) + 0.25) * 2.1, 1.0 + r_ * 2.1 * np.sqrt(3) / 2])
    dep += rng.normal(0, 0.03, dep.shape)
    lx = nx * 2.1
    top = dep[:, 1].max()
    susp = np.column_stack([rng.uniform(0, lx, 300), rng.uniform(top + 3, top + 60, 300)])
    p = np.vstack([dep, susp])
    r = np.where(rng.random(p.shape[0]) < 0.2, 0.8, 1.0)
    L = np.array([lx, top + 120.0])  # the empty top: cells reaching the fixed wall far above
    one = power_diagram(p, r, [0, 0], L, [True, False], tile_points=0)
    tiled = power_diagram(p, r, [0, 0], L, [True, False], tile_points=40)
    ok = np.isfinite(one.measure)
    assert ok.all() and np.array_equal(ok, np.isfinite(tiled.measure))
    np.testing.assert_allclose(tiled.measure, one.measure, rtol=1e-9)

    def walls(pd):
        k = pd.weights > 1e-9
        return {(int(i), int(j), *np.round(v, 6)): w for i, j, v, w in zip(pd.i[k], pd.j[k], pd.vectors[k],
                                                                          pd.weights[k])}

    a, b = walls(one), walls(tiled)
    assert set(a) == set(b)
    assert max(abs(a[key] - b[key]) for key in a) < 1e-9
