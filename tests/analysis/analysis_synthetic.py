"""Synthetic configurations and dump/run.json writers for the analysis tests (not a test module).

Lengths in m; the dumps are written in um like our runs (LAMMPS ``units micro``).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from epd.analysis.dump import write_dump

A = 420e-9  # the paper's radius (m)


def hex_deposit(nx=20, ny=12, a=A, gap=0.0):
    """Hexagonal rows on the cathode: nx per row (x period nx * (2a + gap)), ny rows."""
    d = 2 * a + gap
    pts = [((c + 0.5 * (r % 2) + 0.25) * d, a + r * d * np.sqrt(3) / 2) for r in range(ny) for c in range(nx)]
    return np.array(pts), nx * d


def square_deposit(nx=20, ny=12, a=A):
    pts = [((c + 0.5) * 2 * a, a + r * 2 * a) for r in range(ny) for c in range(nx)]
    return np.array(pts), nx * 2 * a


def rsa(target_fraction, lx, ly, radii_choice=(A,), rng=None, max_tries=2_000_000):
    """Random sequential adsorption of disks in [0, lx) x [0, ly), periodic x, hard walls in y.

    Radii drawn from ``radii_choice``; stops when the area fraction reaches the target.
    """
    rng = rng or np.random.default_rng(0)
    amax = max(radii_choice)
    cell = 2 * amax
    nxc = int(lx // cell)
    grid = {}
    pts, rad = [], []
    area, total = 0.0, lx * ly
    for _ in range(max_tries):
        if area / total >= target_fraction:
            break
        a = radii_choice[rng.integers(len(radii_choice))]
        x, y = rng.uniform(0, lx), rng.uniform(a, ly - a)
        cx, cy = int(x // (lx / nxc)), int(y // cell)
        ok = True
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for k in grid.get(((cx + dx) % nxc, cy + dy), ()):
                    vx = x - pts[k][0]
                    vx -= lx * round(vx / lx)
                    vy = y - pts[k][1]
                    if vx * vx + vy * vy < (a + rad[k]) ** 2:
                        ok = False
                        break
                if not ok:
                    break
            if not ok:
                break
        if ok:
            grid.setdefault((cx, cy), []).append(len(pts))
            pts.append((x, y))
            rad.append(a)
            area += np.pi * a * a
    else:
        raise RuntimeError("RSA did not reach the target")
    return np.array(pts), np.array(rad)


def dla(n, a=A, seed=0):
    """Off-lattice 2D diffusion-limited aggregation (Witten & Sander), one walker at a time.

    Walkers start on a circle 5a outside the cluster and jump by their free distance (nearest
    surface gap) in a random direction, so they never overlap; a walker closer than 1e-3 a sticks
    at exact contact with its nearest particle. Centred on the seed at the origin.
    """
    rng = np.random.default_rng(seed)
    pos = np.zeros((n, 2))
    k, rmax, tree, tree_n = 1, 0.0, cKDTree(pos[:1]), 1
    while k < n:
        r_launch = rmax + 5 * a
        phi = rng.uniform(0, 2 * np.pi)
        w = r_launch * np.array([np.cos(phi), np.sin(phi)])
        while True:
            dt, it = tree.query(w)
            rec = pos[tree_n:k]
            if rec.shape[0]:
                dr = np.hypot(rec[:, 0] - w[0], rec[:, 1] - w[1])
                ir = int(np.argmin(dr))
                if dr[ir] < dt:
                    dt, it = dr[ir], tree_n + ir
            gap = dt - 2 * a
            if gap < 1e-3 * a:
                p = pos[it]
                u = (w - p) / np.linalg.norm(w - p)
                pos[k] = p + 2 * a * u
                k += 1
                rmax = max(rmax, float(np.linalg.norm(pos[k - 1])))
                if k - tree_n > max(16, tree_n // 4):
                    tree, tree_n = cKDTree(pos[:k]), k
                break
            if np.linalg.norm(w) > 3 * r_launch + 50 * a:
                phi = rng.uniform(0, 2 * np.pi)
                w = r_launch * np.array([np.cos(phi), np.sin(phi)])
                continue
            ang = rng.uniform(0, 2 * np.pi)
            w = w + gap * np.array([np.cos(ang), np.sin(ang)])
    return pos


def fcc(nx, ny, nz, a=A):
    """FCC crystal of touching spheres, (100) faces on the box, first layer resting on y = 0."""
    lat = 2 * np.sqrt(2) * a
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    cells = np.array([[i, j, k] for i in range(nx) for j in range(ny) for k in range(nz)], dtype=float)
    p = ((cells[:, None, :] + basis[None, :, :]).reshape(-1, 3) + 0.25) * lat
    p[:, 1] += a - 0.25 * lat
    return p, np.array([nx, ny, nz]) * lat


def write_run_json(folder, dt_s=1e-5, dimension=2, zeta_V=0.035, debye_length_m=10e-9, radius_m=A, **extra):
    meta = {
        "lammps_units": "micro", "dimension": dimension, "dt_s": dt_s, "seed": 1, "steps": 0,
        "simulated_time_s": 0.0, "scene_name": "synthetic",
        "interaction": {"radius_m": radius_m, "hamaker_J": 7.23e-20, "eps_r": 78.0, "temperature_K": 298.0,
                        "h_min_m": 0.4e-9, "zeta_V": zeta_V, "kappa_per_m": 1.0 / debye_length_m},
    }
    meta.update(extra)
    path = Path(folder) / "run.json"
    path.write_text(json.dumps(meta))
    return path


def dump_2d(path, frames, lx, ly, periodic=(True, False, True), columns=None):
    """Write 2D frames [(step, positions (N, 2), radii, extra)] with the contract's box (z = +-a)."""
    return write_dump(path, frames, [0.0, 0.0, -A], [lx, ly, A], periodic=periodic, columns=columns)
