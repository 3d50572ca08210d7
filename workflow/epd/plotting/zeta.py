"""Zeta potential against pH (the paper's Fig. 1) from a :class:`~epd.physics.zeta.ZetaCurve`."""

from __future__ import annotations

import numpy as np

from .common import new_figure, save


def plot_zeta(curve, path, ph_min: float = 2.0, ph_max: float = 10.0, points: int = 400):
    """Draw zeta(pH) (mV) with the tabulated points and the isoelectric point; save PNG/PDF to ``path``."""
    ph = np.linspace(ph_min, ph_max, int(points))
    fig = new_figure(5.6, 4.0)
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(ph, curve(ph) * 1e3, color="tab:blue", lw=1.6, label="PCHIP, constant outside the data")
    inside = (curve.pH >= ph_min) & (curve.pH <= ph_max)
    ax.plot(curve.pH[inside], curve.zeta_V[inside] * 1e3, "o", color="tab:blue", ms=4, label="data points")
    ax.axhline(0.0, color="0.3", lw=0.6)
    iep = curve.iep_pH
    if iep is not None:
        ax.axvline(iep, color="0.4", lw=0.8, ls="--", label=f"IEP pH {iep:.2f}")
    ax.set_xlabel("pH")
    ax.set_ylabel("zeta potential ζ (mV)")
    ax.set_xlim(ph_min, ph_max)
    ax.set_title("Zeta potential of ZrO$_2$ (paper Fig. 1)", fontsize=10)
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return save(fig, path)
