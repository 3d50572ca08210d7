"""Profiles along y (distance from the cathode): density and order (density-gradient microstructure).

Bins of width ``bin_width_m`` (default one mean diameter of the first frame) from the cathode
plane to the top of the box, fixed for the whole run. Per frame and bin:

- ``area_fraction``: the exact area (volume) fraction of particle material in the bin (each
  disk/sphere split exactly between the bins it spans), the true phi(y);
- ``local_density``: mean Laguerre local density v_i / V_i of the particles centred in the bin;
- ``order_local``: mean ``|psi6_j|`` (2D) or mean q6(i) (3D) of those particles;
- ``order_global``: ``|mean psi6_j|`` (2D) or Q6 of their mean q_6m (3D);
- ``count``: particles centred in the bin; ``coordination``: their mean contact number.

Empty bins hold NaN (count 0). Arrays are (n_kept, n_bins): per bin, not per particle. With
``every=k`` only every k-th analysed frame (and always the last) is kept, which bounds memory
for long runs; ``results.frame``/``step``/``time_s`` then list the kept frames.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .base import FrameAnalysis
from .deposit import DepositSettings
from .dump import Frame
from .neighbors import coordination, local_density
from .order import local_order, ql_from_qlm
from .packing import measure_below


def area_fraction_profile(frame: Frame, edges_m: np.ndarray) -> np.ndarray:
    """Exact particle area (volume) fraction in each bin [edges[k], edges[k+1]) of y."""
    edges = np.asarray(edges_m, dtype=float)
    nb = edges.size - 1
    w = np.diff(edges)
    y = frame.positions_m[:, 1]
    a = frame.radii_m
    d = frame.dimension
    out = np.zeros(nb)
    if frame.n == 0:
        return out
    # bins each particle can touch: from the bin of y - a to the bin of y + a
    lo = np.clip(np.searchsorted(edges, y - a, side="right") - 1, 0, nb - 1)
    hi = np.clip(np.searchsorted(edges, y + a, side="right") - 1, 0, nb - 1)
    span = int((hi - lo).max()) + 1
    for m in range(span):
        b = lo + m
        ok = b <= hi
        bb = b[ok]
        part = (measure_below(edges[bb + 1] - y[ok], a[ok], d) - measure_below(edges[bb] - y[ok], a[ok], d))
        np.add.at(out, bb, part)
    lateral = np.prod(np.delete(frame.box_length_m, 1))
    return out / (lateral * w)


class Profiles(FrameAnalysis):
    """y-profiles of density and order per frame (see the module docstring).

    Parameters: ``bin_width_m`` (None = one mean diameter), ``y_max_m`` (None = top of the box),
    ``neighbors`` (of the order parameter), ``settings`` (contact gap of the coordination),
    ``every`` (keep every k-th frame's profiles, and the last).
    Results: ``y_edges_m`` (n_bins+1,), ``y_centers_m`` (n_bins,), and (n_kept, n_bins) arrays
    ``area_fraction``, ``local_density``, ``order_local``, ``order_global``, ``count``, ``coordination``.
    """

    QUANTITIES = ("area_fraction", "local_density", "order_local", "order_global", "count", "coordination")

    def __init__(self, trajectory, bin_width_m: float | None = None, y_max_m: float | None = None,
                 neighbors: str = "voronoi", settings: DepositSettings | None = None, every: int = 1,
                 verbose: bool = False, **reader):
        super().__init__(trajectory, verbose=verbose, **reader)
        if not (isinstance(every, (int, np.integer)) and every >= 1):
            raise InputError("every", every, "an integer >= 1 (keep every k-th frame's profiles)")
        self.every = int(every)
        for name, v in (("bin_width_m", bin_width_m), ("y_max_m", y_max_m)):
            if v is not None and not (np.isfinite(v) and v > 0):
                raise InputError(name, v, "None or a length > 0 m")
        self.bin_width_m, self.y_max_m, self.neighbors = bin_width_m, y_max_m, neighbors
        self.settings = settings or DepositSettings()
        self.edges = None

    def _prepare(self):
        self._rows = {q: [] for q in self.QUANTITIES}
        self._kept = []
        self._pending = None

    def _edges(self, f: Frame):
        w = self.bin_width_m or 2.0 * f.mean_radius_m
        top = self.y_max_m if self.y_max_m is not None else float(f.box_hi_m[1])
        base = f.cathode_y_m if f.cathode_y_m < top else float(f.box_lo_m[1])
        nb = max(1, int(np.ceil((top - base) / w - 1e-9)))
        return base + w * np.arange(nb + 1)

    def _single_frame(self):
        f = self._frame
        if self.edges is None:
            self.edges = self._edges(f)
        e = self.edges
        nb = e.size - 1
        y = f.positions_m[:, 1]
        b = np.searchsorted(e, y, side="right") - 1
        inside = (b >= 0) & (b < nb)
        bi = b[inside]
        cnt = np.bincount(bi, minlength=nb).astype(float)

        def mean_of(v):
            v = v[inside]
            ok = np.isfinite(v)
            s = np.bincount(bi[ok], weights=v[ok], minlength=nb)
            c = np.bincount(bi[ok], minlength=nb)
            out = np.full(nb, np.nan)
            out[c > 0] = s[c > 0] / c[c > 0]
            return out

        loc = local_order(f, self.neighbors)
        q = loc[inside]
        q = q.reshape(q.shape[0], -1)  # (n_inside, 1) complex psi6 or (n_inside, 13) q_6m
        ok = np.all(np.isfinite(q), axis=1)
        c = np.bincount(bi[ok], minlength=nb)
        mean_q = np.stack([np.bincount(bi[ok], weights=q[ok, m].real, minlength=nb)
                           + 1j * np.bincount(bi[ok], weights=q[ok, m].imag, minlength=nb)
                           for m in range(q.shape[1])], axis=1) / np.maximum(c, 1)[:, None]
        if f.dimension == 2:
            mag = np.abs(loc)
            glob = np.abs(mean_q[:, 0])
        else:
            mag = ql_from_qlm(loc)
            glob = ql_from_qlm(mean_q)
        glob = np.where(c > 0, glob, np.nan)
        row = {
            "area_fraction": area_fraction_profile(f, e),
            "local_density": mean_of(local_density(f)),
            "order_local": mean_of(mag),
            "order_global": glob,
            "count": cnt,
            "coordination": mean_of(coordination(f, self.settings.gap_factor).astype(float)),
        }
        if self._frame_index % self.every == 0:
            self._store(self._frame_index, row)
            self._pending = None
        else:
            self._pending = (self._frame_index, row)

    def _store(self, k, row):
        self._kept.append(k)
        for q in self.QUANTITIES:
            self._rows[q].append(row[q])

    def _conclude(self):
        if self._pending is not None:
            self._store(*self._pending)
        r = self.results
        kept = np.asarray(self._kept, dtype=int)
        r.frame, r.step, r.time_s = r.frame[kept], r.step[kept], r.time_s[kept]
        e = self.edges if self.edges is not None else np.zeros(1)
        r.y_edges_m = e
        r.y_centers_m = 0.5 * (e[1:] + e[:-1])
        nb = e.size - 1
        for q in self.QUANTITIES:
            r[q] = np.array(self._rows[q], dtype=float).reshape(-1, nb)
        r.count = r.count.astype(int)
