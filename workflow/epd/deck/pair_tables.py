"""Pair tables: cutoffs from the cutoff rule, the sum of the pair terms tabulated per type pair, the felt report."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING

import numpy as np

from .. import __version__
from .. import lammps_units as U
from ..constants import K_B
from ..contract import TABLE_FILE, TABLE_FILE_FAR
from ..errors import InputError
from ..pair_potential import Cutoff, FeltLandscape, cutoff_gap, felt_landscape, pair_potential
from ..tables import PairSpec, default_table_cache, table_file_text, tabulate_pairs

if TYPE_CHECKING:
    from .model import Model


def _pair_functions(model, ti, tj):
    """Force (1e-9 N) and energy (1e-15 J) of type pair (ti, tj) as functions of r (um): the sum of the pair terms.

    The terms hold the force below h_min (energy continued linearly): one kink, at contact + h_min.
    """
    a_sum = model.classes[(ti - 1) % len(model.classes)].radius_m + model.classes[(tj - 1) % len(model.classes)].radius_m
    pot = pair_potential(model.pair_effects, model.particle_state(ti), model.particle_state(tj), model.medium, None)

    def force(r_um):
        return U.force_to_lammps(pot.ideal_force(U.length_from_lammps(np.asarray(r_um, dtype=float)) - a_sum))

    def energy(r_um):
        return U.energy_to_lammps(pot.ideal_energy(U.length_from_lammps(np.asarray(r_um, dtype=float)) - a_sum))

    return force, energy


def pair_key(model, ti, tj) -> str:
    """What the table of type pair (ti, tj) depends on besides its range and N: pair terms, states, medium."""
    m = model.medium
    states = [[(st := model.particle_state(t)).radius_m, st.zeta_V, st.kappa_per_m] for t in (ti, tj)]
    return json.dumps({"pair_effects": {e.name: dict(e.params) for e in model.pair_effects}, "states": states,
                       "medium": [m.hamaker_J, m.eps_r, m.temperature_K, m.h_min_m], "units": "micro"},
                      sort_keys=True, default=repr)


def _cutoffs(model: Model) -> None:
    """Table cutoffs from the cutoff rule (epd.pair_potential.cutoff_gap) over every type pair (and wall type)."""
    if not model.pair_effects:
        return
    num = model.data["numerics"]
    kT = model.medium.kT
    model.pair_cutoff, model.wall_cutoff = _cutoff_rule(model)
    for what, c in (("pair", model.pair_cutoff), ("electrode wall", model.wall_cutoff)):
        if c is not None and c.capped:
            model.warnings.append(
                f"{what.upper()} TABLES TRUNCATED: numerics.max_cutoff_nm = {num['max_cutoff_nm']:g} nm caps the "
                f"{what} tables where the omitted forces still carry {c.omitted_J / kT:.3g} kT (> "
                f"numerics.cutoff_tolerance_kT = {num['cutoff_tolerance_kT']:g} kT); the particles feel a potential "
                f"shifted by up to that much; max_cutoff_nm >= {c.h_wanted_m * 1e9:.5g} nm removes the truncation")


def _cutoff_rule(model: Model) -> tuple[Cutoff, Cutoff | None]:
    """(pair cutoff, wall cutoff or None) of the model's current state bins (the cutoff rule, no warnings)."""
    num = model.data["numerics"]
    tol, cap, hmin = num["cutoff_tolerance_kT"] * model.medium.kT, num["max_cutoff_nm"] * 1e-9, model.medium.h_min_m
    types = range(1, model.n_types + 1)
    pair = cutoff_gap([model.pair_terms(ti, tj) for ti in types for tj in types if tj >= ti], hmin, tol, cap)
    wall = cutoff_gap([model.wall_terms(t) for t in types], hmin, tol, cap) if model.wall_dlvo else None
    return pair, wall


def table_range_um(model, ci, cj):
    """(r_inner, r_cut, r_split or None, r_kink) in um for size classes ci, cj (1-based)."""
    num = model.data["numerics"]
    a1, a2 = model.classes[ci - 1].radius_m, model.classes[cj - 1].radius_m
    contact_um = U.length_to_lammps(a1 + a2)
    h_cut = model.pair_cut.h_used_m
    r_cut = round(contact_um + U.length_to_lammps(h_cut), 6)
    r_inner = round(contact_um * (1.0 - num["table_inner_overlap"]), 6)
    hmin_um = U.length_to_lammps(num["h_min_nm"] * 1e-9)
    kink = contact_um + hmin_um
    # near segment: the steep 1/h^2 region of vdW (and a short-ranged EDL) from the deepest overlap to
    # 20 h_min; far segment: everything beyond (smooth on the scale of h and 1/kappa)
    h_split = 20.0 * hmin_um
    r_split = round(contact_um + h_split, 6)
    if r_split > contact_um + 0.5 * (r_cut - contact_um):
        r_split = None
    return r_inner, r_cut, r_split, kink


def force_floor_lammps(model, fmax_lammps: float = 0.0) -> float:
    """``|F|`` floor of the relative table error (LAMMPS force units).

    max(1e-3 x the largest ``|F|`` of any table at h >= h_min, 0.01 kT kappa_max): near the barrier the
    total force crosses zero between a vdW and an EDL force that are each orders of magnitude larger,
    so a relative error of the total is meaningless there; below the floor errors count as absolute
    (tolerance x floor, e.g. 1e-4 x 1.6e-11 N = 1.6e-15 N for the paper's particles, far below kT kappa).
    """
    T = model.data["suspension"]["temperature_K"]
    kmax = max(b.kappa_per_m for b in model.bins)
    return float(max(1e-3 * fmax_lammps, U.force_to_lammps(0.01 * K_B * T * kmax)))


def _build_tables(model: Model) -> None:
    if not model.has_tables:
        return
    num = model.data["numerics"]
    S = len(model.classes)
    hmin_um = U.length_to_lammps(num["h_min_nm"] * 1e-9)
    fmax = 0.0
    for ti in range(1, model.n_types + 1):
        for tj in range(ti, model.n_types + 1):
            ci, cj = (ti - 1) % S + 1, (tj - 1) % S + 1
            r_in, r_cut, _, _ = table_range_um(model, ci, cj)
            a_sum = U.length_to_lammps(model.classes[ci - 1].radius_m + model.classes[cj - 1].radius_m)
            r = a_sum + hmin_um + np.geomspace(1e-7, r_cut - a_sum - hmin_um, 2000) - 1e-7
            fmax = max(fmax, float(np.max(np.abs(_pair_functions(model, ti, tj)[0](r)))))
    floor = force_floor_lammps(model, fmax)
    specs, pairs = [], []
    split_any = []
    for ti in range(1, model.n_types + 1):
        for tj in range(ti, model.n_types + 1):
            ci, cj = (ti - 1) % S + 1, (tj - 1) % S + 1
            split_any.append(table_range_um(model, ci, cj)[2] is not None)
    use_split = all(split_any)
    for ti in range(1, model.n_types + 1):
        for tj in range(ti, model.n_types + 1):
            ci, cj = (ti - 1) % S + 1, (tj - 1) % S + 1
            r_in, r_cut, r_split, kink = table_range_um(model, ci, cj)
            f, e = _pair_functions(model, ti, tj)
            kw = f"DLVO_{ti}_{tj}"
            specs.append(PairSpec(kw, f, e, r_in, r_cut, r_split=r_split if use_split else None, force_floor=floor,
                                  r_kink=kink, key=pair_key(model, ti, tj)))
            pairs.append((ti, tj, kw, r_cut, r_split if use_split else None))
    if model.table_cache is None:
        model.table_cache = default_table_cache()
    tables, n_levels = tabulate_pairs(specs, rel_tol=num["table_tolerance"], n_max=num["table_max_points"],
                                      cache=model.table_cache)
    model.tables, model.table_n, model.table_pairs = tables, n_levels, pairs
    worst = max(t.max_rel_force_error for t in tables)
    for t in tables:
        for s in t.segments:
            if not (np.all(np.isfinite(s.energy)) and np.all(np.isfinite(s.force))):
                raise InputError("numerics", t.keyword, "finite table values (check h_min_nm and the cutoffs)")
    model.table_report = {"n_tables": len(tables), "points": list(n_levels), "split": use_split,
                          "max_rel_force_error": worst, "force_floor_N": float(U.force_from_lammps(floor)),
                          "tolerance": num["table_tolerance"]}
    if model.bin_merge is not None:
        model.table_report["state_bins"] = model.bin_merge.to_dict()
    model.table_report["bytes"] = sum(len(t.encode()) for t in _table_files(model).values())
    _felt_report(model)


def _felt_report(model: Model) -> None:
    """Cutoff and felt landscape of every pair of state bins (and size classes) into table_report."""
    num, kT = model.data["numerics"], model.medium.kT
    c = model.pair_cut
    lands = []
    at_cut: dict[str, float] = {}  # |V| of each term at the cutoff, worst type pair (kT)
    S = len(model.classes)
    for ti in range(1, model.n_types + 1):
        for tj in range(ti, model.n_types + 1):
            for term in model.pair_terms(ti, tj):
                v = abs(float(np.asarray(term.energy(np.array([c.h_used_m])))[0])) / kT
                at_cut[term.name] = max(at_cut.get(term.name, 0.0), v)
            land = felt_landscape(model.felt_pair(ti, tj), kT)
            (bi, ci), (bj, cj) = divmod(ti - 1, S), divmod(tj - 1, S)
            lands.append({"types": [ti, tj], "bins": [bi, bj], "size_classes": [ci + 1, cj + 1], **land.to_dict(),
                          "summary": land.summary()})
    model.table_report.update({
        "cutoff_h_nm": c.h_used_m * 1e9, "cutoff_wanted_h_nm": c.h_wanted_m * 1e9,
        "cutoff_tolerance_kT": num["cutoff_tolerance_kT"], "omitted_kT": c.omitted_J / kT,
        "truncated": c.capped, "truncated_kT": at_cut, "felt_landscapes": lands,
        "cutoff_note": (f"cutoff rule: tables end {c.h_used_m * 1e9:.4g} nm beyond contact, where the omitted work "
                        f"is {c.omitted_J / kT:.3g} kT (tolerance numerics.cutoff_tolerance_kT = "
                        f"{num['cutoff_tolerance_kT']:g} kT" + (f"; CAPPED, the rule wants {c.h_wanted_m * 1e9:.5g} nm"
                                                                if c.capped else "") + ")")})


def felt_landscapes(model: Model) -> list[FeltLandscape]:
    """Felt landscapes of every type pair (ti <= tj), in table order."""
    return [felt_landscape(model.felt_pair(ti, tj), model.medium.kT)
            for ti in range(1, model.n_types + 1) for tj in range(ti, model.n_types + 1)]


def _table_files(model) -> dict[str, str]:
    if not model.tables:
        return {}
    hdr = (f"DLVO pair tables of scene {model.scene.name} (epd {__version__}); units micro: r um, E 1e-15 J, "
           f"F 1e-9 N\nworst relative force error {model.table_report['max_rel_force_error']:.3e} "
           f"(floor {model.table_report['force_floor_N']:.3e} N)")
    files = {TABLE_FILE: table_file_text(model.tables, 0, hdr)}
    if model.table_report["split"]:
        files[TABLE_FILE_FAR] = table_file_text(model.tables, 1, hdr + "\nfar segments (hybrid/overlay)")
    return files
