"""All analyses in one pass (epd.analysis.pipeline): 2D and 3D, frames from arrays, JSON safety."""

import json

import numpy as np
import pytest
from analysis_synthetic import A, fcc, hex_deposit

from epd.analysis import DepositAnalysis, Frame, Interaction, Region
from epd.analysis.dump import write_dump
from epd.analysis.pipeline import FRAME_KEYS


def test_3d_fcc_deposit(tmp_path):
    p, L = fcc(4, 5, 4)
    write_dump(tmp_path / "d.lammpstrj", [(0, p, A, None), (10, p, A, None)], [0, 0, 0], [L[0], L[1] + 8 * A, L[2]])
    a = DepositAnalysis(tmp_path / "d.lammpstrj", cathode="ylo").run()
    fin = a.final
    assert fin["psi6"] is None and abs(fin["q6"] - 0.5745) < 1e-3
    assert abs(fin["packing_density"] - np.pi / (3 * np.sqrt(2))) < 1e-4
    assert fin["deposit_count"] == len(p) and fin["coordination_mean"] == pytest.approx(12.0)
    json.dumps(a.to_dict(), allow_nan=False)


def test_frames_from_arrays_and_region():
    p, lx = hex_deposit(10, 8)
    inter = Interaction(zeta_V=0.035, kappa_per_m=1 / 38e-9, source="script")
    frames = [Frame.from_arrays(p, A, [0, 0], [lx, 30 * A], time_s=0.1 * k, step=k, index=k, interaction=inter)
              for k in range(3)]
    a = DepositAnalysis(frames, selection=Region(y_min_m=3 * A, y_max_m=10 * A)).run()
    assert [f["time_s"] for f in a.rows] == pytest.approx([0.0, 0.1, 0.2])
    assert set(FRAME_KEYS) <= set(a.final)
    assert abs(a.final["packing_density"] - 0.9069) < 0.002 and a.final["psi6"] > 0.99
    assert a.final["state"] == "undetermined" and a.t_c_s is None  # nothing ahead of the deposit


def test_nan_becomes_null(tmp_path):
    f = Frame.from_arrays(np.array([[5 * A, 20 * A], [15 * A, 25 * A]]), A, [0, 0], [20 * A, 40 * A])
    a = DepositAnalysis([f]).run()
    d = json.loads(a.to_json())
    assert d["final"]["packing_density"] is None and d["final"]["deposit_count"] == 0
    paths = a.write_tables(tmp_path / "t")
    assert {p.name for p in paths} >= {"frames.csv", "particles.csv", "analysis.json"}
