"""epd (LAMMPS) vs the plain numpy/scipy Brownian dynamics a scientist would otherwise write.

Both integrate the same 2D physics of paper_stable without electrolysis (fixed bulk state):
DLVO pair force (vdW + screened EDL, held below h_min; ``epd.physics.dlvo.dlvo_force``), Hertz
contact (softened modulus, particle-particle and particle-cathode), electrophoretic drift
towards the cathode (Henry mobility x bulk field), overdamped Stokes drag and Gaussian noise,
periodic in x, reflecting cathode at y = 0 and top wall. Same dt (the deck's auto step).

The baseline is honest and vectorised: a Verlet list from ``scipy.spatial.cKDTree.query_pairs``
(periodic in x through ``boxsize``) with a skin, rebuilt when a particle moved more than half the
skin; pair forces for all listed pairs in one numpy call; ``np.add.at`` accumulation. It is what a
careful scientist would write in an afternoon, not a strawman.

Reported at N = 300 and 10,000: atom-steps/s of each and epd's speed-up (side by side, one run).

    .venv/bin/python benchmarks/bench_baseline.py [--tiny] [--sizes 300 10000]
"""

from __future__ import annotations

import math
import tempfile
import time
from pathlib import Path

import _common as C
import numpy as np

EFFECTS = ["van_der_waals", "double_layer", "contact", "drag", "brownian", "drift", "electrode"]


def scene_for(n: int, base: str = "paper_stable", effects=EFFECTS, dimension: int = 2):
    """paper_stable's physics with ``n`` particles, box scaled to keep the area (volume) fractions."""
    from epd.scene import load_scene, scene_from_dict

    d = load_scene(base).to_dict()
    s = (n / d["particles"]["count"]) ** (1.0 / dimension)
    if dimension == 2:
        d["domain"]["size_um"] = [40.0 * s, 60.0 * s]
    else:
        d["domain"]["dimension"] = 3
        d["domain"]["size_um"] = [20.0 * s, 40.0 * s, 20.0 * s]
        d["domain"]["suspension"]["fraction"] = 0.2
    d["particles"]["count"] = n
    # pairs placed at the bulk barrier (6.9 nm) can cross it in the first steps; among 100,000
    # particles some do, and fall into the primary minimum too fast for dt (docs/studies/presets.md)
    d["numerics"]["min_gap_nm"] = 50.0
    d["effects"] = list(effects)
    d["name"] = f"{base}_n{n}"
    return scene_from_dict(d)


class NumpyBD:
    """Overdamped 2D Brownian dynamics with DLVO + Hertz + drift in numpy/scipy (SI units)."""

    def __init__(self, x, lx, ly, a, zeta_V, kappa, hamaker, h_min, e_star, gamma, drift_v, dt, temperature,
                 eps_r, cutoff_h, seed=1):
        from epd.constants import K_B

        self.x = np.array(x[:, :2], dtype=float)
        self.lx, self.ly, self.a = lx, ly, a
        self.zeta, self.kappa, self.hamaker, self.h_min, self.eps_r = zeta_V, kappa, hamaker, h_min, eps_r
        self.e_star, self.r_star = e_star, a / 2.0
        self.gamma, self.drift_v, self.dt = gamma, drift_v, dt
        self.noise = math.sqrt(2.0 * K_B * temperature / gamma * dt)
        self.rc = 2.0 * a + cutoff_h
        self.skin = 0.1 * a
        self.rng = np.random.default_rng(seed)
        self.pairs = None
        self.x_build = None
        self.rebuilds = 0

    def _neighbours(self):
        from scipy.spatial import cKDTree

        pos = self.x.copy()
        pos[:, 0] %= self.lx
        tree = cKDTree(pos, boxsize=[self.lx, 4.0 * self.ly + 4.0 * self.rc])
        self.pairs = tree.query_pairs(self.rc + self.skin, output_type="ndarray")
        self.x_build = self.x.copy()
        self.rebuilds += 1

    def forces(self):
        from epd.physics.contact import hertz_force
        from epd.physics.dlvo import dlvo_force

        if self.pairs is None or np.max(np.sum((self.x - self.x_build) ** 2, axis=1)) > (0.5 * self.skin) ** 2:
            self._neighbours()
        i, j = self.pairs[:, 0], self.pairs[:, 1]
        d = self.x[j] - self.x[i]
        d[:, 0] -= self.lx * np.round(d[:, 0] / self.lx)
        r = np.sqrt(np.einsum("ij,ij->i", d, d))
        h = r - 2.0 * self.a
        near = r < self.rc
        f_mag = np.zeros_like(r)  # > 0 repulsive
        hn = h[near]
        f_mag[near] = dlvo_force(np.maximum(hn, 1e-12), self.a, self.a, self.zeta, self.zeta, self.kappa,
                                 self.hamaker, self.eps_r, self.h_min)
        over = near & (h < 0)
        f_mag[over] += hertz_force(-h[over], self.e_star, self.r_star)
        fv = (f_mag / np.maximum(r, 1e-30))[:, None] * d
        f = np.zeros_like(self.x)
        np.add.at(f, i, -fv)
        np.add.at(f, j, fv)
        # cathode (y = 0) Hertz contact with the plate
        hw = self.x[:, 1] - self.a
        w = hw < 0
        f[w, 1] += hertz_force(-hw[w], self.e_star, self.a)
        return f

    def step(self):
        f = self.forces()
        self.x += f / self.gamma * self.dt + self.noise * self.rng.standard_normal(self.x.shape)
        self.x[:, 1] -= self.drift_v * self.dt
        y = self.x[:, 1]
        low = y < 0.5 * self.a  # reflect (far below contact only when the wall force did not suffice)
        y[low] = self.a - y[low]
        high = y > self.ly - self.a
        y[high] = 2.0 * (self.ly - self.a) - y[high]
        self.x[:, 0] %= self.lx


def baseline_from_deck(deck, positions_m, seed=1):
    from epd.physics import contact, electrochem, mobility

    d = deck.scene.data
    part, susp, num = d["particles"], d["suspension"], d["numerics"]
    a = part["size_classes"][0]["radius_nm"] * 1e-9
    cond = electrochem.CathodeConditions.from_lab_units(
        susp["ph0"], mg_mM=susp["mg_mM"], current_density_mA_cm2=d["process"]["current_density_mA_cm2"],
        temperature_K=susp["temperature_K"], closure=susp["closure"], eps_r=susp["eps_r"])
    bulk = electrochem.local_state(cond, 1.0, 0.0)  # far from the cathode: bulk kappa and field
    kappa = float(deck.interaction.get("kappa_per_m", bulk.kappa_per_m))
    zeta = float(deck.interaction.get("zeta_V", 0.035)) if deck.interaction else 0.035
    e_star = contact.effective_modulus(part["young_GPa"] * 1e9 * num["contact_softening"], part["poisson"])
    gamma = float(mobility.stokes_drag(a, susp["viscosity_Pa_s"]))
    v = float(mobility.drift_velocity(zeta, kappa, a, float(bulk.field_V_m), susp["viscosity_Pa_s"], susp["eps_r"]))
    cutoff_h = float(deck.interaction["cutoff_h_m"])  # the deck's own table reach (the cutoff rule)
    lx, ly = (v * 1e-6 for v in d["domain"]["size_um"][:2])
    return NumpyBD(positions_m, lx, ly, a, zeta, kappa, part["hamaker_J"], num["h_min_nm"] * 1e-9, e_star, gamma, v,
                   deck.dt_s, susp["temperature_K"], susp["eps_r"], cutoff_h, seed)


def measure(n: int, epd_steps: int, np_steps: int, tmp: Path) -> dict:
    from epd.run import build_scene_deck, run_deck

    deck = build_scene_deck(scene_for(n))
    res = run_deck(deck, tmp / f"epd{n}", steps=epd_steps, progress=False, comm=None, chunk_steps=epd_steps)
    x0 = res.final["x"] * 1e-6 if "x" in res.final else None
    bd = baseline_from_deck(deck, x0)
    bd.step()  # first neighbour build outside the timing (as LAMMPS setup is outside epd's)
    t0 = time.perf_counter()
    for _ in range(np_steps):
        bd.step()
    np_wall = time.perf_counter() - t0
    np_speed = n * np_steps / np_wall
    return {"N": n, "epd_steps": epd_steps, "epd_atom_steps_per_s": res.atom_steps_per_s, "numpy_steps": np_steps,
            "numpy_atom_steps_per_s": np_speed, "speedup": res.atom_steps_per_s / np_speed,
            "numpy_rebuilds": bd.rebuilds, "dt_s": deck.dt_s}


def main(argv=None):
    ap = C.parser(__doc__)
    ap.add_argument("--sizes", type=int, nargs="+", default=[300, 10000])
    args = ap.parse_args(argv)
    sizes = [60] if args.tiny else args.sizes
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in sizes:
            epd_steps = 50 if args.tiny else max(200, int(2e7 / n))
            np_steps = 10 if args.tiny else max(50, int(3e5 / n))
            rows.append(measure(n, epd_steps, np_steps, Path(tmp)))
    C.finish(args.out, "baseline", rows, ["N", "epd_atom_steps_per_s", "numpy_atom_steps_per_s", "speedup",
                                          "epd_steps", "numpy_steps", "numpy_rebuilds"],
             "epd (LAMMPS, 1 rank) vs plain numpy/scipy Brownian dynamics, same 2D physics and dt")
    fig, ax, path = C.figure(args.out, "baseline")
    ns = [r["N"] for r in rows]
    ax.loglog(ns, [r["epd_atom_steps_per_s"] for r in rows], "o-", label="epd (LAMMPS)")
    ax.loglog(ns, [r["numpy_atom_steps_per_s"] for r in rows], "s-", label="numpy/scipy baseline")
    ax.set(xlabel="particles", ylabel="atom-steps / s", title="same 2D physics, one core")
    ax.legend()
    C.save(fig, path)
    return rows


if __name__ == "__main__":
    main()
