"""The deposit, its front, the deposit band, and user-named regions.

Deposit: the particles connected to the cathode through contacts. A contact is a surface gap
h = r - a_i - a_j <= ``gap_factor`` x (a_i + a_j)/2 (default 0.25, i.e. 105 nm for the paper's
420 nm particles); a particle touches the cathode when (y - y_c) - a <= ``gap_factor`` x a.
The gap tolerance is generous on purpose: a deposit grown from a *stable* suspension keeps
electrostatic gaps of tens of nm between particles pressed together by the field (the paper's
80.3 % packing corresponds to a mean gap of about 50 nm in a hexagonal arrangement), and a
strict-contact rule would leave it disconnected. The deposit is the connected component of the
contact graph that contains the cathode.

Front: the x axis (x and z in 3D) is cut into columns one mean diameter wide; the front height
of a column is the highest top (y + a - y_c) of a deposit particle whose centre lies in it
(0 for an empty column). ``front_mean_m``, ``front_max_m`` and ``front_roughness_m`` (standard
deviation over columns) summarise it.

Deposit band (where the deposit's packing density and order are measured): particle centres
with  y_c + ``wall_exclusion_m`` <= y < y_c + front_mean - ``front_exclusion_m`` - ``front_sigmas`` x roughness,
defaults wall_exclusion = front_exclusion = one mean diameter, front_sigmas = 1. This removes
the first layer at the wall (ordered by the wall itself) and the loose, rough front. The band
is empty (packing density NaN) when the deposit is too thin.

Without a cathode (``Frame.has_cathode`` False: a periodic y boundary, or a dump without a
run.json or scene naming one; see :class:`~epd.analysis.dump.DumpTrajectory`) there is no
deposit: its mask is empty, fronts and band are NaN, and the default selection of packing and
order (``selection=None``) is every particle instead of the band.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ..errors import InputError
from .base import READER_OPTIONS, FrameAnalysis
from .dump import Frame
from .neighbors import contacts


@dataclass(frozen=True)
class DepositSettings:
    """Settings of the deposit detection and of the deposit band (SI; None = one mean diameter)."""

    gap_factor: float = 0.25
    wall_exclusion_m: float | None = None
    front_exclusion_m: float | None = None
    front_sigmas: float = 1.0
    column_width_m: float | None = None

    def __post_init__(self):
        if not (np.isfinite(self.gap_factor) and self.gap_factor >= 0):
            raise InputError("contact_gap_factor", self.gap_factor, "a finite number >= 0")
        for name in ("wall_exclusion_m", "front_exclusion_m", "column_width_m"):
            v = getattr(self, name)
            if v is not None and not (np.isfinite(v) and v >= 0):
                raise InputError(name, v, "None or a length >= 0 m")
        if not (np.isfinite(self.front_sigmas) and self.front_sigmas >= 0):
            raise InputError("front_sigmas", self.front_sigmas, "a number >= 0")


@dataclass
class DepositInfo:
    """The deposit of one frame. Heights are measured from the cathode plane (m)."""

    mask: np.ndarray
    front_m: np.ndarray  # (n_columns,) front height per column
    column_width_m: float
    front_mean_m: float
    front_max_m: float
    front_roughness_m: float
    band_lo_m: float  # absolute y of the band (m)
    band_hi_m: float

    @property
    def count(self) -> int:
        return int(self.mask.sum())


def find_deposit(frame: Frame, settings: DepositSettings = DepositSettings()) -> DepositInfo:
    """Deposit, front and band of ``frame`` (cached per frame and settings)."""
    key = ("deposit", settings)
    if key in frame.cache:
        return frame.cache[key]
    n, d = frame.n, frame.dimension
    if not frame.has_cathode:
        nan = float("nan")
        info = DepositInfo(np.zeros(n, dtype=bool), np.zeros(0), nan, nan, nan, nan, nan, nan)
        frame.cache[key] = info
        return info
    i, j, _, wall = contacts(frame, settings.gap_factor)
    w = np.nonzero(wall)[0]
    rows = np.concatenate([i, w])
    cols = np.concatenate([j, np.full(w.size, n)])
    g = coo_matrix((np.ones(rows.size), (rows, cols)), shape=(n + 1, n + 1))
    _, labels = connected_components(g, directed=False)
    mask = labels[:n] == labels[n]

    diam = 2.0 * frame.mean_radius_m
    cw_req = settings.column_width_m or diam
    y = frame.positions_m[:, 1] - frame.cathode_y_m
    top = y + frame.radii_m
    lateral = [0] if d == 2 else [0, 2]
    ncols, idx = [], np.zeros(n, dtype=np.int64)
    for k in lateral:
        L = frame.box_length_m[k]
        nk = max(1, int(round(L / cw_req)))
        c = np.floor((frame.positions_m[:, k] - frame.box_lo_m[k]) / (L / nk)).astype(np.int64)
        c = np.mod(c, nk) if frame.periodic[k] else np.clip(c, 0, nk - 1)
        idx = idx * nk + c
        ncols.append(nk)
    total = int(np.prod(ncols))
    front = np.zeros(total)
    np.maximum.at(front, idx[mask], top[mask])
    cw = float(frame.box_length_m[0] / ncols[0])
    fmean, fmax, rough = float(front.mean()), float(front.max()), float(front.std())
    wall_ex = diam if settings.wall_exclusion_m is None else settings.wall_exclusion_m
    front_ex = diam if settings.front_exclusion_m is None else settings.front_exclusion_m
    lo = frame.cathode_y_m + wall_ex
    hi = frame.cathode_y_m + fmean - front_ex - settings.front_sigmas * rough
    info = DepositInfo(mask, front, cw, fmean, fmax, rough, lo, max(hi, lo))
    frame.cache[key] = info
    return info


@dataclass(frozen=True)
class Region:
    """A box-aligned region named by the user (SI, absolute coordinates; None = unbounded).

    Particles belong to it by their centres. ``y`` is the distance direction from the cathode.
    """

    y_min_m: float | None = None
    y_max_m: float | None = None
    x_min_m: float | None = None
    x_max_m: float | None = None
    z_min_m: float | None = None
    z_max_m: float | None = None

    def __post_init__(self):
        for a, b in (("x_min_m", "x_max_m"), ("y_min_m", "y_max_m"), ("z_min_m", "z_max_m")):
            lo, hi = getattr(self, a), getattr(self, b)
            if lo is not None and hi is not None and not hi > lo:
                raise InputError(b, hi, f"> {a} = {lo}")

    @classmethod
    def parse(cls, text: str) -> Region:
        """From ``"y=2e-6:8e-6"`` or ``"x=0:1e-5,y=2e-6:"`` (m; empty side = unbounded)."""
        kw = {}
        try:
            for part in filter(None, (p.strip() for p in text.split(","))):
                axis, rng = part.split("=")
                axis = axis.strip()
                if axis not in ("x", "y", "z"):
                    raise ValueError
                lo, hi = rng.split(":")
                kw[f"{axis}_min_m"] = float(lo) if lo.strip() else None
                kw[f"{axis}_max_m"] = float(hi) if hi.strip() else None
        except ValueError:
            raise InputError("region", text, "'axis=lo:hi[,axis=lo:hi]' with axis x, y or z, in m") from None
        return cls(**kw)

    def bounds(self, frame: Frame):
        """(lo, hi) arrays (d,) clipped to the box."""
        d = frame.dimension
        lo = frame.box_lo_m.copy()
        hi = frame.box_hi_m.copy()
        for k, ax in enumerate("xyz"[:d]):
            a, b = getattr(self, f"{ax}_min_m"), getattr(self, f"{ax}_max_m")
            if a is not None:
                lo[k] = max(lo[k], a)
            if b is not None:
                hi[k] = min(hi[k], b)
        return lo, hi

    @property
    def is_slab(self) -> bool:
        """Bounded only along y (a band across the whole box)."""
        return all(getattr(self, f) is None for f in ("x_min_m", "x_max_m", "z_min_m", "z_max_m"))

    def mask(self, frame: Frame) -> np.ndarray:
        lo, hi = self.bounds(frame)
        p = frame.positions_m
        return np.all((p >= lo) & (p < hi), axis=1)


SELECTIONS = ("band", "deposit", "all")


def resolve_selection(frame: Frame, selection):
    """``selection`` with None made "band" (a cathode) or "all" (none); "band"/"deposit" need a cathode."""
    if selection is None:
        return "band" if frame.has_cathode else "all"
    if selection in ("band", "deposit") and not frame.has_cathode:
        raise InputError("selection", selection, "'all' or a Region: this dump has no cathode, hence no deposit "
                                                 "(name one with cathode='ylo' / --cathode ylo)")
    return selection


def check_selection(selection):
    if selection is not None and not isinstance(selection, Region) and selection not in SELECTIONS:
        raise InputError("selection", selection, f"None (band, or all without a cathode), one of {SELECTIONS} "
                                                 "or a Region")


def select(frame: Frame, selection, settings: DepositSettings = DepositSettings()) -> np.ndarray:
    """Mask of the particles in ``selection``: None (auto), "band" (deposit band), "deposit", "all" or a Region."""
    selection = resolve_selection(frame, selection)
    if isinstance(selection, Region):
        return selection.mask(frame)
    if selection == "all":
        return np.ones(frame.n, dtype=bool)
    if selection == "deposit":
        return find_deposit(frame, settings).mask
    if selection == "band":
        dep = find_deposit(frame, settings)
        y = frame.positions_m[:, 1]
        return (y >= dep.band_lo_m) & (y < dep.band_hi_m)
    raise InputError("selection", selection, f"one of {SELECTIONS} or a Region")


class Deposit(FrameAnalysis):
    """The deposit connected to the cathode and its front, per frame.

    Results (per frame, length n_frames): ``count`` (deposit particles), ``front_mean_m``,
    ``front_max_m``, ``front_roughness_m``, ``band_lo_m``, ``band_hi_m`` (absolute y).
    Last frame: ``last_mask`` (N,) bool, ``last_front_m`` (n_columns,), ``column_width_m``.

    Example::

        dep = Deposit("run/dump.lammpstrj").run()
        dep.results.count[-1], dep.results.front_mean_m[-1]
    """

    def __init__(self, trajectory, settings: DepositSettings | None = None, verbose: bool = False, **kw):
        reader = {k: kw.pop(k) for k in list(kw) if k in READER_OPTIONS}
        super().__init__(trajectory, verbose=verbose, **reader)
        self.settings = settings or DepositSettings(**kw)

    def _prepare(self):
        self._rows = []
        self._cathode = []

    def _single_frame(self):
        dep = find_deposit(self._frame, self.settings)
        self._rows.append((dep.count, dep.front_mean_m, dep.front_max_m, dep.front_roughness_m,
                           dep.band_lo_m, dep.band_hi_m))
        self._cathode.append(self._frame.has_cathode)
        self._last = dep

    def _conclude(self):
        a = np.array(self._rows, dtype=float).reshape(-1, 6)
        r = self.results
        r.has_cathode = np.asarray(self._cathode, dtype=bool)
        r.count = a[:, 0].astype(int)
        r.front_mean_m, r.front_max_m, r.front_roughness_m = a[:, 1], a[:, 2], a[:, 3]
        r.band_lo_m, r.band_hi_m = a[:, 4], a[:, 5]
        last = getattr(self, "_last", None)
        r.last_mask = None if last is None else last.mask
        r.last_front_m = None if last is None else last.front_m
        r.column_width_m = None if last is None else last.column_width_m
