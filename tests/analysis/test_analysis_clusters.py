"""Clusters and fractal dimension (epd.analysis.clusters)."""

import numpy as np
import pytest
from analysis_synthetic import A, dla, dump_2d, write_run_json

from epd.analysis import BondClassifier, Clusters, DumpTrajectory, Frame, Interaction
from epd.analysis.clusters import fractal_dimension_ensemble, gyration, unwrap
from epd.errors import InputError

COAG = dict(zeta_V=0.035, kappa_per_m=1 / 2.7e-9, source="test")


@pytest.fixture(scope="module")
def dla_dump(tmp_path_factory):
    """A 1000-particle off-lattice DLA cluster straddling the periodic x boundary."""
    folder = tmp_path_factory.mktemp("dla")
    p = dla(1000, seed=0)
    span = p.max(axis=0) - p.min(axis=0)
    lx, ly = span[0] + 20 * A, span[1] + 20 * A
    p = p - p.min(axis=0) + [0.6 * lx, 10 * A]  # the right part wraps to the left
    p[:, 0] %= lx
    write_run_json(folder, debye_length_m=2.7e-9)
    return dump_2d(folder / "dump.lammpstrj", [(0, p, A, None)], lx, ly), p


def test_dla_fractal_dimension(dla_dump):
    path, p = dla_dump
    res = Clusters(DumpTrajectory(path)).run().results
    assert res.largest[0] == 1000 and res.n_clusters[0] == 1  # one cluster despite the wrap
    assert abs(res.fractal_dimension[0] - 1.71) < 0.1, res.fractal_dimension[0]
    assert res.n_primary_bonds[0] >= 999 and res.n_secondary_bonds[0] == 0
    assert np.isnan(res.fractal_dimension_ensemble[0])  # one cluster: no ensemble fit
    assert res.size_distribution == {1000: 1}


def test_unwrap_across_the_periodic_face():
    # a straight chain of 10 touching disks crossing x = 0
    x = (np.arange(10) - 4.5) * 2 * A
    p = np.column_stack([x % (30 * A), np.full(10, 20 * A)])
    f = Frame.from_arrays(p, A, [0, 0], [30 * A, 40 * A], interaction=Interaction(**COAG))
    b = BondClassifier().classify(f)
    labels = np.zeros(10, int)
    u = unwrap(f, labels, b.i, b.j)
    com, rg = gyration(u, labels, 1)
    assert rg[0] == pytest.approx(2 * A * np.sqrt((100 - 1) / 12), rel=1e-9)  # chain of 10, spacing 2a
    res = Clusters([f]).run().results
    assert res.largest_rg_m[0] == pytest.approx(rg[0])


def _disk_cluster(n_rings, centre):
    pts = [centre]
    for r in range(1, n_rings + 1):
        for k in range(6 * r):  # hexagonal shells of touching disks
            side, t = divmod(k, r)
            a0, a1 = side * np.pi / 3, (side + 1) * np.pi / 3
            v0 = r * 2 * A * np.array([np.cos(a0), np.sin(a0)])
            v1 = r * 2 * A * np.array([np.cos(a1), np.sin(a1)])
            pts.append(centre + v0 + (v1 - v0) * t / r)
    return np.array(pts)


def test_ensemble_dimension_of_compact_and_linear_clusters():
    cl = [_disk_cluster(k, np.array([30 * A * (k + 1), 40 * A])) for k in (2, 3, 4, 6, 8)]
    f = Frame.from_arrays(np.vstack(cl), A, [0, 0], [300 * A, 80 * A], interaction=Interaction(**COAG))
    res = Clusters([f]).run().results
    assert res.n_clusters[0] == 5
    assert abs(res.fractal_dimension_ensemble[0] - 2.0) < 0.1, res.fractal_dimension_ensemble[0]
    chains = [np.column_stack([30 * A + 2 * A * np.arange(n), np.full(n, (10 + 6 * k) * A)])
              for k, n in enumerate((10, 16, 25, 40, 60))]
    f = Frame.from_arrays(np.vstack(chains), A, [0, 0], [200 * A, 50 * A], periodic=[False, False],
                          interaction=Interaction(**COAG))
    res = Clusters([f]).run().results
    assert abs(res.fractal_dimension_ensemble[0] - 1.0) < 0.05
    assert np.isnan(fractal_dimension_ensemble([10, 12, 11, 13, 10], [1.0, 1.1, 1.0, 1.2, 1.0]))  # < 4x range


def test_bond_types_select_the_graph():
    # two particles at the secondary-minimum gap (1/kappa = 10 nm): one cluster with secondary bonds
    f = Frame.from_arrays([[10 * A, 20 * A], [12 * A + 60e-9, 20 * A]], A, [0, 0], [40 * A, 40 * A],
                          interaction=Interaction(zeta_V=0.035, kappa_per_m=1e8, source="test"))
    assert Clusters([f]).run().results.largest[0] == 2
    assert Clusters([f], bond_types=("primary",)).run().results.largest[0] == 1
    with pytest.raises(InputError, match="bond_types"):
        Clusters([f], bond_types=("tertiary",))
