"""Electrode tables: the sum of the sphere-plate terms as one fix wall/table per atom type."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING

import numpy as np

from .. import __version__
from .. import lammps_units as U
from ..contract import WALL_TABLE_FILE, WALL_TABLE_FILE_FAR
from ..errors import InputError
from ..pair_potential import felt_landscape, wall_potential
from ..tables import PairSpec, default_table_cache, segment_rows, tabulate_pairs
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
    force_N, energy_J = pot.ideal_force, pot.ideal_energy

    def force(y_um):
        return U.force_to_lammps(force_N(U.length_from_lammps(np.asarray(y_um, dtype=float)) - a))

    def energy(y_um):
        return U.energy_to_lammps(energy_J(U.length_from_lammps(np.asarray(y_um, dtype=float)) - a))

    return force, energy, force_N, energy_J


def _wall_key(model, t) -> str:
    """What the wall table of atom type t depends on besides its range and N (the tables' cache key)."""
    m, st, w = model.medium, model.particle_state(t), model.wall_state()
    return json.dumps({"pair_effects": {e.name: dict(e.params) for e in model.pair_effects}, "wall": [w.zeta_V, w.hamaker_J],
                       "state": [st.radius_m, st.zeta_V, st.kappa_per_m],
                       "medium": [m.hamaker_J, m.eps_r, m.temperature_K, m.h_min_m], "units": "micro"},
                      sort_keys=True, default=repr)


def wall_range_um(model, c) -> tuple[float, float, float | None, float]:
    """(y_inner, y_cut, y_split or None, y_kink) in um for size class c (1-based): centre distance from y = 0."""
    num = model.data["numerics"]
    a_um = U.length_to_lammps(model.classes[c - 1].radius_m)
    h_cut = U.length_to_lammps(model.wall_cut.h_used_m)  # the cutoff rule on the sphere-plate terms
    y_cut = round(a_um + h_cut, 6)
    y_in = round(a_um * (1.0 - 2.0 * num["table_inner_overlap"]), 6)
    hmin_um = U.length_to_lammps(num["h_min_nm"] * 1e-9)
    y_split = round(a_um + 20.0 * hmin_um, 6)
    if y_split > a_um + 0.5 * h_cut:
        y_split = None
    return y_in, y_cut, y_split, a_um + hmin_um




def _build_wall_tables(model: Model) -> None:
    """One table per atom type on the generic tabulation of epd.tables (spacing "r": fix wall/table)."""
    num = model.data["numerics"]
    tol, n_max = num["table_tolerance"], num["table_max_points"]
    S = len(model.classes)
    ranges = {t: wall_range_um(model, (t - 1) % S + 1) for t in range(1, model.n_types + 1)}
    funcs = {t: _wall_functions(model, t) for t in ranges}
    fmax = max(float(np.max(np.abs(funcs[t][0](np.linspace(r[3], r[1], 2000))))) for t, r in ranges.items())
    floor = force_floor_lammps(model, fmax)
    split = all(r[2] is not None for r in ranges.values())
    specs = [PairSpec(f"WALL_{t}", funcs[t][0], funcs[t][1], r[0], r[1], r_split=r[2] if split else None,
                      force_floor=floor, r_kink=r[3], spacing="r", key=_wall_key(model, t)) for t, r in ranges.items()]
    if model.table_cache is None:
        model.table_cache = default_table_cache()
    try:
        tables, n_level = tabulate_pairs(specs, rel_tol=tol, n_max=n_max, cache=model.table_cache)
    except InputError as exc:
        raise InputError(exc.field, exc.value, f"{exc.allowed} (electrode tables; or raise numerics.table_max_points)") \
            from None
    model.wall_tables = [{"type": t, "class": (t - 1) % S + 1, "table": tab, "y_cut": ranges[t][1]}
                         for t, tab in zip(ranges, tables, strict=True)]
    model.wall_n = list(n_level)
    zw, H = _wall_params(model)
    model.wall_report = {"n_tables": len(tables), "points": list(n_level), "split": split,
                         "max_rel_force_error": max(t.max_rel_force_error for t in tables),
                         "force_floor_N": float(U.force_from_lammps(floor)), "tolerance": tol, "zeta_wall_V": zw,
                         "hamaker_J": H}
    model.wall_report["bytes"] = sum(len(v.encode()) for v in _wall_table_files(model).values())
    c, kT = model.wall_cut, model.medium.kT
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
            seg = tab["table"].segments[lev]
            kw = f"WALL_{tab['type']}" + (["_NEAR", "_FAR"][lev] if len(model.wall_n) == 2 else "")
            out += [kw, f"N {seg.n}", "", segment_rows(seg)[:-1], ""]  # rows: %.16g (tables.ROW_FORMAT)
        files[name] = "\n".join(out) + "\n"
    return files
