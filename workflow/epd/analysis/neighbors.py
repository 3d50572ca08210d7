"""Neighbours of the particles in a :class:`~epd.analysis.dump.Frame` (SI), cached per frame.

Three neighbour definitions (``mode``), used by the order parameters and profiles:

- ``"voronoi"`` (default): the Laguerre (power) cell neighbours, each weighted by the length
  (2D) or area (3D) of the shared cell wall (Mickel et al., J. Chem. Phys. 138, 044501 (2013)).
  Parameter free, handles mixed radii, and degenerate neighbours (the zero-length walls of a
  square lattice) get zero weight. Mirror images across the fixed walls are not neighbours.
- ``"voronoi-unweighted"``: the same neighbours, all with weight 1.
- ``"cutoff"``: all particles with centre distance r <= ``cutoff_factor`` (a_i + a_j), weight 1.
- ``"nearest"``: the ``k`` nearest particles (centre distance), weight 1.

Periodic directions use the minimum image (scipy cKDTree with a per-direction box size, 0 for
fixed directions). Geometry is computed in units of the mean radius and returned in SI.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from ..errors import InputError
from .dump import Frame
from .laguerre import PowerDiagram, power_diagram

MODES = ("voronoi", "voronoi-unweighted", "cutoff", "nearest")


@dataclass
class NeighborList:
    """Directed neighbour pairs: i -> j with vectors p_j - p_i (m, minimum image) and weights."""

    n: int
    i: np.ndarray
    j: np.ndarray
    vectors: np.ndarray
    weights: np.ndarray

    @property
    def distances(self) -> np.ndarray:
        return np.linalg.norm(self.vectors, axis=1)

    @property
    def counts(self) -> np.ndarray:
        return np.bincount(self.i, minlength=self.n)


def _scale(frame: Frame) -> float:
    return frame.mean_radius_m


def _tree(frame: Frame):
    key = ("tree",)
    if key not in frame.cache:
        s = _scale(frame)
        L = frame.box_length_m / s
        x = (frame.positions_m - frame.box_lo_m) / s
        box = np.where(frame.periodic, L, 0.0)
        for k in np.nonzero(frame.periodic)[0]:
            x[:, k] = np.mod(x[:, k], L[k])
            x[x[:, k] >= L[k], k] = 0.0
        frame.cache[key] = (cKDTree(x, boxsize=box), x, s)
    return frame.cache[key]


def pairs_within_gap(frame: Frame, gap_m: float):
    """Pairs (i < j) with surface gap h = r - a_i - a_j <= gap_m.

    Returns ``i, j, vectors (p_j - p_i, minimum image, m), h (m)``.
    """
    key = ("pairs", float(gap_m))
    if key in frame.cache:
        return frame.cache[key]
    n, d = frame.n, frame.dimension
    if n < 2:
        out = (np.zeros(0, int), np.zeros(0, int), np.zeros((0, d)), np.zeros(0))
        frame.cache[key] = out
        return out
    tree, x, s = _tree(frame)
    rmax = (2.0 * float(frame.radii_m.max()) + float(gap_m)) / s
    ij = tree.query_pairs(rmax, output_type="ndarray")
    i, j = ij[:, 0], ij[:, 1]
    vec = frame.positions_m[j] - frame.positions_m[i]
    frame.minimum_image(vec)
    r = np.linalg.norm(vec, axis=1)
    h = r - frame.radii_m[i] - frame.radii_m[j]
    keep = h <= gap_m
    out = (i[keep], j[keep], vec[keep], h[keep])
    frame.cache[key] = out
    return out


def diagram(frame: Frame) -> PowerDiagram:
    """The frame's Laguerre tessellation in SI (measures m^d, wall sizes m^(d-1), vectors m)."""
    key = ("laguerre",)
    if key not in frame.cache:
        s = _scale(frame)
        d = frame.dimension
        pd = power_diagram((frame.positions_m - frame.box_lo_m) / s, frame.radii_m / s,
                           np.zeros(d), frame.box_length_m / s, frame.periodic)
        frame.cache[key] = PowerDiagram(pd.measure * s**d, pd.i, pd.j, pd.vectors * s, pd.weights * s ** (d - 1),
                                        pd.mirror, pd.margin * s)
    return frame.cache[key]


def local_density(frame: Frame) -> np.ndarray:
    """Per-particle local packing fraction: particle area (volume) / Laguerre cell area (volume).

    NaN for a particle whose cell is empty (hidden by overlapping larger neighbours) or open.
    """
    key = ("local_density",)
    if key not in frame.cache:
        m = diagram(frame).measure
        with np.errstate(divide="ignore", invalid="ignore"):
            phi = np.where(m > 0, frame.particle_measure_m / np.where(m > 0, m, 1.0), np.nan)
        frame.cache[key] = phi
    return frame.cache[key]


def neighbor_list(frame: Frame, mode: str = "voronoi", k: int = 6, cutoff_factor: float = 1.2) -> NeighborList:
    """Neighbours by ``mode`` (see the module docstring)."""
    if mode not in MODES:
        raise InputError("neighbors", mode, f"one of {MODES}")
    key = ("nlist", mode, int(k), float(cutoff_factor))
    if key in frame.cache:
        return frame.cache[key]
    n = frame.n
    if mode.startswith("voronoi"):
        pd = diagram(frame).real()
        w = pd.weights.copy() if mode == "voronoi" else np.ones(pd.i.size)
        nl = NeighborList(n, pd.i, pd.j, pd.vectors, w)
    elif mode == "cutoff":
        if not cutoff_factor > 1.0:
            raise InputError("cutoff_factor", cutoff_factor, "> 1 (neighbours within factor x (a_i + a_j))")
        # h <= (f - 1)(a_i + a_j): search with the largest pair sum, then filter exactly
        gap = (cutoff_factor - 1.0) * 2.0 * float(frame.radii_m.max()) if n else 0.0
        i, j, vec, h = pairs_within_gap(frame, gap)
        r = np.linalg.norm(vec, axis=1)
        keep = r <= cutoff_factor * (frame.radii_m[i] + frame.radii_m[j])
        i, j, vec = i[keep], j[keep], vec[keep]
        nl = NeighborList(n, np.concatenate([i, j]), np.concatenate([j, i]), np.concatenate([vec, -vec]),
                          np.ones(2 * i.size))
    else:
        if not (isinstance(k, (int, np.integer)) and 1 <= k < max(n, 2)):
            raise InputError("k", k, f"an integer 1..{max(n - 1, 1)} (number of nearest neighbours)")
        tree, x, s = _tree(frame)
        _, idx = tree.query(x, k=k + 1)
        ii = np.repeat(np.arange(n), k)
        jj = idx[:, 1:].ravel()
        vec = frame.positions_m[jj] - frame.positions_m[ii]
        frame.minimum_image(vec)
        nl = NeighborList(n, ii, jj, vec, np.ones(ii.size))
    # stable order by i (needed by consumers that reduce per particle)
    order = np.argsort(nl.i, kind="stable")
    nl = NeighborList(n, nl.i[order], nl.j[order], nl.vectors[order], nl.weights[order])
    frame.cache[key] = nl
    return nl


def contacts(frame: Frame, gap_factor: float = 0.25):
    """Particle-particle contacts (i < j): surface gap h <= gap_factor x (a_i + a_j)/2.

    Also returns the wall contacts: particles with (y - y_cathode) - a <= gap_factor x a.
    Returns ``i, j, h (m), wall (N,) bool``.
    """
    if not gap_factor >= 0.0:
        raise InputError("contact_gap_factor", gap_factor, ">= 0 (gap relative to the mean radius of the pair)")
    key = ("contacts", float(gap_factor))
    if key in frame.cache:
        return frame.cache[key]
    a = frame.radii_m
    gmax = gap_factor * float(a.max()) if frame.n else 0.0
    i, j, vec, h = pairs_within_gap(frame, gmax)
    keep = h <= gap_factor * 0.5 * (a[i] + a[j])
    wall = (frame.positions_m[:, 1] - frame.cathode_y_m) - a <= gap_factor * a
    out = (i[keep], j[keep], h[keep], wall)
    frame.cache[key] = out
    return out


def coordination(frame: Frame, gap_factor: float = 0.25) -> np.ndarray:
    """Number of particle contacts of each particle (the wall not counted)."""
    i, j, _, _ = contacts(frame, gap_factor)
    return np.bincount(i, minlength=frame.n) + np.bincount(j, minlength=frame.n)
