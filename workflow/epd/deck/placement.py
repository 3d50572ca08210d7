"""Initial positions (explicit or random sequential placement) and the LAMMPS data file."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .. import __version__
from .. import lammps_units as U
from ..errors import InputError
from ..pair_potential import felt_landscape
from ..scene import region_height_um
from .limits import BARRIER_KT

if TYPE_CHECKING:
    from .model import Model


PLACEMENT_TRIES = 20000  # random sequential placement gives up after this many misses for one particle


# ---------------------------------------------------------------------------------------------
# initial positions


def _gap_beyond_barrier_um(model: Model) -> float:
    """Smallest surface gap (um) that keeps randomly placed pairs outside the bulk DLVO barrier.

    A pair placed inside the barrier falls straight into the primary minimum; the time step of a
    scene whose primary minimum is behind a barrier (``_time_step``) is not made for that contact
    (the run would stop on its first step). Placement therefore starts pairs 25 % beyond the barrier
    position when the bulk state has a barrier above BARRIER_KT, and the deck header says so.
    """
    if not model.has_tables or model.data["particles"]["positions_um"] is not None:
        return 0.0
    d = model.data
    t = model.type_id(model.bulk_bin, min(model.classes, key=lambda c: c.radius_m).index)
    land = felt_landscape(model.felt_pair(t, t), model.medium.kT)
    if land.barrier_kT is None or land.barrier_h_m is None or land.barrier_kT <= BARRIER_KT:
        return 0.0
    gap_um = U.length_to_lammps(1.25 * land.barrier_h_m)
    if gap_um > U.length_to_lammps(d["numerics"]["min_gap_nm"] * 1e-9):
        model.dt_notes.append(f"placement: smallest initial gap {U.length_from_lammps(gap_um) * 1e9:.3g} nm = 1.25 x the bulk barrier position "
                              f"(numerics.min_gap_nm {d['numerics']['min_gap_nm']:g} nm would start pairs inside it)")
    return gap_um


def _place(model: Model) -> None:
    d = model.data
    dim = model.dim
    size = d["domain"]["size_um"]
    radii_um = np.array([U.length_to_lammps(c.radius_m) for c in model.classes])
    n = d["particles"]["count"]
    gap = U.length_to_lammps(d["numerics"]["min_gap_nm"] * 1e-9)
    gap = max(gap, _gap_beyond_barrier_um(model))
    rng = np.random.default_rng(d["numerics"]["seed"])
    if d["particles"]["positions_um"] is not None:
        pos = np.array(d["particles"]["positions_um"], dtype=float)
        if dim == 2:
            pos = np.column_stack([pos, np.zeros(len(pos))])
        cls = np.zeros(n, dtype=int)
        a = radii_um[0]
        for i in range(n):
            dv = pos[:i] - pos[i]
            dv[:, 0] -= size[0] * np.round(dv[:, 0] / size[0])
            if dim == 3:
                dv[:, 2] -= size[2] * np.round(dv[:, 2] / size[2])
            dist = np.sqrt((dv**2).sum(axis=1))
            if np.any(dist < 2 * a):
                j = int(np.argmin(dist))
                raise InputError(f"particles.positions_um[{i}]", pos[i, :dim].tolist(),
                                 f"no overlap: centre distance to particle {j} is {dist[j]:.6g} um, must be >= "
                                 f"{2 * a:.6g} um (overlapping initial particles are refused)")
        model.positions_um, model.particle_class = pos, cls
        return
    fr = np.array([c.fraction for c in model.classes])
    counts = np.floor(fr * n).astype(int)
    counts[np.argmax(fr)] += n - counts.sum()
    cls = np.repeat(np.arange(len(model.classes)), counts)
    order = np.argsort(-radii_um[cls], kind="stable")  # big first
    cls = cls[order]
    y0 = d["domain"]["suspension"]["y_min_um"]
    h = region_height_um(d)
    pos = np.zeros((n, 3))
    # cell list on a grid of the largest contact distance
    cell = 2 * radii_um.max() + gap
    nx = max(1, int(size[0] // cell))
    nz = max(1, int(size[2] // cell)) if dim == 3 else 1
    grid: dict = {}
    attempts_max = 2000 * n + 100000
    attempts = 0
    for i in range(n):
        a = radii_um[cls[i]]
        tries = 0
        while True:
            attempts += 1
            tries += 1
            if attempts > attempts_max or tries > PLACEMENT_TRIES:
                gap_nm = U.length_from_lammps(gap) * 1e9
                held = gap_nm > d["numerics"]["min_gap_nm"]  # the barrier sets the gap, not min_gap_nm
                raise InputError("domain.suspension.fraction", d["domain"]["suspension"]["fraction"],
                                 f"a fraction random sequential placement reaches: placed {i} of {n} particles "
                                 f"(min gap {gap_nm:g} nm" + (" = 1.25 x the bulk DLVO barrier position, above "
                                 "numerics.min_gap_nm); lower the fraction or the count" if held else
                                 "); lower the fraction or numerics.min_gap_nm"))
            p = np.array([rng.uniform(0, size[0]), rng.uniform(y0 + a, y0 + h - a) if h > 2 * a else y0 + a,
                          rng.uniform(0, size[2]) if dim == 3 else 0.0])
            cx, cy = int(p[0] // cell) % nx, int((p[1] - y0) // cell)
            cz = int(p[2] // cell) % nz if dim == 3 else 0
            ok = True
            for ix in (cx - 1, cx, cx + 1):
                for iy in (cy - 1, cy, cy + 1):
                    for iz in ((cz - 1, cz, cz + 1) if dim == 3 else (0,)):
                        for j in grid.get((ix % nx, iy, iz % nz), ()):
                            dv = pos[j] - p
                            dv[0] -= size[0] * round(dv[0] / size[0])
                            if dim == 3:
                                dv[2] -= size[2] * round(dv[2] / size[2])
                            if dv @ dv < (a + radii_um[cls[j]] + gap) ** 2:
                                ok = False
                                break
                        if not ok:
                            break
                    if not ok:
                        break
                if not ok:
                    break
            if ok:
                pos[i] = p
                grid.setdefault((cx, cy, cz), []).append(i)
                break
    model.positions_um, model.particle_class = pos, cls


def _data_file(model) -> str:
    d = model.data
    size = d["domain"]["size_um"]
    dim = model.dim
    rho = U.density_to_lammps(d["particles"]["density_kg_m3"])
    zlo, zhi = (0.0, size[2]) if dim == 3 else (-1.0, 1.0)
    lines = [f"LAMMPS data file: initial particles of scene {model.scene.name} (epd {__version__}, "
             f"seed {d['numerics']['seed']}); units micro", "",
             f"{len(model.positions_um)} atoms", f"{model.n_types} atom types", "",
             f"0.0 {size[0]:.10g} xlo xhi", f"0.0 {size[1]:.10g} ylo yhi", f"{zlo:.10g} {zhi:.10g} zlo zhi", "",
             "Atoms # sphere", ""]  # columns: id type diameter density x y z
    charges = ["", "Charges", ""]  # id q, read by the deck's fix property/atom q
    for i, (p, c) in enumerate(zip(model.positions_um, model.particle_class, strict=True)):
        cl = model.classes[c]
        t = model.type_id(model.bulk_bin, cl.index)
        q = sum(qq for e in model.effects if (qq := e.initial_charge(model, cl)) is not None)
        lines.append(f"{i + 1} {t} {U.length_to_lammps(2 * cl.radius_m):.12g} {rho:.12g} {p[0]:.12g} {p[1]:.12g} {p[2]:.12g}")
        charges.append(f"{i + 1} {q:.12g}")
    return "\n".join(lines + charges) + "\n"
