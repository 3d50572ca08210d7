"""Benchmark of the dump analysis against MDAnalysis's bare read of the same dump, at several sizes.

For each size N (default 1e3, 1e4, 1e5 particles) writes a synthetic 2D run (a hexagonal deposit,
jittered by 2 % of a radius as a deposit is, growing under a random suspension, with the per-atom state
columns d_pH d_zeta_V d_kappa_per_m; written by ``epd.analysis.dump.write_dump``, the writer the tests
use) and, side by side in one fresh Python process per case:

- MDAnalysis's bare read: ``for ts in Universe(dump, format="LAMMPSDUMP").trajectory[:frames]``;
- the full ``DepositAnalysis`` (deposit, Laguerre packing, psi6, DLVO bonds, clusters, state, profiles)
  of the same frames, its peak resident memory (``resource.getrusage`` after the timed run) and, for
  N <= 1e4, the Python-heap peak under ``tracemalloc`` in a second, untimed run (tracing slows
  numpy-heavy code several times).

Each size runs with a few and with more frames (flat memory: the second case must not need much more).
Printed per case: particle-frames/s of the analysis and of the read, their ratio, in wall-clock and in
CPU time of the process (``time.process_time``: on a shared, loaded machine the wall clock mostly
measures the other jobs), CPU seconds per frame and that cost over N log N relative to the smallest N
(<= 1 means no faster growth than N log N).

    .venv/bin/python benchmarks/bench_analysis.py [--tiny] [--out DIR] [--sizes N ...]

``EPD_WORKFLOW=<checkout>/workflow`` measures another version of epd (e.g. before a change).
"""

from __future__ import annotations

import json
import math
import resource
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

A = 420e-9
#: frames of the two cases per size (few, many): the memory of many against few
FRAMES = {1000: (10, 100), 10000: (4, 16), 100000: (2, 6)}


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
    # an exact lattice is a degenerate (slow) case for Qhull that no deposit is
    dep = np.array(rows) + rng.normal(0, 0.02 * A, (n_dep, 2))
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


def case(path: str, frames: int, trace: bool) -> dict:
    """Time MDAnalysis's bare read and the analysis of the same frames; then, untimed, the traced heap peak."""
    import warnings

    import _common  # noqa: F401  (EPD_WORKFLOW)
    import MDAnalysis as mda
    import scipy.optimize  # noqa: F401  (imported lazily by the potential: not part of the timing)

    import epd.effects  # noqa: F401
    from epd.analysis import DepositAnalysis, DumpTrajectory

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t0, c0 = time.perf_counter(), time.process_time()
        u = mda.Universe(path, format="LAMMPSDUMP")
        for _ts in u.trajectory[:frames]:
            pass
        read, read_cpu = time.perf_counter() - t0, time.process_time() - c0
    n = u.atoms.n_atoms
    del u
    t0, c0 = time.perf_counter(), time.process_time()
    a = DepositAnalysis(DumpTrajectory(path)).run(stop=frames)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    peak = float("nan")
    if trace:
        tracemalloc.start()
        DepositAnalysis(DumpTrajectory(path)).run(stop=frames)
        peak = tracemalloc.get_traced_memory()[1] / 2**20
        tracemalloc.stop()
    k = len(a.frames)
    return {"particles": n, "frames": k, "analysis_s": wall, "read_s": read,
            "particle_frames_per_s": n * k / wall, "read_particle_frames_per_s": n * k / read,
            "ratio_to_read": read / wall, "s_per_frame": wall / k,
            "cpu_particle_frames_per_s": n * k / cpu, "cpu_read_particle_frames_per_s": n * k / read_cpu,
            "cpu_ratio_to_read": read_cpu / cpu, "cpu_s_per_frame": cpu / k,
            "tracemalloc_peak_MB": peak, "maxrss_MB": rss,
            "final_state": a.final["state"], "final_packing": a.final["packing_density"]}


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "--case":
        print(json.dumps(case(argv[1], int(argv[2]), argv[3] == "1")))
        return
    import _common as C

    ap = C.parser(__doc__)
    ap.add_argument("--sizes", type=int, nargs="+", default=sorted(FRAMES), help="particle numbers")
    args = ap.parse_args(argv)
    sizes = [60, 200] if args.tiny else args.sizes
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in sizes:
            few, many = (2, 4) if args.tiny else FRAMES.get(n, (4, 16))
            folder = Path(tmp) / str(n)
            folder.mkdir()
            t0 = time.perf_counter()
            path = write_run(folder, n, many)
            print(f"synthetic run: {n} particles, {many} frames, {path.stat().st_size / 2**20:.1f} MB dump "
                  f"(written in {time.perf_counter() - t0:.1f} s)", flush=True)
            for frames in (few, many):
                out = subprocess.run([sys.executable, __file__, "--case", str(path), str(frames),
                                      "1" if n <= 10000 else "0"], check=True, capture_output=True, text=True)
                rows.append(json.loads(out.stdout.strip().splitlines()[-1]))
                print(f"  {frames} frames: {rows[-1]['particle_frames_per_s']:.3g} particle-frames/s "
                      f"(read {rows[-1]['read_particle_frames_per_s']:.3g})", flush=True)
    base = min(rows, key=lambda r: r["particles"])
    nlogn0 = base["particles"] * math.log(base["particles"])
    for r in rows:
        r["cost_over_nlogn"] = (r["cpu_s_per_frame"] / (r["particles"] * math.log(r["particles"]))) / (
            base["cpu_s_per_frame"] / nlogn0)
    C.finish(args.out, "analysis", rows,
             ["particles", "frames", "particle_frames_per_s", "read_particle_frames_per_s", "ratio_to_read",
              "cpu_particle_frames_per_s", "cpu_read_particle_frames_per_s", "cpu_ratio_to_read",
              "cpu_s_per_frame", "cost_over_nlogn", "tracemalloc_peak_MB", "maxrss_MB", "final_state"],
             "DepositAnalysis against MDAnalysis's bare read of the same dump (side by side per case)")
    for n in sizes:
        few, many = [r for r in rows if r["particles"] == n][:2]
        heap = (f"tracemalloc peak x{many['tracemalloc_peak_MB'] / few['tracemalloc_peak_MB']:.2f}, "
                if math.isfinite(few["tracemalloc_peak_MB"]) else "")
        print(f"memory at N = {n}, {many['frames']} vs {few['frames']} frames: {heap}"
              f"max RSS x{many['maxrss_MB'] / few['maxrss_MB']:.2f} (flat = about 1)")
    fig, ax, fpath = C.figure(args.out, "analysis")
    for key, label in (("particle_frames_per_s", "DepositAnalysis"), ("read_particle_frames_per_s",
                                                                       "MDAnalysis read")):
        big = [r for r in rows if r["frames"] == max(x["frames"] for x in rows if x["particles"] == r["particles"])]
        ax.plot([r["particles"] for r in big], [r[key] for r in big], "o-", label=label)
    ax.set(xscale="log", yscale="log", xlabel="particles", ylabel="particle-frames / s",
           title="analysis against the bare read of the same dump")
    ax.legend()
    C.save(fig, fpath)


if __name__ == "__main__":
    main()
