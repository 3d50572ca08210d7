"""Shared helpers of the analysis figures: a pyplot-free Figure and saving by file extension.

Matplotlib's object API with the Agg canvas (PNG) or the PDF canvas, chosen by the extension of
the output path; no global backend switch, no pyplot state.
"""

from __future__ import annotations

from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.backends.backend_pdf import FigureCanvasPdf
from matplotlib.figure import Figure

from ..errors import InputError

CANVASES = {".png": FigureCanvasAgg, ".pdf": FigureCanvasPdf}
#: colours of the bond kinds (none, secondary, primary)
BOND_COLORS = {"none": "0.75", "secondary": "tab:blue", "primary": "tab:red"}
STATE_MARKERS = {"stable": "o", "flocculated": "^", "coagulated": "s", "undetermined": "x"}


def check_path(path, formats=tuple(CANVASES)) -> Path:
    path = Path(path)
    if path.suffix.lower() not in formats:
        raise InputError("output", str(path), f"a file name ending in {' or '.join(formats)}")
    return path


def new_figure(width_in: float = 6.4, height_in: float = 4.4, dpi: int = 120, layout: str | None = None) -> Figure:
    """A Figure on an Agg canvas; ``layout="constrained"`` for multi-panel figures with colour bars."""
    fig = Figure(figsize=(width_in, height_in), dpi=dpi, layout=layout)
    FigureCanvasAgg(fig)
    return fig


def save(fig: Figure, path) -> Path:
    """Save ``fig`` as PNG or PDF by the extension of ``path``; returns the path."""
    path = check_path(path)
    CANVASES[path.suffix.lower()](fig)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    return path
