"""A random close packing made by a real LAMMPS compression (test helper, not the code under test).

Frictionless soft spheres (pair_style harmonic/cut, E = k (d - r)^2 for r < d, diameter d = 1) start at
random positions in a periodic cube and are quenched by energy minimisation at a packing fraction above
jamming; the box is then expanded and compressed by bisection, minimising after each change, to the
smallest packing fraction phi_J at which the minimised energy stays positive (O'Hern, Silbert, Liu &
Nagel, Phys. Rev. E 68, 011306 (2003): the fast quench of monodisperse spheres jams at phi_J ~ 0.64,
bidisperse 1:1.4 at ~0.646). The last jammed state (overlaps ~ 1e-4 d) is returned.
"""

from __future__ import annotations

import math

import numpy as np

from epd.lammps_runtime import new_lammps

ENERGY_JAMMED = 1e-10  # energy per particle (k d^2) above which the minimised packing is jammed


def _minimised_energy(lmp) -> float:
    lmp.command("minimize 0 1e-12 20000 200000")
    return float(lmp.get_thermo("pe"))  # thermo_modify norm yes: per particle


def jammed_packing(n: int = 1000, seed: int = 1, phi_start: float = 0.70, bisections: int = 10, diameters=(1.0,)):
    """(positions (n, 3), box length L, phi_J, diameters (n,)) of a jammed packing of n spheres.

    ``diameters``: the diameters of equal-count size classes (default: one class of diameter 1);
    the pair of classes i, j overlaps below (d_i + d_j)/2.
    """
    rng = np.random.default_rng(seed)
    dia = np.asarray(diameters, dtype=float)
    kinds = np.arange(n) % dia.size
    vol = float(np.sum(math.pi / 6.0 * dia[kinds] ** 3))
    L = (vol / phi_start) ** (1.0 / 3.0)
    lmp = new_lammps()
    lmp.commands_string(f"""
units lj
atom_style atomic
atom_modify map array
boundary p p p
region box block 0 {L} 0 {L} 0 {L}
create_box {dia.size} box
mass * 1.0
pair_style harmonic/cut
neighbor 0.3 bin
neigh_modify every 1 delay 0 check yes
thermo_modify norm yes
min_style fire
""")
    for a in range(dia.size):
        for b in range(a, dia.size):
            lmp.command(f"pair_coeff {a + 1} {b + 1} 1.0 {0.5 * (dia[a] + dia[b])}")
    for p, k in zip(rng.uniform(0, L, size=(n, 3)), kinds, strict=True):
        lmp.command(f"create_atoms {k + 1} single {p[0]} {p[1]} {p[2]}")
    e = _minimised_energy(lmp)
    if e <= ENERGY_JAMMED:
        raise RuntimeError(f"not jammed at phi {phi_start}: raise phi_start")
    lo, hi = 0.55, phi_start  # unjammed / jammed packing fractions
    cur = phi_start
    best = None
    for _ in range(bisections):
        mid = 0.5 * (lo + hi)
        lmp.command(f"change_box all x scale {(cur / mid) ** (1 / 3)} y scale {(cur / mid) ** (1 / 3)} "
                    f"z scale {(cur / mid) ** (1 / 3)} remap")
        cur = mid
        if _minimised_energy(lmp) > ENERGY_JAMMED:
            hi = mid
            # (local order: LAMMPS sorts atoms, so the types are read with the positions)
            best = (lmp.numpy.extract_atom("x")[:n].copy(), lmp.numpy.extract_atom("type")[:n].copy(),
                    lmp.extract_box()[1][0] - lmp.extract_box()[0][0], mid)
        else:
            lo = mid
    lmp.close()
    if best is None:
        raise RuntimeError("no jammed state found")
    x, types, box, phi = best
    return np.mod(np.asarray(x, dtype=float), box), float(box), float(phi), dia[np.asarray(types) - 1]
