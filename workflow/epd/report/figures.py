"""The report's figures: Fig. 3 packings and bars, Fig. 4 diagrams with the paper's boundaries, comparisons.

Each function draws from run summaries (and, for the packings, the runs' final dump frames) and
returns the path written, or None with a reason when there is nothing to draw (e.g. no dump).
"""

from __future__ import annotations

import statistics
from pathlib import Path

from ..plotting.common import new_figure, save
from .numbers import resolve


def _mean_std(runs, quantity, scale=1.0):
    xs = [scale * v for v in (resolve(r, quantity) for r in runs) if isinstance(v, (int, float))]
    if not xs:
        return None, None
    return statistics.fmean(xs), (statistics.stdev(xs) if len(xs) > 1 else 0.0)


def replica_bars(groups: list[tuple[str, list[dict]]], path, quantities: list[tuple[str, str, float]],
                 paper: dict[str, float] | None = None, title: str = "", reference: tuple[str, float] | None = None):
    """One panel per quantity (path, axis label, scale): mean +- std over the replicas of each group.

    ``paper``: group label -> the paper's value, drawn as a red bar mark on the first panel;
    ``reference``: (label, value) drawn as a horizontal line on the first panel.
    """
    fig = new_figure(3.4 * len(quantities) + 0.6, 3.6, layout="constrained")
    labels = [g for g, _ in groups]
    for k, (q, ylabel, scale) in enumerate(quantities):
        ax = fig.add_subplot(1, len(quantities), k + 1)
        for i, (_, runs) in enumerate(groups):
            m, s = _mean_std(runs, q, scale)
            if m is not None:
                ax.bar(i, m, yerr=s, color="0.75", edgecolor="k", capsize=4, zorder=2)
                xs = [scale * v for v in (resolve(r, q) for r in runs) if isinstance(v, (int, float))]
                ax.scatter([i] * len(xs), xs, s=12, color="k", zorder=3)
            else:
                ax.text(i, 0.02, "not\nmeasured", ha="center", va="bottom", fontsize=7, transform=ax.get_xaxis_transform())
        if k == 0 and paper:
            for i, lab in enumerate(labels):
                if lab in paper:
                    ax.plot([i - 0.4, i + 0.4], [paper[lab]] * 2, color="tab:red", lw=2, zorder=4,
                            label="paper" if i == 0 else None)
            ax.legend(fontsize=7, loc="upper left")
        if k == 0 and reference:
            ax.axhline(reference[1], color="tab:blue", ls="--", lw=1, label=reference[0])
            ax.legend(fontsize=7, loc="upper left")
        ax.set_xlim(-0.6, len(labels) - 0.4)
        ax.set_ylim(bottom=0.0)
        ax.set_xticks(range(len(labels)), labels, fontsize=8, rotation=20 if len(labels) > 3 else 0)
        ax.set_ylabel(ylabel)
        ax.grid(True, axis="y", alpha=0.3, zorder=0)
    if title:
        fig.suptitle(title, fontsize=9)
    return save(fig, path)


def packings(groups: list[tuple[str, dict]], path, root: Path):
    """The final frame of one run per group side by side (coloured by local order), as the paper's Fig. 3."""
    from ..analysis.dump import DumpTrajectory
    from ..plotting.snapshot import plot_snapshots

    frames, titles = [], []
    for label, s in groups:
        folder = root / s["run_folder"]
        dump = folder / "dump.lammpstrj"
        if not dump.is_file():
            return None, f"no dump in {s['run_folder']}"
        traj = DumpTrajectory(dump, run_json=folder / "run.json")
        if len(traj) == 0:
            return None, f"no readable frame in {dump}"
        frames.append(traj.read(len(traj) - 1))
        titles.append(f"{label} (seed {s['seed']})")
    return plot_snapshots(frames, path, "psi6", titles=titles), None


def phase_diagram(rows: list[dict], axes: list[str], path, title: str, marks: list[tuple[float, str]],
                  xlog: bool | None = None, ylog: bool | None = None):
    """epd.plotting.phase_diagram with the paper's stated boundaries as dashed vertical lines."""
    from ..plotting.phase_diagram import plot_phase_diagram

    def decorate(ax):
        for k, (x, label) in enumerate(marks):
            ax.axvline(x, color="tab:purple", ls="--", lw=1.0, zorder=1)
            ax.annotate(label, (x, 1.0), xycoords=("data", "axes fraction"), xytext=(2, -4 - 9 * (k % 3)),
                        textcoords="offset points", fontsize=6, color="tab:purple", va="top")

    plot_phase_diagram(rows, axes, path, title=title, xlog=xlog, ylog=ylog, decorate=decorate)
    return Path(path)
