"""``epd demo``: the main job on the small default scene (``make demo``).

Prints and plots the physics of the default scene's conditions (the DLVO landscape and the pH
profile in front of the cathode, both closures), then runs the small ``default`` scene with
LAMMPS (about a minute), analyses its dump and prints what the tool is for: the packing density
and psi6 of the deposit (its band: one diameter off the cathode, below the rough front) and the
state of the suspension ahead of it; draws the deposit (paper Fig. 3 style).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..cli import UserError
from ..constants import ZRO2_RADIUS


def _default_conditions() -> dict:
    """pH0, Mg(OH)2 and current density of the shipped ``default`` scene (the demo's run)."""
    from ..scene import load_scene

    d = load_scene("default").to_dict()
    return dict(ph0=float(d["suspension"]["ph0"]), mg_mM=float(d["suspension"]["mg_mM"]),
                current_density_mA_cm2=float(d["process"]["current_density_mA_cm2"]))



def register(subparsers) -> None:
    p = subparsers.add_parser("demo", help="the main job on the small default scene (make demo)",
                              description=__doc__.splitlines()[0],
                              formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("-o", "--output", default="results/default", help="output folder")
    p.add_argument("--physics-only", action="store_true", help="skip the simulation")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def physics_summary(out: Path) -> dict:
    """Landscapes and pH profiles of the default conditions; writes figures into ``out``."""
    from ..physics.dlvo import dlvo_landscape
    from ..physics.electrochem import CathodeConditions, local_state, ph_crossing_time_s
    from ..physics.zeta import ZetaCurve
    from ..plotting.ph_profile import plot_ph_profiles

    zeta = ZetaCurve.default()
    conditions = _default_conditions()
    summary = {"conditions": conditions, "closures": {}}
    for closure in ("paper", "equilibrium"):
        cond = CathodeConditions.from_lab_units(conditions["ph0"], mg_mM=conditions["mg_mM"],
                                                current_density_mA_cm2=conditions["current_density_mA_cm2"],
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
    from .analyze import check_output_folder

    out = check_output_folder("-o", args.output)
    out.mkdir(parents=True, exist_ok=True)
    summary = physics_summary(out)
    c = summary["conditions"]
    print(f"Default conditions: pH0 {c['ph0']}, Mg(OH)2 {c['mg_mM']} mM, "
          f"j = {c['current_density_mA_cm2']} mA/cm2, a = 420 nm, after 2 s of current")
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
    from ..run import build_scene_deck, run_deck
    from ..scene import load_scene

    scene = load_scene("default").to_dict()
    run_dir = out / "run"
    n_part, dur = scene["particles"]["count"], scene["process"]["duration_s"]
    print(f"\nRunning the default scene ({n_part} particles, {dur:g} s of current) into {run_dir} ...")
    deck = build_scene_deck("default")
    if run_dir.is_dir() and any(run_dir.iterdir()):
        # a run folder is never overwritten: an earlier demo run of this very deck is analysed again
        if not _same_completed_run(run_dir, deck):
            raise UserError(f"-o: {str(out)!r} is not allowed; a folder without another run in {run_dir} "
                            "(remove it, or pass another -o)")
        print(f"  {run_dir} holds a completed run of this deck: analysing it (remove the folder to rerun)")
    else:
        result = run_deck(deck, run_dir, progress=not args.no_progress)
        print(f"  {result.atom_steps_per_s:.3g} atom-steps/s")
    traj = DumpTrajectory(run_dir / "dump.lammpstrj")
    analysis = DepositAnalysis(traj).run()
    analysis.write_tables(out / "analysis")
    final = analysis.final
    print(demo_summary(final))
    picture = out / "deposit.png"
    n = len(traj)
    plot_snapshots([traj.read(0), traj.read(n // 2), traj.read(n - 1)], picture, titles=["default scene"] * 3)
    print(f"  deposit picture: {picture}\n  analysis tables: {out / 'analysis'}")
    return 0


def _same_completed_run(run_dir: Path, deck) -> bool:
    try:
        meta = json.loads((run_dir / "run.json").read_text())
        return meta.get("status") == "completed" and (run_dir / "in.lammps").read_text() == deck.text()
    except (OSError, ValueError):
        return False


def demo_summary(final: dict) -> str:
    """The demo's headline: deposit size, band packing density and psi6, state ahead (one line each)."""

    def num(v, spec):
        return "n/a" if v is None else format(v, spec)

    return "\n".join([
        f"  after {num(final['time_s'], '.3g')} s: {final['deposit_count']} of {final['n_particles']} particles "
        f"in the deposit (mean front {num(final['front_mean_m'] and final['front_mean_m'] * 1e6, '.2f')} um)",
        f"  deposit packing density {num(final['packing_density'], '.3f')} "
        f"(area fraction of its band, {final['n_band']} particles)",
        f"  deposit psi6 {num(final['psi6'], '.3f')} (hexagonal order of the band)",
        f"  suspension ahead of the deposit: {final['state']}",
    ])
