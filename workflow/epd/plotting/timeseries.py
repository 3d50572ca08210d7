"""Time series of a run from :class:`epd.analysis.DepositAnalysis`: packing density, psi6, bound fractions."""

from __future__ import annotations

import numpy as np

from .common import STATE_MARKERS, new_figure, save


def _series(frames, key):
    return np.array([np.nan if f[key] is None else f[key] for f in frames], dtype=float)


def plot_timeseries(analysis, path, title: str | None = None):
    """Packing density and psi6 (Q6), bound fractions of the zone with t_c, and the deposit size."""
    frames = analysis.rows
    t = _series(frames, "time_s")
    use_time = np.isfinite(t).all() and len(t) > 0
    x = t if use_time else np.array([f["frame"] for f in frames], dtype=float)
    order = "psi6" if frames and frames[0]["psi6"] is not None else "q6"
    fig = new_figure(6.4, 7.0)
    ax1, ax2, ax3 = (fig.add_subplot(3, 1, n) for n in (1, 2, 3))
    ax1.plot(x, _series(frames, "packing_density"), "o-", ms=3, label="packing density (deposit band)")
    ax1.plot(x, _series(frames, order), "s-", ms=3, label="ψ$_6$ (global)" if order == "psi6" else "Q$_6$")
    ax1.set_ylim(0, 1.02)
    ax1.set_ylabel("fraction / order")
    ax1.legend(fontsize=7)
    ax2.plot(x, _series(frames, "f_primary"), "o-", ms=3, color="tab:red", label="primary-bound (coagulated)")
    ax2.plot(x, _series(frames, "f_secondary"), "o-", ms=3, color="tab:blue", label="secondary-bound (flocculated)")
    tc = analysis.t_c_s
    thr = analysis.criteria.coagulated_fraction
    ax2.axhline(thr, color="0.5", lw=0.7, ls="--", label=f"t$_c$ threshold {thr:g}")
    if tc is not None and use_time:
        ax2.axvline(tc, color="tab:red", lw=0.8, ls=":", label=f"t$_c$ = {tc:.3g} s")
    for state, marker in STATE_MARKERS.items():
        sel = np.array([f["state"] == state for f in frames], dtype=bool)
        if sel.any():
            ax2.plot(x[sel], np.full(sel.sum(), 1.05), marker, ms=4, color="k", ls="none", label=state)
    ax2.set_ylim(0, 1.12)
    ax2.set_ylabel("fraction of the zone")
    ax2.legend(fontsize=6, ncol=2)
    ax3.plot(x, _series(frames, "deposit_count"), "o-", ms=3, color="tab:brown", label="deposit particles")
    ax3.set_ylabel("particles in the deposit")
    ax3.set_xlabel("time t (s)" if use_time else "frame (dt unknown)")
    for ax in (ax1, ax2, ax3):
        ax.grid(True, lw=0.3, alpha=0.5)
    ax1.set_title(title or "time series", fontsize=10)
    fig.tight_layout()
    return save(fig, path)
