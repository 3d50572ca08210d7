"""epd.physics.pchip (numpy PCHIP) against scipy.interpolate.PchipInterpolator, and what `epd deck` imports."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

from epd.physics.pchip import Pchip
from epd.physics.zeta import ZetaCurve


def _cases():
    rng = np.random.default_rng(1)
    for k in range(400):
        n = int(rng.integers(2, 25))
        x = np.cumsum(rng.uniform(0.01, 2.0, n)) - 3.0
        y = [rng.normal(size=n),                                # sign changes
             np.cumsum(rng.uniform(0.0, 1.0, n)),               # monotone, with flat runs possible
             np.round(rng.normal(size=n)),                      # plateaus (zero slopes)
             1e-3 * rng.normal(size=n) + 0.05][k % 4]           # zeta-sized values
        yield x, y


def test_pchip_equals_scipy_to_1e_12():
    worst, differing, total = 0.0, 0, 0
    rng = np.random.default_rng(2)
    for x, y in _cases():
        xq = np.concatenate([rng.uniform(x[0], x[-1], 300), x, [x[0] - 1.0, x[-1] + 1.0, np.nan]])
        ref = PchipInterpolator(x, y, extrapolate=False)(xq)
        got = Pchip(x, y)(xq)
        assert np.array_equal(np.isnan(ref), np.isnan(got))  # NaN outside [x0, xn] and for NaN, like scipy
        ok = ~np.isnan(ref)
        worst = max(worst, float(np.max(np.abs(got[ok] - ref[ok]) / np.maximum(1.0, np.abs(ref[ok])))))
        differing += int(np.count_nonzero(got[ok] != ref[ok]))
        total += int(ok.sum())
    print(f"worst relative difference {worst:.3g}; {differing} of {total} values not bit-identical")
    assert worst <= 1e-12


def test_zeta_curve_is_the_scipy_pchip_of_the_paper_points():
    z = ZetaCurve.default()
    ph = np.linspace(z.pH[0] - 1, z.pH[-1] + 1, 20001)
    ref = PchipInterpolator(z.pH, z.zeta_V, extrapolate=False)(np.clip(ph, z.pH[0], z.pH[-1]))
    assert np.max(np.abs(z(ph) - ref)) <= 1e-12 * np.max(np.abs(z.zeta_V))


def test_pchip_refuses_bad_knots():
    for x, y in (([0.0], [1.0]), ([0.0, 0.0], [1.0, 2.0]), ([0.0, 1.0], [1.0])):
        with pytest.raises(ValueError):
            Pchip(x, y)


def test_epd_deck_imports_neither_scipy_interpolate_nor_matplotlib(tmp_path):
    code = ("import sys; from epd.cli import main; rc = main(['deck', 'two_particles', '-o', sys.argv[1]]); "
            "print(rc, 'scipy.interpolate' in sys.modules, 'matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code, str(tmp_path / "d")], capture_output=True, text=True, check=True)
    assert out.stdout.split()[-3:] == ["0", "False", "False"], out.stdout + out.stderr
