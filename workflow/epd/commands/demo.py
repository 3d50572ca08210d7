"""``epd demo``: the README's main job on the small default scene.

Prints and plots the physics of the default conditions (the DLVO landscape and the pH
profile in front of the cathode, both closures), then runs the small ``default`` scene with
LAMMPS (about a minute), analyses its dump and draws the deposit (paper Fig. 3 style).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..constants import ZRO2_RADIUS

DEFAULT_CONDITIONS = dict(ph0=4.0, mg_mM=0.02, current_density_mA_cm2=0.2)


def register(subparsers) -> None:
    p = subparsers.add_parser("demo", help="the main job on the small default scene (README)",
                              description=__doc__.splitlines()[0],
                              formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("-o", "--output", default="results/default", help="output folder")
    p.add_argument("--physics-only", action="store_true", help="skip the simulation")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def physics_summary(out: Path) -> dict:
    """Landscapes and pH profiles of the default conditions; writes figures into ``out``."""
    from ..physics.dlvo import dlvo_landscape  # noqa: PLC0415 - lazy: `epd --help` starts fast
    from ..physics.electrochem import CathodeConditions, local_state, ph_crossing_time_s  # noqa: PLC0415
    from ..physics.zeta import ZetaCurve  # noqa: PLC0415

    from ..plotting.ph_profile import plot_ph_profiles

    zeta = ZetaCurve.default()
    summary = {"conditions": DEFAULT_CONDITIONS, "closures": {}}
    for closure in ("paper", "equilibrium"):
        cond = CathodeConditions.from_lab_units(DEFAULT_CONDITIONS["ph0"], mg_mM=DEFAULT_CONDITIONS["mg_mM"],
                                                current_density_mA_cm2=DEFAULT_CONDITIONS["current_density_mA_cm2"],
                                                closure=closure, profile="linear")
        rows = []
        for x_um in (0.0, 50.0, 100.0, 500.0):
            st = local_state(cond, x_um * 1e-6, 2.0)
            psi = float(zeta(st.pH))
            land = dlvo_landscape(ZRO2_RADIUS, ZRO2_RADIUS, psi, psi, float(st.kappa_per_m))
            rows.append({"x_um": x_um, "pH": float(st.pH), "zeta_mV": psi * 1e3,
                         "debye_nm": 1e9 / float(st.kappa_per_m), "field_V_m": float(st.field_V_m),
                         "barrier_kT": land.barrier_kT, "secondary_minimum_kT": land.secondary_minimum_kT,
                         "regime": land.regime})
        fig = out / f"ph_profile_{closure}.png"
        plot_ph_profiles(cond, (0.1, 0.5, 1.0, 2.0), 400e-6, fig, reference_pH=zeta.iep_pH)
        summary["closures"][closure] = {"at_2_s": rows, "iep_crossing_s": ph_crossing_time_s(cond, zeta.iep_pH),
                                        "figure": str(fig)}
    return summary


def run(args) -> int:
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    summary = physics_summary(out)
    print(f"Default conditions: pH0 {DEFAULT_CONDITIONS['ph0']}, Mg(OH)2 {DEFAULT_CONDITIONS['mg_mM']} mM, "
          f"j = {DEFAULT_CONDITIONS['current_density_mA_cm2']} mA/cm2, a = 420 nm, after 2 s of current")
    for closure, res in summary["closures"].items():
        t = res["iep_crossing_s"]
        print(f"\n[{closure} closure] surface reaches the IEP after: {'never (1000 s)' if t is None else f'{t:.3g} s'}")
        print(f"  {'x (um)':>8} {'pH':>6} {'zeta (mV)':>9} {'1/kappa (nm)':>12} {'E (V/m)':>9} {'barrier (kT)':>12} regime")
        for r in res["at_2_s"]:
            b = "none" if r["barrier_kT"] is None else f"{r['barrier_kT']:.1f}"
            print(f"  {r['x_um']:8.0f} {r['pH']:6.2f} {r['zeta_mV']:9.1f} {r['debye_nm']:12.1f} {r['field_V_m']:9.1f} {b:>12} {r['regime']}")
        print(f"  figure: {res['figure']}")
    (out / "physics_summary.json").write_text(json.dumps(summary, indent=2))
    if args.physics_only:
        return 0
    from ..analysis import DepositAnalysis, DumpTrajectory
    from ..plotting.snapshot import plot_snapshots
    from ..run import run_scene

    run_dir = out / "run"
    print(f"\nRunning the default scene (80 particles, 1 s of current) into {run_dir} ...")
    result = run_scene("default", run_dir, progress=not args.no_progress)
    analysis = DepositAnalysis(DumpTrajectory(run_dir / "dump.lammpstrj")).run()
    analysis.write_tables(out / "analysis")
    final = analysis.final

    def fmt(v, spec):
        return "n/a" if v is None else format(v, spec)

    print(f"  {result.atom_steps_per_s:.3g} atom-steps/s; after {final['time_s']:.3g} s: "
          f"{final['deposit_count']} particles in the deposit, band packing density "
          f"{fmt(final['packing_density'], '.3f') if final['packing_density'] is not None else 'n/a (deposit thinner than its band)'}, "
          f"psi6 {fmt(final['psi6'], '.3f')}, suspension ahead: {final['state']}")
    picture = out / "deposit.png"
    traj = DumpTrajectory(run_dir / "dump.lammpstrj")
    n = len(traj)
    plot_snapshots([traj.read(0), traj.read(n // 2), traj.read(n - 1)], picture, titles=["default"] * 3)
    print(f"  deposit picture: {picture}\n  analysis tables: {out / 'analysis'}")
    return 0
