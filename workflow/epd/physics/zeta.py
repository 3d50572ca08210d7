"""Zeta potential as a function of pH, read from data (paper Fig. 1).

The curve is data, not code: a CSV of (pH, zeta_mV) points, interpolated monotonically
(PCHIP, no overshoot between points) and held constant outside the data.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from ..errors import InputError
from .pchip import Pchip

# package data (epd/data), so that an installed wheel has it; potentials/ holds the same file for readers
# of the repository (tests/physics/test_zeta.py keeps the two identical)
DEFAULT_ZETA_CSV = resources.files("epd") / "data" / "zeta_ZrO2_paper_fig1.csv"


@dataclass(frozen=True)
class ZetaCurve:
    """zeta(pH) in volts from tabulated points.

    Parameters
    ----------
    pH : increasing array of pH values (at least 2)
    zeta_V : zeta potential at those pH, V
    source : where the points came from (for reports)
    """

    pH: np.ndarray
    zeta_V: np.ndarray
    source: str = "inline"
    _interp: Pchip = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        ph = np.asarray(self.pH, dtype=float)
        z = np.asarray(self.zeta_V, dtype=float)
        if ph.ndim != 1 or ph.size < 2 or ph.shape != z.shape:
            raise InputError("zeta_curve", f"{ph.size} points", "at least 2 (pH, zeta) pairs of equal length")
        if not np.all(np.diff(ph) > 0):
            raise InputError("zeta_curve.pH", ph.tolist(), "strictly increasing pH values")
        if not (np.all(np.isfinite(z)) and np.all(np.abs(z) <= 0.3)):
            raise InputError("zeta_curve.zeta_mV", (z * 1e3).tolist(), "finite values within +-300 mV")
        object.__setattr__(self, "pH", ph)
        object.__setattr__(self, "zeta_V", z)
        object.__setattr__(self, "_interp", Pchip(ph, z))

    @classmethod
    def from_csv(cls, path) -> ZetaCurve:
        """Read a CSV with header ``pH,zeta_mV`` (lines starting with # are comments)."""
        path = Path(path)
        if not path.is_file():
            raise InputError("zeta_curve", str(path), "an existing CSV file with columns pH,zeta_mV")
        with path.open(newline="") as fh:
            rows = [r for r in csv.reader(line for line in fh if line.strip() and not line.lstrip().startswith("#"))]
        header, data = rows[0], rows[1:]
        if [h.strip() for h in header] != ["pH", "zeta_mV"]:
            raise InputError(f"{path}: header", ",".join(header), "exactly 'pH,zeta_mV'")
        try:
            arr = np.array([[float(a), float(b)] for a, b in data])
        except ValueError as exc:
            raise InputError(f"{path}: data", str(exc), "numbers in both columns") from None
        return cls(arr[:, 0], arr[:, 1] * 1e-3, source=str(path))

    @classmethod
    def default(cls) -> ZetaCurve:
        """The paper's ZrO2 curve (epd/data/zeta_ZrO2_paper_fig1.csv, a copy of potentials/'s)."""
        with resources.as_file(DEFAULT_ZETA_CSV) as path:
            return cls.from_csv(path)

    def __call__(self, pH):
        """zeta in V at the given pH (array); constant outside the tabulated range."""
        ph = np.clip(np.asarray(pH, dtype=float), self.pH[0], self.pH[-1])
        return self._interp(ph)

    @property
    def iep_pH(self) -> float | None:
        """Isoelectric point (pH where zeta = 0), None if the curve never changes sign."""
        from scipy.optimize import brentq

        z = self.zeta_V
        idx = np.nonzero(np.sign(z[:-1]) * np.sign(z[1:]) <= 0)[0]
        if idx.size == 0:
            return None
        i = int(idx[0])
        if z[i] == 0.0:
            return float(self.pH[i])
        return float(brentq(lambda p: float(self(p)), self.pH[i], self.pH[i + 1], xtol=1e-12))
