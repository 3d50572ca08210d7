"""Why a run failed: LAMMPS' message and the last good state turned into the likely cause.

``diagnose`` is pure (arrays in, one sentence out); the driver gathers the states (tag, x, radius, f)
over the ranks and calls it on every failure. ``INSTABILITY`` lists the LAMMPS messages that mean the
dynamics blew up (then the cause is diagnosed); any other LAMMPS error points at log.lammps.
"""

from __future__ import annotations

import math

import numpy as np

INSTABILITY = (
    "lost atoms",
    "non-numeric",
    "out of range atoms",
    "too many neighbor",
    "neighbor list overflow",
    "invalid bin",
    "too many atoms",
    "not a number",
    "non-finite",
    "wall surface",
    "table inner cutoff",
)


def lammps_message(exc: BaseException) -> str:
    """LAMMPS' error text on one line, without the ``ERROR:`` prefix."""
    msg = " ".join(str(exc).split())
    return msg.removeprefix("ERROR: ").removeprefix("ERROR on proc 0: ")


def diagnose(*, dt_s: float, limit_s: float | None, good, initial, now, box, first_chunk: bool,
             message: str = "", dt_origin: str = "") -> str:
    """The likely cause of a failure, from the deck's limits, LAMMPS' message and the last good state.

    In this order: a time step over the deck's smallest limit (``deck.dt_limit_s`` when the
    deck provides it; ``dt_origin`` says which setting chose it, e.g. the preset); a particle at or behind the cathode wall (LAMMPS' wall error, or lost
    particles that were at or heading for y = 0); particles overlapping in the initial
    configuration (failure in the first chunk); otherwise a time step too large for the
    stiffest interaction.
    """
    dt = dt_s
    limit = limit_s if limit_s is not None and math.isfinite(limit_s) else None
    if limit is not None and dt > limit:
        origin = f" ({dt_origin})" if dt_origin else ""
        return (
            f"time step too large for the stiffest interaction: limit {limit:.3g} s, "
            f"dt = {dt:.3g} s{origin} = {dt / limit:.3g} x the limit; try {0.5 * limit:.3g} s "
            "(numerics.dt_safety 0.5 or numerics.preset accurate)"
        )
    cathode = (
        "particles rammed into the cathode (y = 0): the field is too strong for the contact "
        "softening; lower the current density or the time step, or stiffen the contact/wall"
    )
    low = message.lower()
    if "wall" in low and ("inside" in low or "surface" in low):
        return cathode
    if "table inner cutoff" in low:
        return ("two particles came closer than the pair table's inner cutoff: overlapping particles or "
                f"a time step too large for the contact (dt = {dt:.3g} s); lower h_min or the time step")
    if initial is not None and first_chunk:
        pair = worst_overlap(initial[1], initial[2], box)
        if pair is not None and pair[2] > 0.5:
            i, j, frac = pair
            return (
                f"particles overlap in the initial configuration (ids {int(initial[0][i])} and "
                f"{int(initial[0][j])} overlap by {100 * frac:.0f} % of the smaller radius): "
                "place them apart or soften the contact"
            )
    if good is not None:
        tag_g, x_g, r_g, f_g = good
        ylo = box[0][1]
        lost = np.ones(len(tag_g), bool)
        if now is not None:
            tag_n, x_n, _, _ = now
            finite = np.isfinite(x_n).all(axis=1)
            ok = tag_n[finite & (x_n[:, 1] >= ylo)]
            lost = ~np.isin(tag_g, ok)
        if lost.any():
            near = x_g[lost, 1] < ylo + 2.5 * r_g[lost]
            fy, fx = f_g[lost, 1], np.abs(f_g[lost, 0])
            heading = (fy < 0) & (-fy > 2.0 * fx)
            if near.mean() > 0.5 or heading.mean() > 0.8:
                return cathode
    base = "time step too large for the contact stiffness or the DLVO well"
    if limit is not None:
        return f"{base}: limit {limit:.3g} s, dt = {dt:.3g} s; try {0.5 * min(dt, limit):.3g} s"
    return f"{base} (dt = {dt:.3g} s): try {dt / 10:.3g} s"



def worst_overlap(x, r, box):
    """(i, j, overlap / smaller radius) of the most overlapping pair, or None (periodic axes honoured)."""
    from scipy.spatial import cKDTree  # scipy only when a run failed

    if len(x) < 2:
        return None
    lo, hi, periodic = box
    span = hi - lo
    pts = np.array(x, float) - lo
    size = np.where(periodic, span, 4.0 * np.maximum(span, 1.0) + 4.0 * np.ptp(pts, axis=0))
    pts = np.where(periodic, np.mod(pts, span), pts - pts.min(axis=0) + 1.0)
    try:
        tree = cKDTree(pts, boxsize=size)
    except ValueError:
        tree = cKDTree(pts)
    pairs = tree.query_pairs(2.0 * float(np.max(r)), output_type="ndarray")
    if len(pairs) == 0:
        return None
    d = pts[pairs[:, 0]] - pts[pairs[:, 1]]
    d = np.where(periodic, d - span * np.round(d / np.where(span > 0, span, 1.0)), d)
    dist = np.linalg.norm(d, axis=1)
    ri, rj = r[pairs[:, 0]], r[pairs[:, 1]]
    frac = (ri + rj - dist) / np.minimum(ri, rj)
    k = int(np.argmax(frac))
    if frac[k] <= 0:
        return None
    return int(pairs[k, 0]), int(pairs[k, 1]), float(frac[k])
