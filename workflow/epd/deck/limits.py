"""Stability limits of the time step (see the package docstring, "Time step")."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .. import lammps_units as U
from ..constants import K_B
from ..errors import InputError
from ..pair_potential import felt_landscape
from ..physics import contact, electrochem, mobility
from .pair_tables import _pair_functions, table_range_um
from .wall_tables import _wall_functions, wall_range_um

if TYPE_CHECKING:
    from .model import Model


WELL_RESOLUTION = 0.1  # sqrt(2 D dt) <= this / kappa


BARRIER_KT = 15.0


OVERLAP_MARGIN = 3.0  # the tables reach this many times the Hertz overlap under the largest load


# ---------------------------------------------------------------------------------------------
# time step


def _max_restoring_stiffness(model) -> tuple[float, float, float]:
    """(max restoring DLVO stiffness N/m, max attraction N, max repulsion N) over h >= h_min, all pairs."""
    kmax, fatt, frep = 0.0, 0.0, 0.0
    hmin = model.data["numerics"]["h_min_nm"] * 1e-9
    S = len(model.classes)
    for ti in range(1, model.n_types + 1):
        for tj in range(ti, model.n_types + 1):
            ci, cj = (ti - 1) % S + 1, (tj - 1) % S + 1
            r_in, r_cut, _, _ = table_range_um(model, ci, cj)
            a_sum = (model.classes[ci - 1].radius_m + model.classes[cj - 1].radius_m) * 1e6
            h = hmin * 1e6 + np.geomspace(1e-6, r_cut - a_sum - hmin * 1e6, 6000) - 1e-6
            r = a_sum + h
            f = U.force_from_lammps(_pair_functions(model, ti, tj)[0](r))
            dfdh = np.gradient(f, h * 1e-6)
            kmax = max(kmax, float(np.max(-dfdh)))
            fatt = max(fatt, float(np.max(-f)))
            frep = max(frep, float(np.max(f)))
    return max(kmax, 0.0), max(fatt, 0.0), frep


def _round_down_2_digits(x: float) -> float:
    """x rounded *down* to two significant digits (a step never rounds above its limit)."""
    e = math.floor(math.log10(x)) - 1
    return math.floor(x / 10.0**e * (1 + 1e-12)) * 10.0**e


def _time_step(model: Model) -> None:
    d, names = model.data, model.names
    num = d["numerics"]
    T = d["suspension"]["temperature_K"]
    gmin = min(c.gamma for c in model.classes)
    mmin = min(c.mass for c in model.classes)
    amin = min(c.radius_m for c in model.classes)
    limits, notes = {}, []
    push = 0.0
    if "drift" in names:
        zmax = max(abs(b.zeta_V) for b in model.bins)
        kmax_b = max(b.kappa_per_m for b in model.bins)
        field_max = model.field_ref_V_m
        if "electrolysis" in names:
            t = d["process"]["duration_s"] * np.linspace(0, 1, 201) ** 2
            field_max = max(field_max, float(np.max(electrochem.local_state(model.conditions, 0.0, t).field_V_m)))
        amax = max(c.radius_m for c in model.classes)
        push += float(mobility.drift_force(zmax, kmax_b, amax, field_max, d["suspension"]["viscosity_Pa_s"],
                                           d["suspension"]["eps_r"]))
    if "gravity" in names:
        g = model.scene.effect_parameters("gravity")["g_m_s2"]
        drho = abs(d["particles"]["density_kg_m3"] - d["suspension"]["fluid_density_kg_m3"])
        push += max(drho * 4 / 3 * math.pi * c.radius_m**3 * g for c in model.classes)
    k_w, f_att_w, wall_reachable = 0.0, 0.0, False
    if model.wall_dlvo:
        k_w, f_att_w, wall_reachable = _wall_stiffness(model, push)
        if k_w > 0:
            if model.integrator == "brownian":
                limits["overdamped electrode DLVO stiffness gamma/k"] = float(contact.overdamped_dt_limit(gmin, k_w))
            else:
                limits["inertial electrode DLVO sqrt(m/k)"] = float(np.sqrt(mmin / k_w))
    k_dlvo, f_att, f_rep = (0.0, 0.0, 0.0)
    if model.has_tables:
        k_dlvo, f_att, f_rep = _max_restoring_stiffness(model)
        if k_dlvo > 0:
            if model.integrator == "brownian":
                limits["overdamped DLVO restoring stiffness gamma/k"] = float(contact.overdamped_dt_limit(gmin, k_dlvo))
            else:
                limits["inertial DLVO sqrt(m/k)"] = float(np.sqrt(mmin / k_dlvo))
    if "contact" in names:
        reachable = True
        if model.has_tables and f_rep > push:
            reachable = False  # reachable if any state bin has no barrier above BARRIER_KT
            c_min = min(model.classes, key=lambda c: c.radius_m).index
            for bb in model.bins:
                t = model.type_id(bb.index, c_min)
                land = felt_landscape(model.felt_pair(t, t), K_B * T)
                if land.barrier_kT is None or land.barrier_kT <= BARRIER_KT:
                    reachable = True
        load = push + (f_att if reachable else 0.0) + K_B * T / (amin * 1e-2)
        e_star_w = float(contact.effective_modulus(model.young_used_Pa, d["particles"]["poisson"]))
        k_c = 0.0
        load_w = push + (f_att_w if wall_reachable else 0.0) + K_B * T / (amin * 1e-2)
        for R, ld in ([(amin / 2.0, load)] + ([(amin, load_w)] if "electrode" in names else [])):
            delta = float(contact.hertz_overlap_for_force(ld, e_star_w, R))
            k_c = max(k_c, float(contact.hertz_stiffness(delta, e_star_w, R)))
            if R == amin / 2.0:
                model.contact_overlap_frac = delta / (2.0 * amin)
            else:
                model.wall_overlap_frac = delta / amin
        if model.wall_dlvo:
            notes.append(f"electrode: load {load_w:.3e} N"
                         f"{' (+ sphere-plate attraction)' if wall_reachable else ''}, Hertz overlap "
                         f"{100 * model.wall_overlap_frac:.3g} % of the radius")
        notes.append(f"Hertz stiffness {k_c:.3e} N/m at the load {load:.3e} N (push {push:.3e} N"
                     f"{', + DLVO attraction' if reachable else ', primary minimum behind a barrier'}); overlap "
                     f"{100 * model.contact_overlap_frac:.3g} % of the contact distance")
        inner = num["table_inner_overlap"]
        if model.has_tables and OVERLAP_MARGIN * model.contact_overlap_frac > inner:
            # a contact softened below the DLVO attraction sinks deeper than the tables reach: LAMMPS would stop
            # mid-run ("Pair distance < table inner cutoff") the first time two particles coagulate
            need = num["contact_softening"] * (OVERLAP_MARGIN * model.contact_overlap_frac / inner) ** 1.5
            raise InputError("numerics.contact_softening", num["contact_softening"],
                             f">= {need:.2g}: the Hertz overlap under the largest load ({load:.3g} N"
                             f"{', DLVO attraction in the primary minimum' if reachable else ''}) is "
                             f"{100 * model.contact_overlap_frac:.3g} % of the contact distance, deeper than "
                             f"numerics.table_inner_overlap/{OVERLAP_MARGIN:g} = {100 * inner / OVERLAP_MARGIN:.3g} %"
                             f"; stiffen the contact or raise table_inner_overlap to "
                             f">= {OVERLAP_MARGIN * model.contact_overlap_frac:.2g} (more table points)")
        if model.wall_dlvo and OVERLAP_MARGIN * model.wall_overlap_frac > 2.0 * inner:
            need = num["contact_softening"] * (OVERLAP_MARGIN * model.wall_overlap_frac / (2.0 * inner)) ** 1.5
            raise InputError("numerics.contact_softening", num["contact_softening"],
                             f">= {need:.2g}: the Hertz overlap with the cathode under the largest load ({load_w:.3g} N"
                             f"{', sphere-plate DLVO attraction' if wall_reachable else ''}) is "
                             f"{100 * model.wall_overlap_frac:.3g} % of the radius, deeper than the electrode tables "
                             f"reach (2 x numerics.table_inner_overlap/{OVERLAP_MARGIN:g} = "
                             f"{200 * inner / OVERLAP_MARGIN:.3g} %); stiffen the contact or raise table_inner_overlap "
                             f"to >= {OVERLAP_MARGIN * model.wall_overlap_frac / 2:.2g}")
        if model.integrator == "brownian":
            limits["overdamped contact gamma/k_Hertz"] = float(contact.overdamped_dt_limit(gmin, k_c))
        else:
            limits["inertial contact sqrt(m/k_Hertz)"] = float(np.sqrt(mmin / k_c))
    if model.integrator == "dem" and ("drag" in names):
        limits["inertial drag 2m/gamma"] = 2.0 * mmin / max(c.gamma for c in model.classes)
    if "brownian" in names and model.has_tables:
        kmax = max(b.kappa_per_m for b in model.bins)
        dmax = max(c.D for c in model.classes)
        limits["DLVO well resolution sqrt(2 D dt) <= 0.1/kappa"] = (WELL_RESOLUTION / kmax) ** 2 / (2.0 * dmax)
    limit = min(limits.values()) if limits else math.inf
    dt = num["dt_s"]
    if dt == "auto":
        if not math.isfinite(limit):
            dt = 1e-6
            notes.append("no stiff interaction: auto dt = 1e-6 s")
        else:
            dt = _round_down_2_digits(num["dt_safety"] * limit)
    elif dt > limit:
        which = min(limits, key=limits.get)
        suggest = _round_down_2_digits(num["dt_safety"] * limit)
        if not num["allow_unstable_dt"]:
            raise InputError("numerics.dt_s", dt, f"<= {limit:.3g} s ({which}); try dt_s: {suggest:g} or 'auto' "
                             "(or soften contacts with numerics.contact_softening)")
        model.warnings.append(f"UNSTABLE TIME STEP (numerics.allow_unstable_dt): dt = {dt:.3g} s is {dt / limit:.3g} x "
                              f"the limit {limit:.3g} s ({which}); expect the run to stop; stable: dt_s {suggest:g}")
    model.dt_s, model.dt_limits, model.dt_notes = float(dt), limits, notes
    duration = d["process"]["duration_s"]
    model.n_steps = max(1, int(math.ceil(duration / dt - 1e-9)))
    out = d["outputs"]

    def every(key):
        return max(1, min(model.n_steps, int(round(out[key] / dt))))

    model.every = {"dump": every("dump_interval_s"), "restart": every("restart_interval_s"),
                   "thermo": every("thermo_interval_s")}


def _wall_stiffness(model, push) -> tuple[float, float, bool]:
    """(max restoring stiffness N/m, max attraction N, primary minimum at the wall reachable) over all types."""
    T = model.data["suspension"]["temperature_K"]
    hmin = model.data["numerics"]["h_min_nm"] * 1e-9
    kmax = fatt = 0.0
    reachable = False
    for t in range(1, model.n_types + 1):
        c = (t - 1) % len(model.classes) + 1
        a = model.classes[c - 1].radius_m
        y_cut = wall_range_um(model, c)[1]
        h = hmin + np.geomspace(1e-12, y_cut * 1e-6 - a - hmin, 6000) - 1e-12
        _, _, force_N, energy_J = _wall_functions(model, t)
        f = force_N(h)
        kmax = max(kmax, float(np.max(-np.gradient(f, h))))
        fatt = max(fatt, float(np.max(-f)))
        barrier = float(np.max(energy_J(h))) / (K_B * T)
        if barrier <= BARRIER_KT or float(np.max(f)) <= push:
            reachable = True
    return max(kmax, 0.0), fatt, reachable
