"""The analysis outputs compared by tests/analysis/test_analysis_reference.py (not a test module).

``cases()`` names the dumps: the three real paper runs (tests/data/paper_runs) and two synthetic
ones written here (a polydisperse 2D deposit under a suspension with per-atom state columns, and a
3D one), so that unequal radii (Laguerre, not Voronoi) and 3D cells are covered. ``outputs()`` is
everything ``DepositAnalysis`` reports: the per-frame rows, t_c, the cluster sizes, the profiles
and the last frame's per-particle and bond tables.

The committed reference (tests/data/analysis_reference/reference.json) was computed by the
implementation before its speed-up (issue 25 item 6):

    .venv/bin/python tests/analysis/analysis_reference.py tests/data/analysis_reference/reference.json
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
PAPER = HERE.parent / "data" / "paper_runs"
A = 420e-9


def _write_synthetic(folder: Path, dimension: int) -> Path:
    sys.path.insert(0, str(HERE))
    from analysis_synthetic import hex_deposit, write_run_json

    from epd.analysis.dump import write_dump

    rng = np.random.default_rng(7)
    folder.mkdir(parents=True, exist_ok=True)
    if dimension == 2:
        dep, lx = hex_deposit(nx=16, ny=8, gap=0.1 * A)
        ly = 50 * A
        dep = dep + rng.normal(0, 0.03 * A, dep.shape)
        rad = np.where(np.arange(dep.shape[0]) % 5 == 2, 0.8 * A, A)  # every fifth particle smaller
        n_s = 120
        susp = np.column_stack([rng.uniform(0, lx, n_s), rng.uniform(20 * A, ly - A, n_s)])
        pos0 = np.vstack([dep, susp])
        radii = np.r_[rad, np.full(n_s, A)]
        lo, hi = [0, 0, -A], [lx, ly, A]
    else:
        lx = lz = 12.6 * A
        ly = 24 * A
        m = 6 * 6 * 5
        grid = np.stack(np.meshgrid(np.arange(6), np.arange(5), np.arange(6), indexing="ij"), -1).reshape(-1, 3)
        dep = (grid[:m] + 0.5) * np.array([lx / 6, 2.05 * A, lz / 6]) + rng.normal(0, 0.05 * A, (m, 3))
        dep[:, 1] += 0.05 * A
        n_s = 60
        susp = np.column_stack([rng.uniform(0, lx, n_s), rng.uniform(13 * A, ly - A, n_s), rng.uniform(0, lz, n_s)])
        pos0 = np.vstack([dep, susp])
        radii = np.full(pos0.shape[0], A)
        lo, hi = [0, 0, 0], [lx, ly, lz]
    write_run_json(folder, dimension=dimension, zeta_V=0.012, debye_length_m=5e-9)
    n = pos0.shape[0]

    def frames():
        for k in range(3):
            p = pos0.copy()
            p[:, 1] -= np.where(p[:, 1] > 12 * A, 1.5 * A * k, 0.0)
            p[:, 0] = (p[:, 0] + rng.normal(0, 0.02 * A, n)) % lx
            ph = 4.0 + 0.5 * k * np.exp(-p[:, 1] / (10 * A))
            yield 1000 * k, p, radii, {"d_pH": ph, "d_zeta_V": 0.012 - 0.004 * (ph - 4.0),
                                       "d_kappa_per_m": np.full(n, 2e8)}

    return write_dump(folder / "dump.lammpstrj", frames(), lo, hi)


def cases(tmp: Path) -> dict:
    out = {name: PAPER / name / "dump.lammpstrj" for name in ("paper_stable", "paper_flocculated", "paper_coagulated")}
    out["synthetic_2d_polydisperse"] = _write_synthetic(tmp / "poly2d", 2)
    out["synthetic_3d"] = _write_synthetic(tmp / "d3", 3)
    return out


def _arr(v):
    v = np.asarray(v)
    if np.iscomplexobj(v):
        return {"re": _arr(v.real), "im": _arr(v.imag)}
    if v.dtype == object:
        return [None if x is None else str(x) for x in v.tolist()]
    return [None if not np.isfinite(x) else float(x) for x in v.astype(float).ravel().tolist()]


def outputs(path) -> dict:
    from epd.analysis import DepositAnalysis

    a = DepositAnalysis(str(path)).run()
    p = a.profiles.results
    b = a.clusters.results.last_bonds
    sel = np.lexsort((b.j, b.i))
    return {
        "rows": json.loads(json.dumps(a.to_dict()["frames"])),
        "t_c_s": a.t_c_s, "t_c_step": a.state.results.t_c_step,
        "sizes": {str(k): v for k, v in a.clusters.results.size_distribution.items()},
        "profiles": {q: _arr(p[q]) for q in a.profiles.QUANTITIES},
        "particles": {
            "local_density": _arr(a.packing.results.last_local_density),
            "in_band": _arr(a.packing.results.last_mask),
            "order": _arr(a.order.results.last_particle_order),
            "coordination": _arr(a.order.results.last_coordination),
            "in_deposit": _arr(a.deposit.results.last_mask),
            "cluster": _arr(a.clusters.results.last_labels),
        },
        "bonds": {"i": _arr(b.i[sel]), "j": _arr(b.j[sel]), "h_m": _arr(b.h_m[sel]),
                  "energy_kT": _arr(b.energy_kT[sel]), "kind": _arr(b.kind[sel])},
    }


def main(out_path: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        ref = {name: outputs(path) for name, path in cases(Path(tmp)).items()}
    Path(out_path).write_text(json.dumps(ref, separators=(",", ":")) + "\n")


if __name__ == "__main__":
    main(sys.argv[1])
