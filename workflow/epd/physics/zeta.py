"""Zeta potential as a function of pH, read from data (paper Fig. 1).

The curve is data, not code: a CSV of (pH, zeta_mV) points, interpolated monotonically
(PCHIP, no overshoot between points) and held constant outside the data.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from ..errors import InputError, short
from .pchip import Pchip

# package data (epd/data), so that an installed wheel has it; potentials/ holds the same file for readers
# of the repository (tests/physics/test_zeta.py keeps the two identical)
DEFAULT_ZETA_CSV = resources.files("epd") / "data" / "zeta_ZrO2_paper_fig1.csv"
PH_RANGE = (0.0, 14.0)  # the pH of a tabulated point (aqueous suspensions)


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
            lines = [(i, line) for i, line in enumerate(fh, 1) if line.strip() and not line.lstrip().startswith("#")]
        if not lines:
            raise InputError(f"{path}: header", "", "exactly 'pH,zeta_mV' (the file has no rows)")
        rows = [(i, r) for (i, _), r in zip(lines, csv.reader(line for _, line in lines), strict=True)]
        header, data = rows[0][1], rows[1:]
        if [h.strip() for h in header] != ["pH", "zeta_mV"]:
            raise InputError(f"{path}: header", ",".join(header), "exactly 'pH,zeta_mV'")
        values = []
        for line, row in data:
            try:
                ph, zeta_mV = (float(x) for x in row) if len(row) == 2 else (None, None)
            except ValueError:
                ph = zeta_mV = None
            if ph is None or zeta_mV is None:
                raise InputError(f"{path}: line {line}", ",".join(row), f"two numbers, pH,zeta_mV (not {short(','.join(row), 40)})")
            # checked per row, so that the file and row are named (not a numpy warning in the physics later)
            if not (math.isfinite(ph) and PH_RANGE[0] <= ph <= PH_RANGE[1]):
                raise InputError(f"{path}: line {line}: pH", ph,
                                 f"a finite pH from {PH_RANGE[0]:g} to {PH_RANGE[1]:g} (not {row[0].strip()})")
            if not (math.isfinite(zeta_mV) and abs(zeta_mV) <= 300):
                raise InputError(f"{path}: line {line}: zeta_mV", zeta_mV,
                                 f"a finite zeta within +-300 mV (not {row[1].strip()})")
            values.append((ph, zeta_mV))
        arr = np.array(values, dtype=float).reshape(-1, 2)
        try:
            return cls(arr[:, 0], arr[:, 1] * 1e-3, source=str(path))
        except InputError as exc:  # too few rows, pH not increasing: name the file
            raise InputError(f"{path}: {exc.field}", exc.value, exc.allowed) from None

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
