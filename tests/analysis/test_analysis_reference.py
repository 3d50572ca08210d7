"""The analysis gives today's numbers: every output of DepositAnalysis against a reference computed by the
implementation before its speed-up (tests/data/analysis_reference/reference.json, see analysis_reference.py),
on the three real paper runs and on a polydisperse 2D and a 3D synthetic dump.

Tolerances: integers, states, bond pairs and kinds, cluster labels exactly; floats to 1e-9 relative plus
1e-9 of the largest value of the same quantity (the cells are the same, summed in another order).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import analysis_reference as R  # noqa: E402

REFERENCE = json.loads((HERE.parent / "data" / "analysis_reference" / "reference.json").read_text())


@pytest.fixture(scope="module")
def dumps(tmp_path_factory):
    return R.cases(tmp_path_factory.mktemp("reference"))


def _close(got, want, where):
    if isinstance(want, dict):
        assert set(got) == set(want), where
        for k in want:
            _close(got[k], want[k], f"{where}.{k}")
        return
    if isinstance(want, list) and want and all(isinstance(x, (int, float)) or x is None for x in want):
        g = np.array([np.nan if x is None else x for x in got], dtype=float)
        w = np.array([np.nan if x is None else x for x in want], dtype=float)
        assert g.shape == w.shape, where
        assert np.array_equal(np.isnan(g), np.isnan(w)), f"{where}: NaN at other places"
        ok = ~np.isnan(w)
        scale = float(np.max(np.abs(w[ok]))) if ok.any() else 0.0
        bad = np.abs(g[ok] - w[ok]) > 1e-9 * np.abs(w[ok]) + 1e-9 * scale
        assert not bad.any(), f"{where}: {int(bad.sum())} values differ, first {g[ok][bad][:3]} vs {w[ok][bad][:3]}"
        return
    if isinstance(want, list):
        assert len(got) == len(want), where
        for k, (g, w) in enumerate(zip(got, want)):
            _close(g, w, f"{where}[{k}]")
        return
    if isinstance(want, float) and isinstance(got, (int, float)):
        assert got == pytest.approx(want, rel=1e-9, abs=1e-12), where
        return
    assert got == want, where


@pytest.mark.parametrize("tiles", [None, 60], ids=["default", "tiles-of-60"])
@pytest.mark.parametrize("case", sorted(REFERENCE))
def test_analysis_gives_the_reference_numbers(case, tiles, dumps, monkeypatch):
    """``tiles``: the Laguerre triangulation also in tiles of 60 points (the dumps here are below the default)."""
    if tiles is not None:
        from epd.analysis import laguerre

        monkeypatch.setattr(laguerre, "TILE_POINTS", tiles)
    got = json.loads(json.dumps(R.outputs(dumps[case])))
    want = REFERENCE[case]
    for exact in ("bonds", "particles"):
        for key in ("i", "j", "kind", "cluster", "in_band", "in_deposit", "coordination"):
            if key in want[exact]:
                assert got[exact][key] == want[exact][key], f"{case}.{exact}.{key}"
    _close(got, want, case)
