"""pH profiles in front of the cathode, pH(x) at several times (like the paper's Fig. 2).

Uses matplotlib's object API with the Agg canvas (no pyplot, no global backend switch).
The output format follows the file extension: .png or .pdf.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.backends.backend_pdf import FigureCanvasPdf
from matplotlib.figure import Figure

from ..errors import InputError
from ..physics.electrochem import CathodeConditions, local_state, nernst_layer_thickness_m
from .common import atomic_write

FORMATS = {".png": FigureCanvasAgg, ".pdf": FigureCanvasPdf}
DEFAULT_TIMES_S = (0.1, 0.5, 1.0, 2.0)


def plot_ph_profiles(
    conditions: CathodeConditions,
    times_s,
    x_max_m: float,
    path,
    points: int = 400,
    reference_pH: float | None = None,
    reference_label: str = "IEP",
) -> Path:
    """Draw pH(x) for each time in ``times_s`` (s) over 0..``x_max_m`` (m) and save to ``path``.

    The Nernst-layer thickness delta_N(t) (Eq. 12) of each curve is marked. ``reference_pH`` draws a
    horizontal line (e.g. the IEP). Returns the written path.
    """
    path = Path(path)
    canvas_cls = FORMATS.get(path.suffix.lower())
    if canvas_cls is None:
        raise InputError("plot", str(path), "a file name ending in .png or .pdf")
    times = sorted({float(t) for t in times_s})
    x = np.linspace(0.0, float(x_max_m), int(points))

    fig = Figure(figsize=(6.4, 4.4), dpi=120)
    canvas_cls(fig)
    ax = fig.add_subplot(1, 1, 1)
    for t in times:
        ph = local_state(conditions, x, t).pH
        (line,) = ax.plot(x * 1e6, ph, label=f"t = {t:g} s")
        dn = float(nernst_layer_thickness_m(t, conditions.D_profile))
        if 0.0 < dn <= x_max_m:
            ax.axvline(dn * 1e6, color=line.get_color(), lw=0.6, ls=":")
    if reference_pH is not None:
        ax.axhline(reference_pH, color="0.4", lw=0.8, ls="--", label=f"{reference_label} (pH {reference_pH:g})")
    ax.set_xlabel("distance from cathode x (µm)")
    ax.set_ylabel("pH")
    ax.set_xlim(0.0, float(x_max_m) * 1e6)
    c = conditions
    ax.set_title(
        f"pH$_0$ {c.ph0:g}, j = {c.current_density_mA_cm2:g} mA/cm², Mg(OH)$_2$ {c.mg_mol_m3:g} mmol/l\n"
        f"closure: {c.closure}, profile: {c.profile} (dotted: Nernst layer δ$_N$)",
        fontsize=9,
    )
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    return atomic_write(path, lambda tmp: fig.savefig(tmp, format=path.suffix.lower()[1:]))
