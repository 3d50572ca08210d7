"""Electrode tables: the sum of the sphere-plate terms as one fix wall/table per atom type."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .. import __version__
from .. import lammps_units as U
from ..contract import WALL_TABLE_FILE, WALL_TABLE_FILE_FAR
from ..errors import InputError
from ..pair_potential import felt_landscape, wall_potential
from .pair_tables import force_floor_lammps

if TYPE_CHECKING:
    from .model import Model


# ---------------------------------------------------------------------------------------------
# electrode: sphere-plate DLVO as fix wall/table
#
# Why this design: the wall force depends on the particle's state (zeta, kappa) and radius, which change per
# particle as the callback reassigns types. LAMMPS' wall fixes act on a group with one table, so the deck writes
# one table per atom type (state bin x size class, exactly the states the pair tables use) and one group per
# type. With electrolysis the groups are dynamic, ``group wall_tN dynamic all property i_wall_N``: the callback
# sets the integer flags i_wall_N = (type == N) together with the type, and LAMMPS refreshes the membership at
# the start of every step from the flags (a loop over local atoms: no formula is parsed per step, unlike
# ``dynamic ... var`` or ``fix addforce`` with an atom-style variable, which cost ~35 us/step for 60 atoms, 4x the
# whole step). The new state acts on the wall from the next step, as on the pairs; the flags are fix
# property/atom values, so the driver's rewind at chunk boundaries and restarts restore them with the types.
# Tables are uniform in r (fix wall/table splines the file onto N points evenly spaced between its first and
# last distance; written with that N and spacing the spline returns the file values at the knots, and LAMMPS
# interpolates linearly between them), split into near and far tables (two fixes per type, summed) like the
# pairs, with the kinks (contact + h_min, the split) on knots; N grows until the worst relative force error
# between knots meets numerics.table_tolerance (|F| floored like the pairs).


def _wall_params(model) -> tuple[float, float]:
    """(zeta of the cathode in V, Hamaker constant in J)."""
    return model.wall.zeta_V, model.wall.hamaker_J


MAX_GROUPS = 32  # LAMMPS' limit on groups (all, size classes, electrode groups)


def _check_wall_dlvo(model) -> None:
    n_groups = 1 + len(model.classes) + model.n_types
    if n_groups > MAX_GROUPS:
        raise InputError("numerics.state_bins", model.data["numerics"]["state_bins"],
                         f"<= {(MAX_GROUPS - 1 - len(model.classes)) // len(model.classes)} with wall tables "
                         f"and {len(model.classes)} size classes: one LAMMPS group per atom type, LAMMPS allows "
                         f"{MAX_GROUPS} groups")


def _wall_functions(model, t):
    """Force (1e-9 N, + = away from the cathode) and energy (1e-15 J) of atom type t vs centre distance y (um).

    The sum of the effects' sphere-plate terms, held below h_min like the pairs.
    """
    a = model.classes[(t - 1) % len(model.classes)].radius_m
    pot = wall_potential(model.pair_effects, model.particle_state(t), model.wall_state(), model.medium, None)
    force_N, energy_J = pot.ideal_force, pot.ideal_energy  # noqa: N806

    def force(y_um):
        return U.force_to_lammps(force_N(U.length_from_lammps(np.asarray(y_um, dtype=float)) - a))

    def energy(y_um):
        return U.energy_to_lammps(energy_J(U.length_from_lammps(np.asarray(y_um, dtype=float)) - a))

    return force, energy, force_N, energy_J


def wall_range_um(model, c) -> tuple[float, float, float | None, float]:
    """(y_inner, y_cut, y_split or None, y_kink) in um for size class c (1-based): centre distance from y = 0."""
    num = model.data["numerics"]
    a_um = U.length_to_lammps(model.classes[c - 1].radius_m)
    h_cut = U.length_to_lammps(model.wall_cutoff.h_used_m)  # the cutoff rule on the sphere-plate terms
    y_cut = round(a_um + h_cut, 6)
    y_in = round(a_um * (1.0 - 2.0 * num["table_inner_overlap"]), 6)
    hmin_um = U.length_to_lammps(num["h_min_nm"] * 1e-9)
    y_split = round(a_um + 20.0 * hmin_um, 6)
    if y_split > a_um + 0.5 * h_cut:
        y_split = None
    return y_in, y_cut, y_split, a_um + hmin_um




def _aligned_knots(lo0: float, hi: float, n: int, kink: float | None) -> np.ndarray:
    """n knots evenly spaced, ending at hi, starting at or below lo0, with ``kink`` on a knot."""
    if kink is None or not lo0 < kink < hi:
        return np.linspace(lo0, hi, n)
    k = min(max(int(math.ceil((n - 1) * (kink - lo0) / (hi - lo0))), 1), n - 2)
    dr = (hi - kink) / (n - 1 - k)
    r = kink + dr * (np.arange(n) - k)
    r[-1] = hi
    return r


def _wall_segments(model, t):
    """[(suffix, lo, hi, kink, force_fn, energy_fn)] of type t: near + far (split) or one segment."""
    c = (t - 1) % len(model.classes) + 1
    lo, hi, rs, kink = wall_range_um(model, c)
    F, E, _, _ = _wall_functions(model, t)
    if rs is None:
        return [("", lo, hi, kink, F, E)]
    f_s, e_s = float(F(np.array([rs]))[0]), float(E(np.array([rs]))[0])

    def far_f(r):
        return F(np.maximum(r, rs))

    def far_e(r):
        r = np.asarray(r, dtype=float)
        return np.where(r >= rs, E(np.maximum(r, rs)), e_s + f_s * (rs - r))

    def near_f(r):
        return np.where(np.asarray(r) < rs, F(np.minimum(r, rs)) - f_s, 0.0)

    def near_e(r):
        return np.where(np.asarray(r) < rs, E(np.minimum(r, rs)) - far_e(r), 0.0)

    return [("NEAR", lo, rs, kink, near_f, near_e), ("FAR", lo, hi, rs, far_f, far_e)]


def _wall_error(lo, hi, n, kink, fn, f_total, floor) -> float:
    r = _aligned_knots(lo, hi, n, kink)
    fk = fn(r)
    frac = np.array([0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875])
    p = (r[:-1, None] + (r[1:] - r[:-1])[:, None] * frac[None, :]).ravel()
    approx = np.interp(p, r, fk)
    return float(np.max(np.abs(approx - fn(p)) / np.maximum(np.abs(f_total(p)), floor)))


def _build_wall_tables(model: Model) -> None:
    num = model.data["numerics"]
    tol, n_max = num["table_tolerance"], num["table_max_points"]
    segs = {t: _wall_segments(model, t) for t in range(1, model.n_types + 1)}
    totals = {t: _wall_functions(model, t)[0] for t in segs}
    fmax = 0.0
    for t in segs:
        c = (t - 1) % len(model.classes) + 1
        lo, hi, _, kink = wall_range_um(model, c)
        fmax = max(fmax, float(np.max(np.abs(totals[t](np.linspace(kink, hi, 2000))))))
    floor = force_floor_lammps(model, fmax)
    levels = len(next(iter(segs.values())))
    n_level = []
    for lev in range(levels):
        def worst(n, lev=lev):
            return max(_wall_error(s[lev][1], s[lev][2], n, s[lev][3], s[lev][4], totals[t], floor)
                       for t, s in segs.items())
        n_lo, n = None, 101
        while worst(n) > tol / levels:
            if n >= n_max:
                raise InputError("numerics.table_tolerance", tol, f"needs more than {n_max} electrode table points "
                                 "(raise numerics.table_max_points or loosen the tolerance)")
            n_lo, n = n, min(n_max, int(n * 1.5) | 1)
        while n_lo is not None and n - n_lo > max(2, n // 33):
            mid = (n_lo + n) // 2
            if worst(mid) <= tol / levels:
                n = mid
            else:
                n_lo = mid
        n_level.append(n)
    tables, err = [], 0.0
    for t, s in segs.items():
        out = []
        for (suffix, lo, hi, kink, fn, en), n in zip(s, n_level, strict=True):
            r = _aligned_knots(lo, hi, n, kink)
            out.append((f"WALL_{t}" + (f"_{suffix}" if suffix else ""), r, en(r), fn(r), hi))
        # the summed segments against the total force
        c = (t - 1) % len(model.classes) + 1
        lo, hi, _, _ = wall_range_um(model, c)
        p = np.linspace(max(seg[1][0] for seg in out), hi, 20001)[:-1]
        approx = sum(np.interp(p, seg[1], seg[3], right=0.0) * (p < seg[4]) for seg in out)
        err = max(err, float(np.max(np.abs(approx - totals[t](p)) / np.maximum(np.abs(totals[t](p)), floor))))
        tables.append({"type": t, "class": c, "segments": out})
    model.wall_tables, model.wall_n = tables, n_level
    zw, H = _wall_params(model)
    model.wall_report = {"n_tables": len(tables), "points": list(n_level), "split": levels == 2,
                         "max_rel_force_error": err, "force_floor_N": float(U.force_from_lammps(floor)),
                         "tolerance": tol, "zeta_wall_V": zw, "hamaker_J": H}
    model.wall_report["bytes"] = sum(len(v.encode()) for v in _wall_table_files(model).values())
    c, kT, S = model.wall_cutoff, model.medium.kT, len(model.classes)
    lands = []
    for t in range(1, model.n_types + 1):
        land = felt_landscape(model.felt_wall(t), kT)
        lands.append({"type": t, "bin": (t - 1) // S, "size_class": (t - 1) % S + 1, **land.to_dict(),
                      "summary": land.summary()})
    model.wall_report.update({
        "cutoff_h_nm": c.h_used_m * 1e9, "cutoff_wanted_h_nm": c.h_wanted_m * 1e9, "omitted_kT": c.omitted_J / kT,
        "truncated": c.capped, "felt_landscapes": lands,
        "cutoff_note": (f"electrode tables end {c.h_used_m * 1e9:.4g} nm from the cathode (omitted work "
                        f"{c.omitted_J / kT:.3g} kT); felt sphere-plate landscapes per atom type:")})


def _wall_table_files(model) -> dict[str, str]:
    if not model.wall_tables:
        return {}
    files = {}
    for lev, name in enumerate([WALL_TABLE_FILE, WALL_TABLE_FILE_FAR][:len(model.wall_n)]):
        out = [f"# sphere-plate DLVO tables (fix wall/table) of scene {model.scene.name} (epd {__version__}); units "
               "micro: centre distance from the cathode y um, E 1e-15 J, F 1e-9 N (+ = away from the cathode)",
               f"# worst relative force error {model.wall_report.get('max_rel_force_error', 0.0):.3e}", ""]
        for tab in model.wall_tables:
            kw, r, e, f, _ = tab["segments"][lev]
            out += [kw, f"N {len(r)}", ""]
            out += [f"{i + 1} {ri:.16g} {ei:.16g} {fi:.16g}" for i, (ri, ei, fi) in enumerate(zip(r, e, f, strict=True))]
            out.append("")
        files[name] = "\n".join(out) + "\n"
    return files
