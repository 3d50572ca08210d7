"""Stability limits of the time step (see the package docstring, "Time step")."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .. import lammps_units as U
from ..constants import K_B
from ..effects.base import Loads
from ..errors import InputError
from ..pair_potential import felt_landscape
from ..physics import contact
from ..presets import dt_origin
from .pair_tables import _pair_functions, table_range_um
from .wall_tables import _wall_functions, wall_range_um

if TYPE_CHECKING:
    from .model import Model


BARRIER_KT = 15.0
#: Largest multiple of the smallest limit a time step may take (numerics.dt_safety, an explicit dt_s). The limits
#: are accuracy limits: for a gamma/k limit, overdamped explicit Euler multiplies a contact's deviation by
#: 1 - dt k/gamma per step, monotone up to 1x, oscillating but decaying below 2x (``|1 - 1.8|`` = 0.8 per step), growing
#: beyond. 1.8 keeps a 10 % margin under 2 for the stiffness at the largest load; the reduced accuracy study kept
#: the three paper scenes' outcomes at 2x and lost paper_stable at 4x. A limit may cap it lower where a smaller
#: margin was measured (Model.dt_limit_caps: the unbonded contact at 1.4x, a contact bonded by a reachable primary
#: minimum at 1x, effects/contact.py); an explicit dt_s obeys the same caps.
DT_SAFETY_MAX = 1.8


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
            a_sum = U.length_to_lammps(model.classes[ci - 1].radius_m + model.classes[cj - 1].radius_m)
            hmin_l = U.length_to_lammps(hmin)
            h = hmin_l + np.geomspace(1e-6, r_cut - a_sum - hmin_l, 6000) - 1e-6  # LAMMPS lengths
            r = a_sum + h
            f = U.force_from_lammps(_pair_functions(model, ti, tj)[0](r))
            dfdh = np.gradient(f, U.length_from_lammps(h))
            kmax = max(kmax, float(np.max(-dfdh)))
            fatt = max(fatt, float(np.max(-f)))
            frep = max(frep, float(np.max(f)))
    return max(kmax, 0.0), max(fatt, 0.0), frep


def _round_down_2_digits(x: float) -> float:
    """x rounded *down* to two significant digits (a step never rounds above its limit)."""
    e = math.floor(math.log10(x)) - 1
    return math.floor(x / 10.0**e * (1 + 1e-12)) * 10.0**e


def _caps(model: Model, limits: dict[str, float]) -> dict[str, tuple[float, str]]:
    """Each limit's largest multiple and why (name -> (cap, why)): ``DT_SAFETY_MAX`` unless its effect measured a
    smaller margin (``Model.dt_limit_caps``); every limit of an inertial integrator 1x (each is half the linear
    stability edge of its mode in both integrators, but the margin above 1x is measured for overdamped Euler only,
    in the study's 2x runs)."""
    if not model.overdamped:
        return {k: (1.0, "the margin above 1x is measured for the overdamped integrator only") for k in limits}
    return {k: model.dt_limit_caps.get(k, (DT_SAFETY_MAX, "")) for k in limits}


def _scaled(safety: float, limits: dict[str, float], caps: dict[str, tuple[float, str]]) -> dict[str, float]:
    """Each limit times ``safety``, but at most its cap times itself."""
    return {k: v * min(safety, caps[k][0]) for k, v in limits.items()}


def _time_step(model: Model) -> None:
    """dt from the limits: the generic DLVO ones (pair and wall tables) and those every effect declares."""
    d = model.data
    num = d["numerics"]
    T = d["suspension"]["temperature_K"]
    gmin = min(c.gamma for c in model.classes)
    small = model.lightest_class
    limits: dict[str, float] = {}
    model.dt_notes = notes = []
    push = float(sum(e.max_load_N(model) for e in model.effects))
    k_w, f_att_w, wall_reachable = 0.0, 0.0, False
    if model.wall_dlvo:
        k_w, f_att_w, wall_reachable = _wall_stiffness(model, push)
        if k_w > 0:
            if model.overdamped:
                limits["overdamped electrode DLVO stiffness gamma/k"] = float(contact.overdamped_dt_limit(gmin, k_w))
            else:
                limits["inertial electrode DLVO stiffness, with drag"] = float(
                    contact.inertial_dt_limit(small.mass, k_w, small.gamma))
    k_dlvo, f_att, f_rep = (0.0, 0.0, 0.0)
    reachable = True
    if model.has_tables:
        k_dlvo, f_att, f_rep = _max_restoring_stiffness(model)
        if k_dlvo > 0:
            if model.overdamped:
                limits["overdamped DLVO restoring stiffness gamma/k"] = float(contact.overdamped_dt_limit(gmin, k_dlvo))
            else:
                limits["inertial DLVO restoring stiffness, with drag"] = float(
                    contact.inertial_dt_limit(small.mass, k_dlvo, small.gamma))
        if f_rep > push:
            reachable = False  # the primary minimum is reachable if any state bin has no barrier above BARRIER_KT
            c_min = min(model.classes, key=lambda c: c.radius_m).index
            for bb in model.bins:
                t = model.type_id(bb.index, c_min)
                land = felt_landscape(model.felt_pair(t, t), K_B * T)
                if land.barrier_kT is None or land.barrier_kT <= BARRIER_KT:
                    reachable = True
    lands: tuple = ()
    if model.has_tables:  # every pair of atom types (state bins x size classes) can meet, and every type the cathode
        kT = K_B * T
        lands = tuple(felt_landscape(model.felt_pair(ti, tj), kT)
                      for ti in range(1, model.n_types + 1) for tj in range(ti, model.n_types + 1))
        if model.wall_dlvo:
            lands += tuple(felt_landscape(model.felt_wall(t), kT) for t in range(1, model.n_types + 1))
    loads = Loads(push, f_att, reachable, f_att_w, wall_reachable, lands)
    for e in model.effects:
        limits.update(e.dt_limits(model, loads))
    limit = min(limits.values()) if limits else math.inf
    which = min(limits, key=lambda k: limits[k]) if limits else ""
    dt = num["dt_s"]
    unstable = False
    caps = _caps(model, limits)
    if dt == "auto":
        if not math.isfinite(limit):
            dt = 1e-6
            notes.append("no stiff interaction: auto dt = 1e-6 s")
        else:
            scaled = _scaled(num["dt_safety"], limits, caps)
            binding = min(scaled, key=lambda k: scaled[k])
            dt = _round_down_2_digits(scaled[binding])
            cap, why = caps[binding]
            if num["dt_safety"] > cap:
                notes.append(f"numerics.dt_safety {num['dt_safety']:g} capped at {cap:g} x the {binding} limit: {why}")
    elif limits and dt > (bound := min((bounds := _scaled(DT_SAFETY_MAX, limits, caps)).values())):
        # an explicit step obeys the same caps as dt_safety: the largest multiple each limit was measured to take
        at = min(bounds, key=lambda k: bounds[k])
        suggest = _round_down_2_digits(min(num["dt_safety"], 1.0) * limit)
        if not num["allow_unstable_dt"]:
            raise InputError("numerics.dt_s", dt, f"<= {bound:.3g} s ({bound / limits[at]:.2g} x the limit "
                             f"{limits[at]:.3g} s, {at}); try dt_s: {suggest:g} or 'auto' "
                             "(or soften contacts with numerics.contact_softening)")
        unstable = True
        model.warnings.append(f"UNSTABLE TIME STEP (numerics.allow_unstable_dt): dt = {dt:.3g} s is {dt / limit:.3g} x "
                              f"the limit {limit:.3g} s ({which}); expect the run to stop; stable: dt_s {suggest:g}")
    if not unstable and math.isfinite(limit) and dt > limit:
        model.warnings.append(
            f"TIME STEP BEYOND THE ACCURACY LIMIT: dt = {dt:.3g} s is {dt / limit:.3g} x the limit {limit:.3g} s "
            f"({which}; {dt_origin(num)}): contacts relax with overshoot; explicit Euler is linearly stable below 2x, "
            "but in the accuracy study deposits under a strong field blew up at 1.4x the contact limit (2 of 24 "
            "flocculated runs) and beyond; if the run stops, lower numerics.dt_safety")
    model.dt_s, model.dt_limits = float(dt), limits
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
        h = hmin + np.geomspace(1e-12, U.length_from_lammps(y_cut) - a - hmin, 6000) - 1e-12
        _, _, force_N, energy_J = _wall_functions(model, t)
        f = force_N(h)
        kmax = max(kmax, float(np.max(-np.gradient(f, h))))
        fatt = max(fatt, float(np.max(-f)))
        barrier = float(np.max(energy_J(h))) / (K_B * T)
        if barrier <= BARRIER_KT or float(np.max(f)) <= push:
            reachable = True
    return max(kmax, 0.0), fatt, reachable
