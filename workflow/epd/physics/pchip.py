"""Monotone piecewise-cubic Hermite interpolation (PCHIP, Fritsch & Carlson 1980) in numpy.

The same algorithm and the same floating-point operations as ``scipy.interpolate.PchipInterpolator``
(scipy 1.17: derivatives by the weighted harmonic mean of the neighbouring slopes, zero at a change of
sign or a flat segment, Moler's one-sided three-point ends; evaluated as the power-basis ``PPoly`` of
a cubic Hermite spline), so values agree with scipy's to rounding (tests/physics/test_pchip.py: 1e-12,
bit for bit in practice). It exists because importing scipy.interpolate costs 0.3-0.8 s of every
``epd deck`` start-up, for one curve (zeta(pH), epd.physics.zeta).
"""

from __future__ import annotations

import numpy as np


def _edge_derivative(h0, h1, m0, m1):
    """One-sided three-point derivative at an end, kept shape-preserving (Moler, pchiptx.m)."""
    d = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    if np.sign(d) != np.sign(m0):
        return 0.0
    if np.sign(m0) != np.sign(m1) and abs(d) > 3.0 * abs(m0):
        return 3.0 * m0
    return d


def pchip_derivatives(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """dy/dx at the knots ``x`` (strictly increasing, 1-D) of the PCHIP through ``y``."""
    hk = x[1:] - x[:-1]
    mk = (y[1:] - y[:-1]) / hk
    dk = np.zeros_like(y)
    if y.size == 2:  # two points: a straight line
        dk[:] = mk[0]
        return dk
    smk = np.sign(mk)
    flat = (smk[1:] != smk[:-1]) | (mk[1:] == 0) | (mk[:-1] == 0)
    w1 = 2 * hk[1:] + hk[:-1]
    w2 = hk[1:] + 2 * hk[:-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        whmean = (w1 / mk[:-1] + w2 / mk[1:]) / (w1 + w2)
    inner = np.zeros_like(whmean)
    inner[~flat] = 1.0 / whmean[~flat]
    dk[1:-1] = inner
    dk[0] = _edge_derivative(hk[0], hk[1], mk[0], mk[1])
    dk[-1] = _edge_derivative(hk[-1], hk[-2], mk[-1], mk[-2])
    return dk


class Pchip:
    """y(x) by PCHIP through the points (``x`` strictly increasing, at least 2); NaN outside [x[0], x[-1]]."""

    def __init__(self, x, y):
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if x.ndim != 1 or x.shape != y.shape or x.size < 2 or not np.all(np.diff(x) > 0):
            raise ValueError("Pchip needs 1-D x, y of equal length >= 2 with x strictly increasing")
        d = pchip_derivatives(x, y)
        dx = np.diff(x)
        slope = np.diff(y) / dx
        t = (d[:-1] + d[1:] - 2 * slope) / dx
        # power basis of each interval, highest degree first (scipy's PPoly layout)
        self.c = np.stack((t / dx, (slope - d[:-1]) / dx - t, d[:-1], y[:-1]))
        self.x = x

    def __call__(self, xq):
        xq = np.asarray(xq, dtype=float)
        x, c = self.x, self.c
        i = np.clip(np.searchsorted(x, xq, side="right") - 1, 0, x.size - 2)  # x == x[-1]: the last interval
        s = xq - x[i]
        # sum of increasing powers, in PPoly's order of operations
        z = s * s
        out = c[3, i] + c[2, i] * s
        out = out + c[1, i] * z
        out = out + c[0, i] * (z * s)
        return np.where((xq >= x[0]) & (xq <= x[-1]), out, np.nan)
