"""Packing density (area fraction in 2D, volume fraction in 3D) of the deposit or of a region.

Two estimators:

- ``"voronoi"`` (default): phi = sum_i v_i / sum_i V_i over the particles whose centres lie in
  the selection, v_i the particle area (volume), V_i its Laguerre cell. Exact for a lattice
  whatever the band edges; Laguerre cells (radical planes) make it correct for mixed radii.
  Over the whole box it equals the true fraction exactly (the cells tile the box).
- ``"exact"``: the area (volume) of the particles inside a y-band divided by the band's area
  (volume), using the exact disk/sphere-slab intersection (for bands across the whole box).
  This is the geometric truth for any band, but for layered packings it oscillates with the
  position of the band edges (half-filled layers), so it is not the default for deposits.

Per-particle local density v_i / V_i is :func:`epd.analysis.neighbors.local_density`.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .base import FrameAnalysis
from .deposit import DepositSettings, Region, check_selection, find_deposit, resolve_selection, select
from .dump import Frame
from .neighbors import diagram, local_density

METHODS = ("voronoi", "exact")


def measure_below(t, a, dimension: int):
    """Area (2D) or volume (3D) of a disk/sphere of radius ``a`` below height ``t`` from its centre.

    2D: a^2 acos(-t/a) + t sqrt(a^2 - t^2); 3D: pi (a + t)^2 (2a - t)/3; clipped for ``|t|`` > a.
    """
    a = np.asarray(a, dtype=float)
    t = np.clip(np.asarray(t, dtype=float), -a, a)
    if dimension == 2:
        return a**2 * np.arccos(np.clip(-t / a, -1.0, 1.0)) + t * np.sqrt(np.maximum(a**2 - t**2, 0.0))
    return np.pi * (a + t) ** 2 * (2.0 * a - t) / 3.0


def slab_fraction(frame: Frame, y_lo: float, y_hi: float) -> float:
    """Exact area (volume) fraction of the particles inside the band y_lo <= y < y_hi (whole box width)."""
    if not y_hi > y_lo:
        return float("nan")
    y = frame.positions_m[:, 1]
    a = frame.radii_m
    inside = measure_below(y_hi - y, a, frame.dimension) - measure_below(y_lo - y, a, frame.dimension)
    lateral = np.prod(np.delete(frame.box_length_m, 1))
    return float(inside.sum() / (lateral * (y_hi - y_lo)))


def packing_density(frame: Frame, selection=None, method: str = "voronoi",
                    settings: DepositSettings = DepositSettings()) -> tuple[float, np.ndarray]:
    """Packing density of ``selection`` ("band", "deposit", "all" or a :class:`Region`).

    Returns ``(phi, mask)``; phi is NaN for an empty selection. ``None``: the band when the frame
    has a cathode, else all particles.
    """
    if method not in METHODS:
        raise InputError("method", method, f"one of {METHODS}")
    selection = resolve_selection(frame, selection)
    mask = select(frame, selection, settings)
    if method == "exact":
        if selection == "band":
            dep = find_deposit(frame, settings)
            return slab_fraction(frame, dep.band_lo_m, dep.band_hi_m), mask
        if isinstance(selection, Region) and selection.is_slab:
            lo, hi = selection.bounds(frame)
            return slab_fraction(frame, lo[1], hi[1]), mask
        if selection == "all":
            lo, hi = frame.box_lo_m, frame.box_hi_m
            return slab_fraction(frame, lo[1], hi[1]), mask
        raise InputError("method", "exact", "'exact' needs a y-band across the box ('band', 'all' or a Region "
                                            "bounded only in y); use 'voronoi'")
    if not mask.any():
        return float("nan"), mask
    cells = diagram(frame).measure[mask]
    ok = np.isfinite(cells)
    if not ok.any() or cells[ok].sum() <= 0:
        return float("nan"), mask
    return float(frame.particle_measure_m[mask][ok].sum() / cells[ok].sum()), mask


class PackingDensity(FrameAnalysis):
    """Packing density per frame of the deposit band (default) or any selection.

    Parameters: ``selection`` ("band" | "deposit" | "all" | :class:`Region`), ``method``
    ("voronoi" | "exact"), ``settings`` (:class:`DepositSettings`: contact gap and band edges).

    Results: ``packing_density`` (n_frames,), ``n_selected`` (n_frames,), ``local_density_mean``
    (mean of v_i/V_i over the selection, n_frames); last frame: ``last_local_density`` (N,),
    ``last_mask`` (N,) bool.

    Example::

        PackingDensity(traj, selection=Region(y_min_m=2e-6, y_max_m=8e-6)).run().results.packing_density
    """

    def __init__(self, trajectory, selection=None, method: str = "voronoi",
                 settings: DepositSettings | None = None, verbose: bool = False, **reader):
        super().__init__(trajectory, verbose=verbose, **reader)
        check_selection(selection)
        if method not in METHODS:
            raise InputError("method", method, f"one of {METHODS}")
        self.selection, self.method = selection, method
        self.settings = settings or DepositSettings()

    def _prepare(self):
        self._phi, self._n, self._loc = [], [], []

    def _single_frame(self):
        f = self._frame
        phi, mask = packing_density(f, self.selection, self.method, self.settings)
        self._phi.append(phi)
        self._n.append(int(mask.sum()))
        loc = local_density(f)
        sel = loc[mask]
        sel = sel[np.isfinite(sel)]
        self._loc.append(float(sel.mean()) if sel.size else float("nan"))
        self._last = (loc, mask)

    def _conclude(self):
        r = self.results
        r.packing_density = np.asarray(self._phi, dtype=float)
        r.n_selected = np.asarray(self._n, dtype=int)
        r.local_density_mean = np.asarray(self._loc, dtype=float)
        last = getattr(self, "_last", (None, None))
        r.last_local_density, r.last_mask = last


__all__ = ["PackingDensity", "packing_density", "slab_fraction", "measure_below", "METHODS", "diagram"]
