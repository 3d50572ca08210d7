"""Profiles along y (density-gradient microstructure) from :class:`epd.analysis.Profiles` results."""

from __future__ import annotations

import numpy as np

from .common import new_figure, save

UM = 1e6


def plot_profiles(results, path, frame: int = -1, title: str | None = None):
    """Area fraction, Laguerre local density, order and coordination against y for one frame."""
    k = frame if frame >= 0 else results.area_fraction.shape[0] + frame
    y = results.y_centers_m * UM
    fig = new_figure(6.4, 7.2)
    ax1, ax2, ax3 = (fig.add_subplot(3, 1, n) for n in (1, 2, 3))
    ax1.step(y, results.area_fraction[k], where="mid", color="tab:blue", label="area fraction φ(y) (exact)")
    ax1.plot(y, results.local_density[k], "o-", ms=3, color="tab:orange", label="local density (Laguerre cells)")
    ax1.axhline(np.pi / (2 * np.sqrt(3)), color="0.5", lw=0.7, ls="--", label="hexagonal 0.907")
    ax1.set_ylabel("packing density")
    ax1.set_ylim(0, 1)
    ax1.legend(fontsize=7)
    ax2.plot(y, results.order_local[k], "o-", ms=3, color="tab:green", label="mean |ψ$_6$| (q$_6$ in 3D)")
    ax2.plot(y, results.order_global[k], "s-", ms=3, color="tab:purple", label="|mean ψ$_6$| (Q$_6$ in 3D)")
    ax2.set_ylabel("bond order")
    ax2.set_ylim(0, 1.02)
    ax2.legend(fontsize=7)
    ax3.plot(y, results.coordination[k], "o-", ms=3, color="tab:red")
    ax3.set_ylabel("coordination (contacts)")
    ax3.set_xlabel("distance from the cathode y (µm)")
    for ax in (ax1, ax2, ax3):
        ax.grid(True, lw=0.3, alpha=0.5)
        ax.set_xlim(results.y_edges_m[0] * UM, results.y_edges_m[-1] * UM)
    t = results.time_s[k]
    ax1.set_title((title or "profiles along y") + (f", t = {t:.3g} s" if np.isfinite(t) else ""), fontsize=10)
    fig.tight_layout()
    return save(fig, path)
