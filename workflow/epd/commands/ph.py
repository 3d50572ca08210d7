"""``epd ph``: pH, Debye length and local field in front of the cathode (paper Eqs. 9-13).

Example::

    epd ph --ph0 4 --current-density-mA-cm2 0.2 --mg-mM 0 --time-s 0.5 --closure equilibrium --json
    epd ph --ph0 4.3 --mg-mM 0.02 --plot fig2.png
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from ..errors import InputError, UserError
from ..physics.electrochem import (
    CLOSURES,
    PROFILES,
    CathodeConditions,
    base_inventory_mol_m2,
    local_state,
    nernst_layer_thickness_m,
    ph_crossing_time_s,
    surface_excess_mol_m3,
)
from .output import check_output_file

IEP_DEFAULT = 6.3  # ZrO2 isoelectric point (shared/physics.md)
MAX_POINTS = 100_000
_FIELD_TO_OPTION = {
    "ph0": "--ph0",
    "mg_mol_m3": "--mg-mM",
    "current_density_A_m2": "--current-density-mA-cm2",
    "temperature_K": "--temperature-K",
    "closure": "--closure",
    "profile": "--profile",
    "plot": "--plot",
}


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "ph",
        help="pH, Debye length and field profiles at the cathode (Eqs. 9-13)",
        description=__doc__.splitlines()[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument("--ph0", type=float, default=4.3, help="initial (bulk) pH, 0 < pH0 < 14")
    p.add_argument("--current-density-mA-cm2", type=float, default=0.2, help="cathode current density j >= 0")
    p.add_argument("--mg-mM", type=float, default=0.02, help="dissolved Mg(OH)2 in mmol/l (>= 0)")
    p.add_argument("--time-s", type=float, default=2.0, help="time since the current was switched on (>= 0)")
    p.add_argument("--closure", choices=CLOSURES, default="paper", help="pH closure")
    p.add_argument("--profile", choices=PROFILES, default="linear", help="base profile: Eq. 13 or exact ierfc")
    p.add_argument("--temperature-K", type=float, default=298.0, help="temperature for kappa and conductivity")
    p.add_argument("--x-max-um", type=float, default=None, help="profile range (default 3 Nernst layers)")
    p.add_argument("--points", type=int, default=201, help=f"number of x points, 2..{MAX_POINTS}")
    p.add_argument("--target-pH", type=float, default=IEP_DEFAULT, help="report when the surface reaches this pH")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.add_argument("--plot", metavar="FILE", default=None, help="draw pH(x) at 0.1, 0.5, 1, 2 s and --time-s (.png/.pdf)")
    p.set_defaults(func=run)


def _check(option, value, allowed, ok):
    if value is None or not math.isfinite(value) or not ok(value):
        raise UserError(f"{option}: {value!r} is not allowed; {allowed}")


def _validate(args) -> None:
    _check("--ph0", args.ph0, "0 < pH0 < 14", lambda v: 0.0 < v < 14.0)
    _check("--current-density-mA-cm2", args.current_density_mA_cm2, "finite >= 0 (mA/cm^2)", lambda v: v >= 0.0)
    _check("--mg-mM", args.mg_mM, "finite >= 0 (mmol/l)", lambda v: v >= 0.0)
    _check("--time-s", args.time_s, "finite >= 0 (s)", lambda v: v >= 0.0)
    _check("--temperature-K", args.temperature_K, "finite > 0 (K)", lambda v: v > 0.0)
    if args.x_max_um is not None:
        _check("--x-max-um", args.x_max_um, "finite > 0 (um)", lambda v: v > 0.0)
    _check("--points", float(args.points), f"an integer 2..{MAX_POINTS}", lambda v: 2 <= v <= MAX_POINTS)
    _check("--target-pH", args.target_pH, "0 < pH < 14", lambda v: 0.0 < v < 14.0)
    if args.plot is not None:
        check_output_file("--plot", args.plot)


def _as_user_error(exc: InputError) -> UserError:
    option = _FIELD_TO_OPTION.get(exc.field, exc.field)
    return UserError(f"{option}: {exc.value!r} is not allowed; {exc.allowed}")


def _compute(args) -> dict:
    cond = CathodeConditions.from_lab_units(
        args.ph0,
        mg_mM=args.mg_mM,
        current_density_mA_cm2=args.current_density_mA_cm2,
        temperature_K=args.temperature_K,
        closure=args.closure,
        profile=args.profile,
    )
    from ..plotting.ph_profile import DEFAULT_TIMES_S

    plot_times = sorted(set(DEFAULT_TIMES_S) | {args.time_s}) if args.plot else [args.time_s]
    if args.x_max_um is not None:
        x_max = args.x_max_um * 1e-6
    else:
        dn = float(nernst_layer_thickness_m(max(plot_times), cond.D_profile))
        x_max = 3.0 * dn if dn > 0.0 else 100e-6
    x = np.linspace(0.0, x_max, args.points)
    t = args.time_s
    st = local_state(cond, x, t)
    j = cond.current_density_A_m2
    t_cross = ph_crossing_time_s(cond, args.target_pH)
    out = {
        "inputs": {
            "ph0": cond.ph0,
            "current_density_mA_cm2": args.current_density_mA_cm2,
            "current_density_A_m2": j,
            "mg_mM": cond.mg_mol_m3,
            "time_s": t,
            "temperature_K": cond.temperature_K,
            "closure": cond.closure,
            "profile": cond.profile,
            "D_profile_m2_s": cond.D_profile,
        },
        "surface_pH": float(st.pH[0]),
        "bulk_pH": cond.ph0,
        "nernst_layer_um": float(nernst_layer_thickness_m(t, cond.D_profile)) * 1e6,
        "surface_excess_mM": float(surface_excess_mol_m3(j, t, cond.D_profile)),
        "target_pH": args.target_pH,
        "surface_pH_crossing_time_s": t_cross,
        "oh_inventory_mol_m2": {
            "produced": float(base_inventory_mol_m2(t, j, profile="exact")),
            "linear_profile": float(base_inventory_mol_m2(t, j, profile="linear")),
            "linear_to_exact_ratio": 2.0 / math.pi,
        },
        "pH_min": float(np.min(st.pH)),
        "pH_max": float(np.max(st.pH)),
        "x_um": (x * 1e6).tolist(),
        "pH": st.pH.tolist(),
        "c_OH_mM": st.c_OH.tolist(),
        "c_H_mM": st.c_H.tolist(),
        "debye_length_nm": (st.debye_length_m * 1e9).tolist(),
        "conductivity_S_m": st.conductivity_S_m.tolist(),
        "field_V_m": st.field_V_m.tolist(),
        "plot": None,
    }
    if args.plot:
        from ..plotting.ph_profile import plot_ph_profiles

        out["plot"] = str(plot_ph_profiles(cond, plot_times, x_max, args.plot, reference_pH=args.target_pH))
    return out


def _print_text(out: dict) -> None:
    i = out["inputs"]
    print(
        f"cathode: pH0 {i['ph0']:g}, j = {i['current_density_mA_cm2']:g} mA/cm2, Mg(OH)2 {i['mg_mM']:g} mM, "
        f"t = {i['time_s']:g} s, closure {i['closure']}, profile {i['profile']}"
    )
    print(f"  surface pH              {out['surface_pH']:.4f}   (bulk {out['bulk_pH']:g})")
    print(f"  surface OH- excess      {out['surface_excess_mM']:.4g} mM   (Eq. 11)")
    print(f"  Nernst layer            {out['nernst_layer_um']:.4g} um   (Eq. 12)")
    tc = out["surface_pH_crossing_time_s"]
    tc_txt = "not within 1000 s" if tc is None else f"at t = {tc:.4g} s"
    print(f"  surface reaches pH {out['target_pH']:g}  {tc_txt}")
    inv = out["oh_inventory_mol_m2"]
    print(
        f"  OH- produced {inv['produced']:.4g} mol/m2; linear profile holds {inv['linear_profile']:.4g} "
        f"({inv['linear_to_exact_ratio']:.4f} of it)"
    )
    n = len(out["x_um"])
    step = max(1, (n - 1) // 20)
    print(f"  {'x (um)':>10} {'pH':>8} {'c_OH (mM)':>11} {'1/kappa (nm)':>13} {'sigma (S/m)':>12} {'E (V/m)':>10}")
    for k in list(range(0, n, step)) + ([n - 1] if (n - 1) % step else []):
        print(
            f"  {out['x_um'][k]:10.2f} {out['pH'][k]:8.4f} {out['c_OH_mM'][k]:11.4g} {out['debye_length_nm'][k]:13.4g} "
            f"{out['conductivity_S_m'][k]:12.4g} {out['field_V_m'][k]:10.4g}"
        )
    if out["plot"]:
        print(f"  plot: {out['plot']}")


def run(args) -> int:
    _validate(args)
    try:
        out = _compute(args)
    except InputError as exc:
        raise _as_user_error(exc) from None
    if args.json:
        print(json.dumps(out, allow_nan=False))
    else:
        _print_text(out)
    return 0
