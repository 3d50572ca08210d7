"""Phase diagram of a campaign in the style of the paper's Fig. 4 (state and coagulation time over two axes).

Symbol = the suspension state of the point (majority of its replicas; stable o, flocculated ^,
coagulated s, undetermined x, as :data:`epd.plotting.common.STATE_MARKERS`), fill colour = the t_c class of the
median t_c of the replicas (< 10 s, < 30 s, > 30 s; hollow when t_c was not reached within the
run). A point whose replicas disagree on the state gets a dashed edge and the share of the
majority written beside it (e.g. ``2/3``). Input: the aggregate table (epd.campaign.table).
"""

from __future__ import annotations

from matplotlib.lines import Line2D

from ..campaign.table import STATES, TC_CLASSES, TC_NOT_REACHED, summarise
from .common import STATE_MARKERS, new_figure, save

#: fill colours of the t_c classes (fast = dark, as the paper's shading)
TC_COLORS = {TC_CLASSES[0][1]: "tab:red", TC_CLASSES[1][1]: "tab:orange", TC_CLASSES[2][1]: "gold",
             TC_NOT_REACHED: "none"}


def _label(key: str) -> str:
    names = {"suspension.mg_mM": "Mg(OH)$_2$ concentration (mmol/l)", "suspension.ph0": "initial pH",
             "process.current_density_mA_cm2": "current density (mA/cm$^2$)",
             "domain.suspension.fraction": "particle area fraction"}
    return names.get(key, key)


def plot_phase_diagram(rows, axes: list[str], path, title: str | None = None, xlog: bool | None = None,
                       ylog: bool | None = None, decorate=None):
    """Draw the diagram of the table rows (one per run) over ``axes[0]`` (x) and ``axes[1]`` (y; optional).

    ``xlog``/``ylog``: logarithmic axes (default: when the values span more than a factor 20).
    ``decorate(ax)``: draws more on the axes before saving (the report marks the paper's boundaries).
    Returns the per-point summary that was drawn (epd.campaign.table.summarise).
    """
    pts = summarise(rows, axes)
    xkey = axes[0]
    ykey = axes[1] if len(axes) > 1 else None
    fig = new_figure(6.4, 4.8)
    ax = fig.add_subplot(1, 1, 1)
    for p in pts:
        x = p[xkey]
        y = p[ykey] if ykey else 0.0
        color = TC_COLORS[p["t_c_class"]]
        agree = p["state_agreement"] >= 1.0
        marker = STATE_MARKERS.get(p["state"], "x")
        if marker == "x":  # undetermined (fewer than 5 particles left in the suspension): a line marker
            ax.scatter([x], [y], s=90, marker=marker, color="k", linewidths=1.5, zorder=3)
        else:
            ax.scatter([x], [y], s=110, marker=marker, facecolors=color, edgecolors="k", linewidths=1.2,
                       linestyle="-" if agree else "--", zorder=3)
        if not agree:
            n = round(p["state_agreement"] * p["replicas"])
            ax.annotate(f"{n}/{p['replicas']}", (x, y), xytext=(7, 5), textcoords="offset points", fontsize=7)
    xs = [p[xkey] for p in pts]
    if xlog is None:
        xlog = min(xs) > 0 and max(xs) / min(xs) > 20
    if xlog:
        ax.set_xscale("log")
    if ykey:
        ys = [p[ykey] for p in pts]
        if ylog is None:
            ylog = min(ys) > 0 and max(ys) / min(ys) > 20
        if ylog:
            ax.set_yscale("log")
        ax.set_ylabel(_label(ykey))
    else:
        ax.set_yticks([])
    ax.set_xlabel(_label(xkey))
    ax.margins(0.08)
    ax.grid(True, alpha=0.3, zorder=0)
    shapes = [Line2D([], [], ls="", marker=STATE_MARKERS[s], mfc="none", mec="k", ms=9, label=s) for s in STATES]
    if any(p["state"] not in STATES for p in pts):
        shapes.append(Line2D([], [], ls="", marker="x", color="k", ms=8, label="undetermined\n(< 5 left in suspension)"))
    fills = [Line2D([], [], ls="", marker="o", mfc=c, mec="k", ms=9, label=lab) for lab, c in TC_COLORS.items()]
    leg = ax.legend(handles=shapes, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, title="state",
                    title_fontsize=8, frameon=False)
    ax.add_artist(leg)
    ax.legend(handles=fills, loc="lower left", bbox_to_anchor=(1.01, 0.0), fontsize=8, title="coagulation time",
              title_fontsize=8, frameon=False)
    n_runs = len(rows)
    reps = sorted({p["replicas"] for p in pts})
    ax.set_title((title + "\n" if title else "") + f"{len(pts)} points, {n_runs} runs "
                 f"({'/'.join(map(str, reps))} replica{'s' if reps != [1] else ''} each)", fontsize=9)
    if decorate is not None:
        decorate(ax)
    fig.subplots_adjust(right=0.72)
    save(fig, path)
    return pts
