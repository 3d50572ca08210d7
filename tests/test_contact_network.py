"""The contact time-step limit of clusters in the primary minimum: 2 gamma / lambda_max of the lattice, not gamma/k.

Overdamped Euler x_{n+1} = x_n - dt/gamma K x_n is stable for dt < 2 gamma / lambda_max(K). A pair's relative
coordinate has lambda = 2k (bound gamma/k), a close-packed cluster with every contact loaded alike has 6k in 2D
(triangular lattice, M point) and 8k in 3D (fcc, X point). In a coagulating suspension the contacts carry the DLVO
attraction held at h_min, the largest load, so the cluster bound gamma/(3k) binds. Checked here against the
numerical spectrum of periodic lattices, and in real LAMMPS: a close-packed patch at 8 mM Mg(OH)2 (no barrier) stays
bonded at the deck's dt and blows up at the pair limit gamma/k, which the deck used before.
"""

from __future__ import annotations

import numpy as np
import pytest
from lammps_helpers import setup_commands

from epd.deck import build_deck
from epd.lammps_runtime import new_lammps
from epd.physics.contact import LATTICE_STIFFNESS_EIGENVALUE, overdamped_lattice_dt_limit
from epd.scene import scene_from_dict

A_UM = 0.42


def _lattice_lambda_max(vectors, basis_neighbours, n=12):
    """Largest eigenvalue (units of k) of the central-spring stiffness matrix of an n^d periodic Bravais lattice."""
    d = len(vectors)
    cells = np.array(np.meshgrid(*[np.arange(n)] * d, indexing="ij")).reshape(d, -1).T
    index = {tuple(c): i for i, c in enumerate(cells)}
    N = len(cells)
    K = np.zeros((N * d, N * d))
    for i, c in enumerate(cells):
        for nb in basis_neighbours:
            j = index[tuple((c + nb) % n)]
            e = np.asarray(nb, float) @ np.asarray(vectors, float)
            e /= np.linalg.norm(e)
            blk = np.outer(e, e)  # each bond appears twice (from i and from j): half a spring each way
            K[i * d:(i + 1) * d, i * d:(i + 1) * d] += blk
            K[i * d:(i + 1) * d, j * d:(j + 1) * d] -= blk
    return float(np.max(np.linalg.eigvalsh(K)))


def test_lattice_eigenvalues_are_the_stated_ones():
    tri = [[1.0, 0.0], [0.5, np.sqrt(3) / 2]]
    tri_nb = [(1, 0), (0, 1), (-1, 1), (-1, 0), (0, -1), (1, -1)]
    assert _lattice_lambda_max(tri, tri_nb, n=12) == pytest.approx(LATTICE_STIFFNESS_EIGENVALUE[2], rel=1e-9)
    fcc = [[0.0, 0.5, 0.5], [0.5, 0.0, 0.5], [0.5, 0.5, 0.0]]
    fcc_nb = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, -1, 0), (0, 1, -1), (-1, 0, 1)]
    fcc_nb += [tuple(-x for x in v) for v in fcc_nb]
    assert _lattice_lambda_max(fcc, fcc_nb, n=6) == pytest.approx(LATTICE_STIFFNESS_EIGENVALUE[3], rel=1e-9)
    assert overdamped_lattice_dt_limit(3.0, 1.0, 2) == pytest.approx(1.0)  # gamma/(3k)
    assert overdamped_lattice_dt_limit(4.0, 1.0, 3) == pytest.approx(1.0)  # gamma/(4k)


def _patch_positions(rings: int, spacing_um: float, centre):
    """A hexagonal patch of close-packed particles (1 + 3 rings (rings + 1) of them)."""
    pos = []
    for q in range(-rings, rings + 1):
        for r in range(max(-rings, -q - rings), min(rings, -q + rings) + 1):
            pos.append([centre[0] + spacing_um * (q + r / 2), centre[1] + spacing_um * r * np.sqrt(3) / 2])
    return pos


def _scene(**numerics):
    pos = _patch_positions(4, 2 * A_UM + 1e-4, (10.0, 10.0))  # 61 particles, gap 0.1 nm: bonded from the start
    return scene_from_dict({
        "name": "cluster_patch", "particles": {"count": len(pos), "positions_um": pos},
        "suspension": {"ph0": 4.0, "mg_mM": 8.0},
        "process": {"current_density_mA_cm2": 0.0, "duration_s": 1e-3},
        "domain": {"size_um": [20.0, 20.0]},
        "effects": ["van_der_waals", "double_layer", "contact", "drag", "brownian"], "integrator": "brownian",
        "numerics": {"seed": 3, "contact_softening": 1e-5, "h_min_nm": 2.0, "min_gap_nm": 0.0, **numerics},
    })


def _run(deck, folder, steps):
    """Run the deck's setup for ``steps`` steps; (error message or None, fraction of the patch's bonds in contact)."""
    folder.mkdir(parents=True, exist_ok=True)
    for name, text in deck.files.items():
        (folder / name).write_text(text)
    lmp = new_lammps()
    lmp.commands_string(setup_commands(deck, folder))
    n = lmp.get_natoms()

    def positions():
        ids = lmp.numpy.extract_atom("id")[:n]
        return lmp.numpy.extract_atom("x")[:n, :2][np.argsort(ids)].copy()

    x0 = positions()
    d0 = np.linalg.norm(x0[:, None] - x0[None], axis=-1)
    bonds = np.triu(d0 < 2 * A_UM + 0.01, 1)
    try:
        lmp.command(f"run {steps} pre no post no")
    except Exception as exc:  # LAMMPS stops the run: the error is the outcome under test
        lmp.close()
        return str(exc), np.inf
    x = positions()
    d = np.linalg.norm(x[:, None] - x[None], axis=-1)
    lmp.close()
    gaps_nm = (d[bonds] - 2 * A_UM) * 1e3
    print(f"bond gaps nm: min {gaps_nm.min():.3g} median {np.median(gaps_nm):.3g} max {gaps_nm.max():.3g}; "
          f"{np.mean(gaps_nm < 1.0):.3f} within 1 nm")
    return None, float(np.mean(gaps_nm < 1.0))


@pytest.mark.lammps
def test_close_packed_cluster_is_stable_at_the_deck_dt_and_blows_up_at_the_pair_limit(tmp_path):
    deck = build_deck(_scene(dt_safety=1.0))
    name = "overdamped contact cluster 2 gamma/(6 k_Hertz)"
    assert name in deck.dt_limits and deck.dt_limit_s == pytest.approx(deck.dt_limits[name])
    pair_limit = 3 * deck.dt_limits[name]  # gamma/k_Hertz, the limit the deck used before
    err, bonded = _run(deck, tmp_path / "auto", 20000)
    print(f"dt {deck.dt_s:.3g} s: error {err}, bonds in contact {bonded}")
    assert err is None
    assert bonded >= 0.95  # the patch's bonds stay in their primary minimum (gap < 1 nm; the well is 204 kT deep)
    over = build_deck(_scene(dt_s=float(f"{0.95 * pair_limit:.2g}"), allow_unstable_dt=True))
    err_over, _ = _run(over, tmp_path / "over", 20000)
    print(f"dt {over.dt_s:.3g} s ({over.dt_s / deck.dt_limit_s:.2f} x the cluster limit): {err_over}")
    assert err_over is not None
