"""Benchmark of the dump analysis: particle-frames per second and peak memory, 10 vs 100 frames.

Writes a synthetic 2D run (a hexagonal deposit growing under a random suspension, N particles,
with the per-atom state columns d_pH d_zeta_V d_kappa_per_m) and runs the full
``DepositAnalysis`` (deposit, Laguerre packing, psi6, DLVO bonds, clusters, state, profiles) on
10 and on 100 frames. Each case runs in a fresh Python process so that its peak resident memory
(``resource.getrusage``, after the timed run) is its own; the Python-heap peak is measured with
``tracemalloc`` in a second, untimed run (tracing slows numpy-heavy code several times).
Flat memory: the 100-frame case must not need (much) more memory than the 10-frame case.

    .venv/bin/python benchmarks/bench_analysis.py [--tiny] [--out DIR] [--particles N]
"""

from __future__ import annotations

import json
import resource
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

A = 420e-9


def write_run(folder: Path, n: int, frames: int) -> Path:
    from epd.analysis.dump import write_dump

    rng = np.random.default_rng(0)
    nx = int(np.sqrt(n / 2))
    lx = nx * 2 * A
    n_dep = nx * max(1, n // (2 * nx))
    rows = []
    for k in range(n_dep):
        r, c = divmod(k, nx)
        rows.append(((c + 0.5 * (r % 2) + 0.25) * 2 * A, A + r * np.sqrt(3) * A))
    dep = np.array(rows)
    top = dep[:, 1].max() + 4 * A
    ly = top + 4.0 * (n - n_dep) * np.pi * A**2 / (0.3 * lx)
    susp0 = np.column_stack([rng.uniform(0, lx, n - n_dep), rng.uniform(top, ly - A, n - n_dep)])
    (folder / "run.json").write_text(json.dumps({
        "lammps_units": "micro", "dimension": 2, "dt_s": 1e-5,
        "interaction": {"radius_m": A, "zeta_V": 0.035, "kappa_per_m": 1e8}}))

    def gen():
        for k in range(frames):
            s = susp0.copy()
            s[:, 1] -= (s[:, 1] - top) * 0.5 * k / max(frames - 1, 1)  # the suspension compacts
            s[:, 0] = (s[:, 0] + rng.normal(0, 0.2 * A, len(s))) % lx
            pos = np.vstack([dep, s])
            y = pos[:, 1]
            ph = 4.0 + 3.0 * np.exp(-y / (20 * A)) * k / frames
            extra = {"d_pH": ph, "d_zeta_V": 0.035 - 0.01 * (ph - 4.0), "d_kappa_per_m": np.full(n, 1e8)}
            yield 1000 * k, pos, A, extra

    path = folder / "dump.lammpstrj"
    write_dump(path, gen(), [0, 0, -A], [lx, ly, A])
    return path


def case(path: str, frames: int) -> dict:
    """Time one analysis (no tracing), then repeat it under tracemalloc for the Python-heap peak."""
    import MDAnalysis  # noqa: F401  (imports are not part of the timing)

    from epd.analysis import DepositAnalysis, DumpTrajectory

    t0 = time.perf_counter()
    tr = DumpTrajectory(path)
    a = DepositAnalysis(tr).run(stop=frames)
    wall = time.perf_counter() - t0
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    tracemalloc.start()
    DepositAnalysis(DumpTrajectory(path)).run(stop=frames)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    n = tr.n_atoms
    return {"frames": len(a.frames), "particles": n, "wall_s": wall, "particle_frames_per_s": n * len(a.frames) / wall,
            "tracemalloc_peak_MB": peak / 2**20, "maxrss_MB": rss,
            "final_state": a.final["state"], "final_packing": a.final["packing_density"]}


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "--case":
        print(json.dumps(case(argv[1], int(argv[2]))))
        return
    import _common as C

    ap = C.parser(__doc__)
    ap.add_argument("--particles", type=int, default=1000)
    args = ap.parse_args(argv)
    n, few, many = (60, 2, 4) if args.tiny else (args.particles, 10, 100)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        path = write_run(Path(tmp), n, many)
        print(f"synthetic run: {n} particles, {many} frames, {path.stat().st_size / 2**20:.1f} MB dump "
              f"(written in {time.perf_counter() - t0:.1f} s)")
        rows = []
        for frames in (few, many):
            out = subprocess.run([sys.executable, __file__, "--case", str(path), str(frames)], check=True,
                                 capture_output=True, text=True)
            rows.append(json.loads(out.stdout.strip().splitlines()[-1]))
    print(f"{'frames':>7} {'particle-frames/s':>18} {'wall (s)':>9} {'tracemalloc peak (MB)':>22} "
          f"{'max RSS (MB)':>13}  final state / packing")
    for r in rows:
        print(f"{r['frames']:7d} {r['particle_frames_per_s']:18.0f} {r['wall_s']:9.2f} "
              f"{r['tracemalloc_peak_MB']:22.1f} {r['maxrss_MB']:13.1f}  {r['final_state']} / "
              f"{r['final_packing']}")
    C.write_csv(args.out, "analysis", rows)
    fig, ax, fpath = C.figure(args.out, "analysis")
    ax.bar([str(r["frames"]) for r in rows], [r["tracemalloc_peak_MB"] for r in rows])
    ax.set(xlabel="frames analysed", ylabel="Python heap peak (MB)", title=f"analysis memory, {n} particles")
    C.save(fig, fpath)
    ratio = rows[1]["tracemalloc_peak_MB"] / rows[0]["tracemalloc_peak_MB"]
    print(f"memory {many} vs {few} frames: tracemalloc peak x{ratio:.2f}, "
          f"max RSS x{rows[1]['maxrss_MB'] / rows[0]['maxrss_MB']:.2f} (flat = about 1)")


if __name__ == "__main__":
    main()
