"""Deposit snapshots (the paper's Fig. 3): particles drawn to scale, coloured by an analysis.

Particles are ``EllipseCollection`` circles in data units (um), so their size on the page is
their true size; periodic images are drawn where a particle crosses the x faces. Colourings:

- ``"psi6"``: ``|psi6_j|`` (2D) or q6(i) (3D) on a colour scale 0..1;
- ``"bond"``: the strongest DLVO bond of each particle (primary red, secondary blue, none grey),
  with the primary and secondary bonds drawn as dark lines between the centres;
- ``"density"``: the Laguerre local packing density 0.3..0.95;
- ``"deposit"``: deposit (connected to the cathode) vs suspension.

The deposit band (dashed) and the mean front (dotted) are marked. 3D frames are drawn as their
x-y projection, far particles (large z) first.
"""

from __future__ import annotations

import numpy as np
from matplotlib.collections import EllipseCollection, LineCollection
from matplotlib.colors import Normalize
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from ..analysis.bonds import KIND_NAMES, BondClassifier
from ..analysis.deposit import DepositSettings, find_deposit
from ..analysis.neighbors import local_density
from ..analysis.order import local_order, ql_from_qlm
from ..errors import InputError
from .common import BOND_COLORS, new_figure, save

COLORINGS = ("psi6", "bond", "density", "deposit")
BOND_LINE_COLORS = {2: "#5a0000", 1: "#001a66"}  # darker than the particles they join
UM = 1e6


def _images(frame):
    """Indices and x shifts of the periodic images of particles crossing the x faces."""
    x = frame.positions_m[:, 0]
    a = frame.radii_m
    lo, hi = frame.box_lo_m[0], frame.box_hi_m[0]
    L = hi - lo
    idx = [np.arange(frame.n)]
    shift = [np.zeros(frame.n)]
    if frame.periodic[0]:
        left = np.nonzero(x - a < lo)[0]
        right = np.nonzero(x + a > hi)[0]
        idx += [left, right]
        shift += [np.full(left.size, L), np.full(right.size, -L)]
    return np.concatenate(idx), np.concatenate(shift)


def draw_frame(ax, frame, coloring: str = "psi6", classifier: BondClassifier | None = None,
               settings: DepositSettings | None = None, neighbors: str = "voronoi", bonds: bool = True,
               marks: bool = True, cmap: str = "viridis"):
    """Draw ``frame`` on ``ax``; returns the colour-mapped collection (or None) and legend handles."""
    if coloring not in COLORINGS:
        raise InputError("color", coloring, f"one of {COLORINGS}")
    settings = settings or DepositSettings()
    idx, shift = _images(frame)
    xy = frame.positions_m[idx, :2].copy()
    xy[:, 0] += shift
    if frame.dimension == 3:
        order = np.argsort(frame.positions_m[idx, 2])
        idx, xy = idx[order], xy[order]
    d = 2.0 * frame.radii_m[idx] * UM
    coll = EllipseCollection(d, d, np.zeros(idx.size), units="xy", offsets=xy * UM,
                             offset_transform=ax.transData, edgecolors="0.2", linewidths=0.2)
    handles = []
    mappable = None
    if coloring in ("psi6", "density"):
        if coloring == "psi6":
            loc = local_order(frame, neighbors)
            val = np.abs(loc) if frame.dimension == 2 else ql_from_qlm(loc)
            norm = Normalize(0.0, 1.0)
        else:
            val = local_density(frame)
            norm = Normalize(0.3, 0.95)
        coll.set_array(np.nan_to_num(val[idx], nan=0.0))
        coll.set_cmap(cmap)
        coll.set_norm(norm)
        mappable = coll
    elif coloring == "bond":
        b = (classifier or BondClassifier(contact_gap_factor=settings.gap_factor)).classify(frame)
        kind = b.particle_kind()
        coll.set_facecolors([BOND_COLORS[KIND_NAMES[int(k)]] for k in kind[idx]])
        handles = [Patch(facecolor=BOND_COLORS[n], edgecolor="0.2", label=f"{n} bond") for n in
                   ("primary", "secondary", "none")]
        if bonds:
            for k, lw in ((2, 0.9), (1, 0.6)):
                sel = b.kind == k
                if sel.any():
                    vec = frame.positions_m[b.j[sel], :2] - frame.positions_m[b.i[sel], :2]
                    vec = frame.minimum_image(np.pad(vec, ((0, 0), (0, frame.dimension - 2))))[:, :2]
                    p0 = frame.positions_m[b.i[sel], :2]
                    segs = np.stack([p0, p0 + vec], axis=1) * UM
                    ax.add_collection(LineCollection(segs, colors=BOND_LINE_COLORS[k], linewidths=lw, zorder=3))
    else:
        dep = find_deposit(frame, settings).mask
        coll.set_facecolors(np.where(dep[idx, None], np.array([[0.85, 0.55, 0.2, 1.0]]),
                                     np.array([[0.55, 0.7, 0.9, 1.0]])))
        handles = [Patch(facecolor=(0.85, 0.55, 0.2), label="deposit"),
                   Patch(facecolor=(0.55, 0.7, 0.9), label="suspension")]
    ax.add_collection(coll)
    lo, hi = frame.box_lo_m * UM, frame.box_hi_m * UM
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x (µm)")
    ax.set_ylabel("y, distance from the cathode (µm)")
    if marks:
        dep = find_deposit(frame, settings)
        if dep.count:
            ax.axhline((frame.cathode_y_m + dep.front_mean_m) * UM, color="k", lw=0.8, ls=":")
            if dep.band_hi_m > dep.band_lo_m:
                for y in (dep.band_lo_m, dep.band_hi_m):
                    ax.axhline(y * UM, color="k", lw=0.8, ls="--")
            handles += [Line2D([], [], color="k", ls=":", lw=0.8, label="mean front"),
                        Line2D([], [], color="k", ls="--", lw=0.8, label="deposit band")]
    return mappable, handles


def plot_snapshots(frames, path, coloring: str = "psi6", titles=None, classifier=None, settings=None,
                   neighbors: str = "voronoi", panel_width_in: float = 3.6):
    """One panel per frame side by side (e.g. the stable / flocculated / coagulated states); PNG/PDF."""
    frames = list(frames)
    if not frames:
        raise InputError("frames", 0, "at least one frame")
    aspect = max(float(f.box_length_m[1] / f.box_length_m[0]) for f in frames)
    fig = new_figure(panel_width_in * len(frames) + 1.2, min(panel_width_in * aspect + 1.0, 12.0),
                     layout="constrained")
    axes = [fig.add_subplot(1, len(frames), k + 1) for k in range(len(frames))]
    mappable = None
    handles = {}
    for k, (ax, f) in enumerate(zip(axes, frames)):
        m, hs = draw_frame(ax, f, coloring, classifier, settings, neighbors)
        handles.update({h.get_label(): h for h in hs})
        mappable = m or mappable
        t = "" if f.time_s is None else f", t = {f.time_s:.3g} s"
        ax.set_title((titles[k] if titles else f"frame {f.index}") + t, fontsize=9)
        if k:
            ax.set_ylabel("")
    if mappable is not None:
        label = {"psi6": "|ψ$_6$| (local)" if frames[0].dimension == 2 else "q$_6$ (local)",
                 "density": "local packing density (Laguerre)"}[coloring]
        fig.colorbar(mappable, ax=axes, label=label, shrink=0.8)
    if handles:
        fig.legend(handles=list(handles.values()), fontsize=7, loc="outside lower center",
                   ncol=min(len(handles), 2 + len(frames)))
    return save(fig, path)
