"""Bond-orientational order: psi6 in 2D, Steinhardt Q6 in 3D; coordination numbers.

2D, local hexatic order of particle j (Nelson & Halperin 1979; freud ``order.Hexatic``)::

    psi6_j = sum_k w_jk exp(6 i theta_jk) / sum_k w_jk

over the neighbours k of j (see :mod:`epd.analysis.neighbors`; default: Laguerre neighbours
weighted by the shared wall length, Mickel et al. 2013, so that the zero-length walls of a
square lattice do not count), theta_jk the angle of p_k - p_j to the x axis. NaN for a
particle without neighbours. Global psi6 = ``|mean_j psi6_j|`` over the selected particles: the
modulus of the mean (sensitive to a common orientation, -> 0 for random or polycrystalline
packings), not the mean modulus (which is also reported, as ``psi6_local_mean``).

3D, Steinhardt et al. (1983): q_lm(i) = sum_j w_ij Y_lm(r_ij) / sum_j w_ij,
q_l(i) = sqrt(4 pi/(2l+1) sum_m ``|q_lm(i)|^2``); global Q_l = sqrt(4 pi/(2l+1) sum_m ``|<q_lm>|^2``) with
<q_lm> the mean of q_lm(i) over the selection (as freud ``Steinhardt.order``). l = 6: FCC 0.5745,
HCP 0.4848, BCC 0.5106 (with 12, 12, 8 neighbours), liquid ~ 0.

Coordination number: particle contacts within the deposit contact gap
(:func:`epd.analysis.neighbors.coordination`), not Voronoi neighbours.
"""

from __future__ import annotations

import numpy as np
from scipy.special import sph_harm_y

from ..errors import InputError
from .base import FrameAnalysis
from .deposit import DepositSettings, check_selection, select
from .dump import Frame
from .neighbors import MODES, NeighborList, coordination, neighbor_list


def psi_k(nlist: NeighborList, k: int = 6) -> np.ndarray:
    """Complex local k-atic order per particle (n,), NaN without neighbours (2D vectors)."""
    theta = np.arctan2(nlist.vectors[:, 1], nlist.vectors[:, 0])
    w = nlist.weights
    re = np.bincount(nlist.i, weights=w * np.cos(k * theta), minlength=nlist.n)
    im = np.bincount(nlist.i, weights=w * np.sin(k * theta), minlength=nlist.n)
    tot = np.bincount(nlist.i, weights=w, minlength=nlist.n)
    out = np.full(nlist.n, np.nan + 0j)
    ok = tot > 0
    out[ok] = (re[ok] + 1j * im[ok]) / tot[ok]
    return out


def qlm(nlist: NeighborList, l: int = 6) -> np.ndarray:  # noqa: E741
    """q_lm per particle, shape (n, 2l+1), m = -l..l; NaN rows without neighbours (3D vectors)."""
    v = nlist.vectors
    r = np.linalg.norm(v, axis=1)
    polar = np.arccos(np.clip(v[:, 2] / np.where(r > 0, r, 1.0), -1.0, 1.0))
    azim = np.arctan2(v[:, 1], v[:, 0])
    w = nlist.weights
    tot = np.bincount(nlist.i, weights=w, minlength=nlist.n)
    out = np.full((nlist.n, 2 * l + 1), np.nan + 0j)
    ok = tot > 0
    for c, m in enumerate(range(-l, l + 1)):
        y = sph_harm_y(l, m, polar, azim)
        re = np.bincount(nlist.i, weights=w * y.real, minlength=nlist.n)
        im = np.bincount(nlist.i, weights=w * y.imag, minlength=nlist.n)
        out[ok, c] = (re[ok] + 1j * im[ok]) / tot[ok]
    return out


def ql_from_qlm(q: np.ndarray, l: int = 6) -> np.ndarray:  # noqa: E741
    """q_l = sqrt(4 pi/(2l+1) sum_m ``|q_lm|^2``) along the last axis."""
    return np.sqrt(4.0 * np.pi / (2 * l + 1) * np.sum(np.abs(q) ** 2, axis=-1))


def global_psi(psi: np.ndarray) -> float:
    """``|mean psi_j|`` over the finite entries (NaN if none)."""
    ok = np.isfinite(psi)
    return float(np.abs(psi[ok].mean())) if ok.any() else float("nan")


def global_ql(q: np.ndarray, l: int = 6) -> float:  # noqa: E741
    ok = np.all(np.isfinite(q), axis=1)
    return float(ql_from_qlm(q[ok].mean(axis=0), l)) if ok.any() else float("nan")


def local_order(frame: Frame, neighbors: str = "voronoi", k: int = 6, cutoff_factor: float = 1.2):
    """psi6_j (complex, 2D) or q6(i) (real, 3D) per particle, cached per frame."""
    key = ("local_order", neighbors, int(k), float(cutoff_factor))
    if key not in frame.cache:
        nl = neighbor_list(frame, neighbors, k=k, cutoff_factor=cutoff_factor)
        frame.cache[key] = psi_k(nl, 6) if frame.dimension == 2 else qlm(nl, 6)
    return frame.cache[key]


class BondOrder(FrameAnalysis):
    """psi6 (2D) or Q6 (3D) and coordination numbers of a selection, per frame.

    Parameters: ``selection`` ("band" default | "deposit" | "all" | Region), ``neighbors``
    (see :mod:`epd.analysis.neighbors`), ``k`` (for "nearest"), ``cutoff_factor`` (for "cutoff"),
    ``settings`` (:class:`DepositSettings`, also the contact gap of the coordination number).

    Results per frame: ``order`` (global psi6 in 2D, Q6 in 3D), ``psi6`` / ``q6`` (the same under
    its own name), ``order_local_mean`` (mean ``|psi6_j|`` or mean q6(i)), ``coordination_mean``
    (mean contact number in the selection), ``n_selected``. Last frame: ``last_particle_order``
    (N,) (complex psi6_j in 2D; real q6(i) in 3D), ``last_coordination`` (N,) int,
    ``last_mask`` (N,).
    """

    def __init__(self, trajectory, selection=None, neighbors: str = "voronoi", k: int = 6,
                 cutoff_factor: float = 1.2, settings: DepositSettings | None = None, verbose: bool = False,
                 **reader):
        super().__init__(trajectory, verbose=verbose, **reader)
        check_selection(selection)
        if neighbors not in MODES:
            raise InputError("neighbors", neighbors, f"one of {MODES}")
        self.selection, self.neighbors, self.k, self.cutoff_factor = selection, neighbors, k, cutoff_factor
        self.settings = settings or DepositSettings()

    def _prepare(self):
        self._rows = []

    def _single_frame(self):
        f = self._frame
        mask = select(f, self.selection, self.settings)
        loc = local_order(f, self.neighbors, self.k, self.cutoff_factor)
        z = coordination(f, self.settings.gap_factor)
        if f.dimension == 2:
            g = global_psi(loc[mask])
            lm = np.abs(loc[mask])
            lm = float(np.nanmean(lm)) if np.isfinite(lm).any() else float("nan")
            particle = loc
        else:
            g = global_ql(loc[mask])
            q = ql_from_qlm(loc[mask])
            lm = float(np.nanmean(q)) if np.isfinite(q).any() else float("nan")
            particle = ql_from_qlm(loc)
        zm = float(z[mask].mean()) if mask.any() else float("nan")
        self._rows.append((g, lm, zm, int(mask.sum())))
        self._last = (particle, z, mask)
        self._dim = f.dimension

    def _conclude(self):
        a = np.array(self._rows, dtype=float).reshape(-1, 4)
        r = self.results
        r.order, r.order_local_mean, r.coordination_mean = a[:, 0], a[:, 1], a[:, 2]
        r.n_selected = a[:, 3].astype(int)
        name = "psi6" if getattr(self, "_dim", 2) == 2 else "q6"
        r[name] = r.order
        r.last_particle_order, r.last_coordination, r.last_mask = getattr(self, "_last", (None, None, None))


__all__ = ["BondOrder", "psi_k", "qlm", "ql_from_qlm", "global_psi", "global_ql", "local_order"]
