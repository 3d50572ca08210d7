"""``epd potential``: the DLVO pair landscape V(h) of two particles (paper Eqs. 4-8).

Example::

    epd potential --radius-nm 420 --zeta-mV 35 --debye-nm 38 --json
    epd potential --radius-nm 420 --zeta-mV 35 --ionic-strength-mM 1 --plot V.png
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from ..constants import H_MIN_DEFAULT, K_B, TEMPERATURE, WATER_EPS_R, ZRO2_HAMAKER
from ..errors import InputError
from ..physics.debye import kappa_from_ionic_strength
from ..physics.dlvo import dlvo_energy, dlvo_landscape, edl_energy, vdw_energy
from .output import check_output_file


def register(subparsers) -> None:
    p = subparsers.add_parser("potential", help="DLVO landscape of a particle pair (Eqs. 4-8)",
                              description=__doc__.splitlines()[0],
                              formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--radius-nm", type=float, default=420.0, help="particle radius a1 (1 nm .. 100 um)")
    p.add_argument("--radius2-nm", type=float, default=None, help="second radius a2 (default a1)")
    p.add_argument("--zeta-mV", type=float, default=35.0, help="surface (zeta) potential of particle 1, |zeta| <= 300 mV")
    p.add_argument("--zeta2-mV", type=float, default=None, help="zeta potential of particle 2 (default zeta1)")
    screen = p.add_mutually_exclusive_group()
    screen.add_argument("--debye-nm", type=float, default=None, help="Debye length 1/kappa (default 38 nm)")
    screen.add_argument("--ionic-strength-mM", type=float, default=None, help="ionic strength instead of --debye-nm")
    p.add_argument("--hamaker-J", type=float, default=ZRO2_HAMAKER, help="Hamaker constant (>= 0)")
    p.add_argument("--temperature-K", type=float, default=TEMPERATURE, help="temperature (> 0)")
    p.add_argument("--eps-r", type=float, default=WATER_EPS_R, help="solvent relative permittivity")
    p.add_argument("--h-min-nm", type=float, default=H_MIN_DEFAULT * 1e9, help="minimum separation (vdW hold), > 0")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--plot", metavar="FILE", default=None, help="draw V(h) to FILE (.png or .pdf)")
    p.set_defaults(func=run)


def _check(name, value, lo, hi, allowed):
    if value is None:
        return
    if not (np.isfinite(value) and lo <= value <= hi):
        raise InputError(name, value, allowed)


def _inputs(args):
    _check("--radius-nm", args.radius_nm, 1.0, 1e5, "1 nm to 100000 nm")
    _check("--radius2-nm", args.radius2_nm, 1.0, 1e5, "1 nm to 100000 nm")
    _check("--zeta-mV", args.zeta_mV, -300.0, 300.0, "-300 to 300 mV")
    _check("--zeta2-mV", args.zeta2_mV, -300.0, 300.0, "-300 to 300 mV")
    _check("--debye-nm", args.debye_nm, 0.1, 1e5, "0.1 nm to 100000 nm")
    _check("--ionic-strength-mM", args.ionic_strength_mM, 1e-9, 1e4, "1e-9 to 1e4 mM (> 0)")
    _check("--hamaker-J", args.hamaker_J, 0.0, 1e-17, "0 to 1e-17 J")
    _check("--temperature-K", args.temperature_K, 1.0, 1000.0, "1 to 1000 K")
    _check("--eps-r", args.eps_r, 1.0, 1000.0, "1 to 1000")
    _check("--h-min-nm", args.h_min_nm, 1e-3, 100.0, "0.001 to 100 nm")
    a1 = args.radius_nm * 1e-9
    a2 = (args.radius2_nm if args.radius2_nm is not None else args.radius_nm) * 1e-9
    z1 = args.zeta_mV * 1e-3
    z2 = (args.zeta2_mV if args.zeta2_mV is not None else args.zeta_mV) * 1e-3
    if args.ionic_strength_mM is not None:
        kappa = float(kappa_from_ionic_strength(args.ionic_strength_mM, args.eps_r, args.temperature_K))
    else:
        kappa = 1.0 / ((args.debye_nm if args.debye_nm is not None else 38.0) * 1e-9)
    return a1, a2, z1, z2, kappa


def _nm(x):
    return None if x is None else x * 1e9


def run(args) -> int:
    a1, a2, z1, z2, kappa = _inputs(args)
    if args.plot:
        check_output_file("--plot", args.plot)
    h_min = args.h_min_nm * 1e-9
    land = dlvo_landscape(a1, a2, z1, z2, kappa, args.hamaker_J, args.eps_r, args.temperature_K, h_min)
    out = {
        "barrier_kT": land.barrier_kT,
        "barrier_h_nm": _nm(land.barrier_h_m),
        "secondary_minimum_kT": land.secondary_minimum_kT,
        "secondary_minimum_h_nm": _nm(land.secondary_minimum_h_m),
        "energy_at_h_min_kT": land.energy_at_h_min_kT,
        "regime": land.regime,
        "debye_nm": 1e9 / kappa,
        "kappa_a": kappa * a1,
        "radius_nm": [a1 * 1e9, a2 * 1e9],
        "zeta_mV": [z1 * 1e3, z2 * 1e3],
        "h_min_nm": args.h_min_nm,
    }
    if args.plot:
        _plot(args.plot, a1, a2, z1, z2, kappa, args, land)
        out["plot"] = args.plot
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        def fmt(v, unit):
            return "none" if v is None else f"{v:.4g} {unit}"
        print(f"DLVO pair a = {a1*1e9:.4g}/{a2*1e9:.4g} nm, zeta = {z1*1e3:.4g}/{z2*1e3:.4g} mV, "
              f"1/kappa = {1e9/kappa:.4g} nm (kappa a = {kappa*a1:.4g})")
        print(f"  barrier             {fmt(land.barrier_kT, 'kT')} at h = {fmt(_nm(land.barrier_h_m), 'nm')}")
        print(f"  secondary minimum   {fmt(land.secondary_minimum_kT, 'kT')} at h = {fmt(_nm(land.secondary_minimum_h_m), 'nm')}")
        print(f"  energy at h_min     {land.energy_at_h_min_kT:.4g} kT (h_min = {args.h_min_nm:g} nm)")
        print(f"  regime              {land.regime}")
        if args.plot:
            print(f"  plot                {args.plot}")
    return 0


def _plot(path, a1, a2, z1, z2, kappa, args, land):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kT = K_B * args.temperature_K
    h_min = args.h_min_nm * 1e-9
    h = np.geomspace(h_min, max(20.0 / kappa, 300e-9), 1500)
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    ax.plot(h * 1e9, dlvo_energy(h, a1, a2, z1, z2, kappa, args.hamaker_J, args.eps_r, h_min) / kT, "k-", label="DLVO")
    ax.plot(h * 1e9, vdw_energy(h, a1, a2, args.hamaker_J, h_min) / kT, "b--", lw=1, label="van der Waals (Eq. 5)")
    ax.plot(h * 1e9, edl_energy(h, a1, a2, z1, z2, kappa, args.eps_r) / kT, "r--", lw=1, label="electrostatic (Eqs. 6-7)")
    if land.barrier_h_m is not None:
        ax.plot(land.barrier_h_m * 1e9, land.barrier_kT, "ko", ms=4)
    if land.secondary_minimum_h_m is not None:
        ax.plot(land.secondary_minimum_h_m * 1e9, land.secondary_minimum_kT, "ks", ms=4)
    top = max(10.0, (land.barrier_kT or 0.0) * 1.3)
    ax.set_ylim(-max(20.0, 1.5 * abs(land.secondary_minimum_kT or 0.0)), top)
    ax.set_xscale("log")
    ax.axhline(0, color="0.6", lw=0.5)
    ax.set_xlabel("surface separation h (nm)")
    ax.set_ylabel("V / kT")
    ax.set_title(f"a = {a1*1e9:.0f} nm, zeta = {z1*1e3:.0f} mV, 1/kappa = {1e9/kappa:.3g} nm: {land.regime}")
    ax.legend(frameon=False, fontsize=8)
    fig.savefig(path, dpi=150)
    plt.close(fig)
