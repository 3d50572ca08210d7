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
#: marker of each suspension state in the phase diagrams
STATE_MARKERS = {"stable": "o", "flocculated": "^", "coagulated": "s", "undetermined": "x", "unknown": "."}


def check_path(path, formats=tuple(CANVASES)) -> Path:
    path = Path(path)
    if path.suffix.lower() not in formats:
        raise InputError("output", str(path), f"a file name ending in {' or '.join(formats)}")
    return path


def check_output_file(path, formats=tuple(CANVASES)) -> Path:
    """``path`` has a known extension, is not a folder or device, and its folder is (or can be
    made) writable: checked before anything is computed (InputError)."""
    import os

    path = check_path(path, formats)
    if path.exists() and not path.is_file():
        raise InputError("output", str(path), "a file path (it is a folder or a device)")
    anc = path.parent
    while not anc.exists():
        anc = anc.parent
    if not anc.is_dir():
        raise InputError("output", str(path), f"a path in a folder ({str(anc)!r} is a file)")
    if not os.access(anc, os.W_OK | os.X_OK):
        raise InputError("output", str(path), f"a path in a writable folder ({str(anc)!r} is read-only)")
    if anc != path.parent:  # a folder that cannot be created (read-only or virtual file system): say so now
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError("output", str(path), f"a path in a folder that can be created ({exc.strerror})") from None
    return path


def atomic_write(path, write) -> Path:
    """``write(tmp_path)`` then rename onto ``path``: an existing file is replaced whole or not at
    all (a full disk or a failure leaves it as it was, and no temporary file behind)."""
    import os

    path = Path(path)
    tmp = path.with_name(f".{path.stem}.tmp{os.getpid()}{path.suffix}")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write(tmp)
        os.replace(tmp, path)
    except OSError as exc:
        raise InputError("output", str(path), f"a writable path ({exc.strerror or exc})") from None
    finally:
        if tmp.exists():
            tmp.unlink()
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
    return atomic_write(path, lambda tmp: fig.savefig(tmp, format=path.suffix.lower()[1:]))
