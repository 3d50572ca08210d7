"""3D packing density and Steinhardt Q6 against known values and a random close packing made by LAMMPS.

Known values (perfect lattices, 12 nearest neighbours; Steinhardt, Nelson & Ronchetti, PRB 28, 784 (1983)):
Q6 fcc 0.5745, hcp 0.4848. For directions drawn independently and uniformly, E[q6^2] = 1/N_b exactly
(the sum over m of |Y_6m|^2 is (2l+1)/4pi), so with the 12 nearest neighbours of an ideal gas (whose
directions are independent and uniform) the rms local q6 is 1/sqrt(12) = 0.2887: this is the "random ~0.3".
A jammed packing (tests/analysis/jammed_packing.py, a LAMMPS quench, phi_J ~ 0.64 as in O'Hern et al.
2003) is denser in local order (local q6 ~0.41) but has no global orientation (Q6 -> 0 as 1/sqrt(N)).
"""

import math

import freud
import numpy as np
import pytest
from analysis_synthetic import A
from jammed_packing import jammed_packing

from epd.analysis import BondOrder, Frame
from epd.analysis.deposit import Region, find_deposit, select
from epd.analysis.neighbors import neighbor_list
from epd.analysis.order import global_ql, local_order, ql_from_qlm
from epd.analysis.packing import packing_density


@pytest.fixture(scope="module")
def rcp():
    """1000 jammed spheres of diameter 1 in a periodic cube (real LAMMPS, ~10 s)."""
    return jammed_packing(1000, seed=1)


def _hcp(nx, ny, nz):
    """Ideal hcp of touching spheres of diameter 1 (c/a = sqrt(8/3)), close-packed layers normal to z."""
    a, c = 1.0, math.sqrt(8.0 / 3.0)
    pts = []
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                x0 = i * a + 0.5 * a * (j % 2) + (0.5 * a if k % 2 else 0.0)
                y0 = j * a * math.sqrt(3) / 2 + (a * math.sqrt(3) / 6 if k % 2 else 0.0)
                pts.append([x0, y0, k * c / 2])
    return np.array(pts) + 0.1, np.array([nx * a, ny * a * math.sqrt(3) / 2, nz * c / 2])


@pytest.mark.lammps
def test_lammps_jammed_packing_is_random_close_packing(rcp):
    x, L, phi_j, _ = rcp
    assert 0.63 <= phi_j <= 0.66  # O'Hern et al. 2003: monodisperse fast quench 0.639, bidisperse 0.646
    f = Frame.from_arrays(x, 0.5, [0, 0, 0], [L, L, L], periodic=[True, True, True])
    phi, _ = packing_density(f, "all")
    assert phi == pytest.approx(len(x) * math.pi / 6 / L**3, rel=1e-9)  # the Laguerre cells tile the box


@pytest.mark.lammps
def test_packing_of_a_random_close_packing_deposit_with_a_cathode_wall(rcp):
    """The jammed cube cut open in y and set on a cathode: the fixed walls (mirror images) and the periodic
    x, z (images) leave the interior packing unbiased, in a Region and in the deposit band."""
    x, L, phi_j, _ = rcp
    pos = x + [0.0, 0.5, 0.0]  # lowest centres one radius above the cathode y = 0
    f = Frame.from_arrays(pos, 0.5, [0, 0, 0], [L, L + 3.0, L], periodic=[True, False, True], cathode_y_m=0.0)
    slab = Region(y_min_m=2.0, y_max_m=L - 1.5)
    phi, mask = packing_density(f, slab)
    assert mask.sum() > 500
    # ~600 particles: the spread of a sub-volume's packing is ~0.005; the cut-open faces are 1.5 d away
    assert phi == pytest.approx(phi_j, abs=0.012)
    assert packing_density(f, slab, method="exact")[0] == pytest.approx(phi_j, abs=0.02)
    dep = find_deposit(f)
    assert dep.count == len(x)  # jammed: every particle connected to the cathode through contacts
    band = select(f, "band")
    assert band.sum() > 400
    assert packing_density(f, "band")[0] == pytest.approx(phi_j, abs=0.012)


@pytest.mark.lammps
def test_q6_of_random_close_packing_has_no_global_order(rcp):
    x, L, _, _ = rcp
    f = Frame.from_arrays(x, 0.5, [0, 0, 0], [L, L, L], periodic=[True, True, True])
    for mode in ("voronoi", "nearest"):
        q = local_order(f, mode, k=12)
        assert global_ql(q) < 0.06  # measured 0.039 (voronoi), 0.038 (12 nearest); fcc 0.5745
        local = float(np.nanmean(ql_from_qlm(q)))
        assert 0.36 < local < 0.46  # measured 0.414 / 0.408: above the ideal gas' 0.289, far below hcp 0.485


def test_q6_of_ideal_gas_neighbours_is_one_over_sqrt12():
    rng = np.random.default_rng(7)
    L, n = 30.0, 20000
    f = Frame.from_arrays(rng.uniform(0, L, (n, 3)), 0.01, [0, 0, 0], [L, L, L], periodic=[True, True, True])
    q = ql_from_qlm(local_order(f, "nearest", k=12))
    # E[q6^2] = 1/12 exactly; 20000 particles (correlated through shared neighbours): 1 % tolerance
    assert math.sqrt(np.mean(q**2)) == pytest.approx(1 / math.sqrt(12), rel=0.01)


def test_q6_of_hcp_is_0_4848():
    p, L = _hcp(6, 6, 6)
    f = Frame.from_arrays(p, 0.5, [0, 0, 0], L, periodic=[True, True, True])
    res = BondOrder([f], selection="all", neighbors="nearest", k=12).run().results
    assert res.q6[0] == pytest.approx(0.48476, abs=1e-4)
    q = ql_from_qlm(local_order(f, "nearest", k=12))
    np.testing.assert_allclose(q, 0.48476, atol=1e-4)
    # Laguerre neighbours weighted by the wall area (Mickel et al. 2013) against freud's weighted Steinhardt
    nl = neighbor_list(f, "voronoi")
    assert np.all(np.bincount(nl.i[nl.weights > 1e-9 * nl.weights.max()], minlength=f.n) == 12)
    st = freud.order.Steinhardt(l=6, weighted=True)
    nlist = freud.locality.NeighborList.from_arrays(f.n, f.n, nl.i, nl.j, nl.vectors, nl.weights)
    box = freud.box.Box(Lx=L[0], Ly=L[1], Lz=L[2])
    st.compute((box, (p - L / 2).astype(np.float32)), neighbors=nlist)
    mine = ql_from_qlm(local_order(f, "voronoi"))
    np.testing.assert_allclose(mine, st.particle_order, atol=1e-5)


def test_fcc_deposit_band_on_a_cathode_is_0_7405(tmp_path):
    """An fcc crystal resting on the cathode: the deposit band (first layer and front removed) is exact."""
    from analysis_synthetic import fcc

    p, L = fcc(5, 6, 5)
    f = Frame.from_arrays(p, A, [0, 0, 0], [L[0], L[1] + 6 * A, L[2]], periodic=[True, False, True],
                          cathode_y_m=0.0)
    assert find_deposit(f).count == len(p)
    phi, mask = packing_density(f, "band")
    assert mask.sum() > 0
    assert phi == pytest.approx(math.pi / (3 * math.sqrt(2)), abs=1e-6)
    assert BondOrder([f], neighbors="voronoi").run().results.q6[0] == pytest.approx(0.5745, abs=1e-3)


@pytest.mark.lammps
def test_polydisperse_jammed_packing_laguerre_against_exact_slab():
    """Log-normal classes (geometric sd 1.2, 4 classes, as polydisperse.yaml) jammed by LAMMPS: the Laguerre
    (radical-plane) estimate of a y-band on a cathode agrees with the exact sphere-slab volume fraction,
    and the periodic packing equals the known solid volume over the box."""
    from epd.scene import lognormal_size_classes

    dia = [2 * c["radius_nm"] / 840.0 for c in lognormal_size_classes(420.0, 1.2, 4)]
    x, L, phi_j, d = jammed_packing(800, seed=2, diameters=dia, bisections=9)
    assert np.bincount(np.searchsorted(np.sort(dia), d), minlength=4).tolist() == [200] * 4
    assert 0.63 <= phi_j <= 0.68  # polydispersity packs a little denser than 0.64
    f = Frame.from_arrays(x, d / 2, [0, 0, 0], [L, L, L], periodic=[True, True, True])
    assert packing_density(f, "all")[0] == pytest.approx(np.sum(math.pi / 6 * d**3) / L**3, rel=1e-9)
    # no overlap beyond the jamming tolerance: the radii the analysis uses are the ones LAMMPS jammed
    nl = neighbor_list(f, "nearest", k=1)
    assert np.min(nl.distances - (d + d[nl.j]) / 2) > -1e-2
    g = Frame.from_arrays(x + [0, 0.6, 0], d / 2, [0, 0, 0], [L, L + 3.0, L], periodic=[True, False, True])
    band = Region(y_min_m=2.0, y_max_m=L - 1.5)
    lag = packing_density(g, band)[0]
    assert lag == pytest.approx(packing_density(g, band, method="exact")[0], abs=0.01)
    assert lag == pytest.approx(phi_j, abs=0.015)
