"""Packing density (epd.analysis.packing) on synthetic LAMMPS dumps."""

import numpy as np
import pytest
from analysis_synthetic import A, dump_2d, fcc, hex_deposit, rsa, square_deposit

from epd.analysis import BondOrder, DumpTrajectory, PackingDensity, Region
from epd.analysis.dump import write_dump
from epd.analysis.neighbors import local_density
from epd.analysis.packing import measure_below, slab_fraction
from epd.errors import InputError

HEX = np.pi / (2 * np.sqrt(3))  # 0.9069
SQUARE = np.pi / 4  # 0.7854


def test_hexagonal_deposit(tmp_path):
    p, lx = hex_deposit(20, 14)
    dump_2d(tmp_path / "d.lammpstrj", [(0, p, A, None)], lx, 40 * A)
    tr = DumpTrajectory(tmp_path / "d.lammpstrj", cathode="ylo")  # no run.json: name the cathode
    phi = PackingDensity(tr).run().results
    assert abs(phi.packing_density[0] - 0.9069) < 0.002
    assert abs(phi.packing_density[0] - HEX) < 1e-5  # exact up to float32 positions
    assert phi.n_selected[0] == 20 * 12  # band: the wall row and the top row excluded (rows 1..12 of 0..13)
    assert BondOrder(tr).run().results.psi6[0] > 0.99


def test_square_deposit(tmp_path):
    p, lx = square_deposit(20, 12)
    dump_2d(tmp_path / "d.lammpstrj", [(0, p, A, None)], lx, 40 * A)
    tr = DumpTrajectory(tmp_path / "d.lammpstrj", cathode="ylo")  # no run.json: name the cathode
    phi = PackingDensity(tr).run().results.packing_density[0]
    assert abs(phi - 0.785) < 0.002 and abs(phi - SQUARE) < 1e-5
    assert BondOrder(tr).run().results.psi6[0] < 0.05


def test_rsa_region(tmp_path):
    """RSA at area fraction 0.5, analysed as a region (not as a deposit)."""
    lx = ly = 60 * A
    p, r = rsa(0.5, lx, ly, rng=np.random.default_rng(2))
    true = np.sum(np.pi * r**2) / (lx * ly)
    dump_2d(tmp_path / "d.lammpstrj", [(0, p, r, None)], lx, ly)
    tr = DumpTrajectory(tmp_path / "d.lammpstrj", cathode="ylo")  # no run.json: name the cathode
    whole = PackingDensity(tr, selection="all").run().results.packing_density[0]
    assert abs(whole / true - 1) < 0.01 and abs(whole - 0.5) < 0.01
    region = Region(y_min_m=5 * A, y_max_m=ly - 5 * A)
    vor = PackingDensity(tr, selection=region).run().results.packing_density[0]
    exact = PackingDensity(tr, selection=region, method="exact").run().results.packing_density[0]
    assert abs(vor / exact - 1) < 0.01, (vor, exact)  # Voronoi estimate vs the region's true fraction
    psi = BondOrder(tr, selection=region).run().results
    assert psi.psi6[0] < 0.1
    assert 0.3 < psi.order_local_mean[0] < 0.6  # mean |psi6_j| of a random packing is not small


def test_mixed_radii_deposit(tmp_path):
    """Bidisperse random packing: Laguerre cells tile the box, so phi(all) is exact."""
    lx, ly = 50 * A, 40 * A
    p, r = rsa(0.45, lx, ly, radii_choice=(A, 0.5 * A), rng=np.random.default_rng(4))
    dump_2d(tmp_path / "d.lammpstrj", [(0, p, r, None)], lx, ly)
    tr = DumpTrajectory(tmp_path / "d.lammpstrj", cathode="ylo")  # no run.json: name the cathode
    f = tr.read(0)
    assert np.ptp(f.radii_m) > 0.4 * A  # the radius column was read
    true = np.sum(np.pi * r**2) / (lx * ly)
    assert abs(PackingDensity(tr, selection="all").run().results.packing_density[0] / true - 1) < 1e-6
    loc = local_density(f)
    assert np.all((loc > 0) & (loc < 1))  # radical walls never cut a (non-overlapping) particle


def test_mixed_radii_hexagonal_layers(tmp_path):
    """Rows of big and small touching disks: Laguerre cells follow the radical lines exactly."""
    a1, a2 = A, 0.5 * A
    # square-ish arrangement: rows alternate radius; x spacing = 2 a1 in every row
    rows, y = [], a1
    for k in range(10):
        a = a1 if k % 2 == 0 else a2
        rows += [((c + 0.5) * 2 * a1, y, a) for c in range(16)]
        y += a + (a2 if k % 2 == 0 else a1)
    arr = np.array(rows)
    lx, ly = 32 * a1, y + 10 * a1
    dump_2d(tmp_path / "d.lammpstrj", [(0, arr[:, :2], arr[:, 2], None)], lx, ly)
    f = DumpTrajectory(tmp_path / "d.lammpstrj").read(0)
    loc = local_density(f)
    # interior rows: the cell of a particle spans x 2 a1 and y from radical line to radical line;
    # the radical line between touching disks is their tangent line: cell height = 2 a
    big = (f.radii_m > 0.7 * A) & (f.positions_m[:, 1] > 2 * a1) & (f.positions_m[:, 1] < 13 * a1)
    small = (f.radii_m < 0.7 * A) & (f.positions_m[:, 1] > 2 * a1) & (f.positions_m[:, 1] < 13 * a1)
    np.testing.assert_allclose(loc[big], np.pi * a1**2 / (2 * a1 * 2 * a1), rtol=1e-5)
    np.testing.assert_allclose(loc[small], np.pi * a2**2 / (2 * a1 * 2 * a2), rtol=1e-5)


def test_fcc_3d_volume_fraction(tmp_path):
    p, L = fcc(4, 4, 4)
    write_dump(tmp_path / "d.lammpstrj", [(0, p, A, None)], [0, 0, 0], [L[0], L[1] + 6 * A, L[2]])
    tr = DumpTrajectory(tmp_path / "d.lammpstrj", cathode="ylo")  # no run.json: name the cathode
    assert tr.dimension == 3
    phi = PackingDensity(tr, selection=Region(y_min_m=1.5 * A, y_max_m=L[1] - 2 * A)).run().results
    assert abs(phi.packing_density[0] - np.pi / (3 * np.sqrt(2))) < 1e-4  # 0.7405


def test_exact_slab_helpers():
    a = 1.0
    assert measure_below(a, a, 2) == pytest.approx(np.pi)
    assert measure_below(0.0, a, 2) == pytest.approx(np.pi / 2)
    assert measure_below(-a, a, 2) == pytest.approx(0.0)
    assert measure_below(a, a, 3) == pytest.approx(4 * np.pi / 3)
    assert measure_below(0.0, a, 3) == pytest.approx(2 * np.pi / 3)
    from epd.analysis import Frame

    f = Frame.from_arrays([[5.0, 5.0]], 1.0, [0, 0], [10, 10])
    assert slab_fraction(f, 0.0, 10.0) == pytest.approx(np.pi / 100)
    assert slab_fraction(f, 5.0, 6.0) == pytest.approx((np.pi / 2) / (10 * 1.0))  # upper half disk in a 10 x 1 band


def test_bad_method_is_an_input_error(tmp_path):
    p, lx = hex_deposit(4, 4)
    dump_2d(tmp_path / "d.lammpstrj", [(0, p, A, None)], lx, 20 * A)
    with pytest.raises(InputError, match="method"):
        PackingDensity(DumpTrajectory(tmp_path / "d.lammpstrj"), method="pixels")
    with pytest.raises(InputError, match="exact"):
        PackingDensity(DumpTrajectory(tmp_path / "d.lammpstrj"), selection=Region(x_max_m=1e-6),
                       method="exact").run()
