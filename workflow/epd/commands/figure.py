"""``epd figure``: the paper's figures and the analysis figures, one command each (PNG or PDF).

Examples::

    epd figure zeta -o fig1.png                                  # zeta(pH), paper Fig. 1
    epd figure ph --ph0 4.3 --mg-mM 0.02 -o fig2.pdf             # pH(x, t), paper Fig. 2
    epd figure snapshot stable/dump.lammpstrj floc/dump.lammpstrj coag/dump.lammpstrj --color bond -o fig3.png
    epd figure profiles run/dump.lammpstrj -o profiles.png       # density and order along y
    epd figure timeseries run/dump.lammpstrj -o series.pdf       # packing, psi6, bound fractions, t_c
    epd figure animation run/dump.lammpstrj -o deposition.gif    # the run's deposition
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..cli import UserError
from ..errors import InputError
from .analyze import _positive, add_dump_options, print_notes, trajectory_from_args


def _out(p, formats=".png or .pdf"):
    p.add_argument("-o", "--output", metavar="FILE", required=True, help=f"output file ({formats})")


def register(subparsers) -> None:
    p = subparsers.add_parser("figure", help="figures: zeta(pH), pH(x,t), snapshots, profiles, time series, GIF",
                              description=__doc__.splitlines()[0],
                              formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    sub = p.add_subparsers(dest="kind", required=True, metavar="KIND")
    fmt = argparse.ArgumentDefaultsHelpFormatter

    z = sub.add_parser("zeta", help="zeta potential against pH (paper Fig. 1)", formatter_class=fmt)
    z.add_argument("--csv", default=None, help="a pH,zeta_mV CSV (default: the paper's ZrO2 curve)")
    z.add_argument("--ph-min", type=float, default=2.0)
    z.add_argument("--ph-max", type=float, default=10.0)
    _out(z)

    ph = sub.add_parser("ph", help="pH(x) at several times in front of the cathode (paper Fig. 2)", formatter_class=fmt)
    ph.add_argument("--ph0", type=float, default=4.3, help="initial (bulk) pH")
    ph.add_argument("--mg-mM", type=float, default=0.02, help="Mg(OH)2 in mmol/l")
    ph.add_argument("--current-density-mA-cm2", type=float, default=0.2)
    ph.add_argument("--closure", choices=("paper", "equilibrium"), default="paper")
    ph.add_argument("--profile", choices=("linear", "exact"), default="linear")
    ph.add_argument("--times-s", type=_positive("--times-s"), nargs="+", default=None,
                    help="times of the curves (default 0.1 0.5 1 2)")
    ph.add_argument("--x-max-um", type=_positive("--x-max-um"), default=None, help="range (default 1.5 Nernst layers)")
    _out(ph)

    s = sub.add_parser("snapshot", help="deposit snapshots to scale, coloured by psi6 / bond / density (Fig. 3)",
                       formatter_class=fmt)
    s.add_argument("dumps", nargs="+", metavar="DUMP", help="one panel per dump, side by side")
    s.add_argument("--frame", type=int, default=-1, help="frame of each dump (negative: from the end)")
    s.add_argument("--color", choices=("psi6", "bond", "density", "deposit"), default="psi6")
    s.add_argument("--titles", nargs="+", default=None, help="panel titles")
    add_dump_options(s)
    _out(s)

    pr = sub.add_parser("profiles", help="packing density, order and coordination along y", formatter_class=fmt)
    pr.add_argument("dump", metavar="DUMP")
    pr.add_argument("--frame", type=int, default=-1, help="frame to draw (negative: from the end)")
    pr.add_argument("--bin-width-um", type=_positive("--bin-width-um"), default=None)
    add_dump_options(pr)
    _out(pr)

    ts = sub.add_parser("timeseries", help="packing density, psi6 and bound fractions against time, with t_c",
                        formatter_class=fmt)
    ts.add_argument("dump", metavar="DUMP")
    add_dump_options(ts)
    _out(ts)

    an = sub.add_parser("animation", help="animated GIF of a run's deposition", formatter_class=fmt)
    an.add_argument("dump", metavar="DUMP")
    an.add_argument("--color", choices=("psi6", "bond", "density", "deposit"), default="deposit")
    an.add_argument("--max-frames", type=int, default=150, help="at most this many pictures (every k-th frame)")
    an.add_argument("--fps", type=_positive("--fps"), default=8.0)
    add_dump_options(an)
    _out(an, ".gif")
    p.set_defaults(func=run)


def _traj(args, path):
    traj = trajectory_from_args(args, path)
    print_notes("figure", traj)
    return traj


def _frame_of(traj, k: int):
    n = len(traj)
    if n == 0:
        raise UserError(f"{traj.path}: no readable frame ({traj.error})")
    kk = k if k >= 0 else n + k
    if not 0 <= kk < n:
        raise UserError(f"--frame: {k} is not allowed; -{n}..{n - 1} for {traj.path}")
    return traj.read(kk)


def _zeta(args):
    from ..physics.zeta import ZetaCurve
    from ..plotting.zeta import plot_zeta

    if not args.ph_max > args.ph_min:
        raise UserError(f"--ph-max: {args.ph_max!r} is not allowed; > --ph-min {args.ph_min}")
    curve = ZetaCurve.from_csv(args.csv) if args.csv else ZetaCurve.default()
    return plot_zeta(curve, args.output, args.ph_min, args.ph_max)


def _ph(args):
    from ..physics.electrochem import CathodeConditions, nernst_layer_thickness_m
    from ..plotting.ph_profile import DEFAULT_TIMES_S, plot_ph_profiles

    cond = CathodeConditions.from_lab_units(args.ph0, mg_mM=args.mg_mM,
                                            current_density_mA_cm2=args.current_density_mA_cm2,
                                            closure=args.closure, profile=args.profile)
    times = args.times_s or list(DEFAULT_TIMES_S)
    if args.x_max_um is not None:
        x_max = args.x_max_um * 1e-6
    else:
        dn = float(nernst_layer_thickness_m(max(times), cond.D_profile))
        x_max = 1.5 * dn if dn > 0 else 100e-6
    return plot_ph_profiles(cond, times, x_max, args.output, reference_pH=6.3)


def _snapshot(args):
    from ..plotting.snapshot import plot_snapshots

    frames = [_frame_of(_traj(args, d), args.frame) for d in args.dumps]
    if args.titles and len(args.titles) != len(frames):
        raise UserError(f"--titles: {len(args.titles)} titles are not allowed; one per dump ({len(frames)})")
    titles = args.titles or [Path(d).parent.name or Path(d).name for d in args.dumps]
    return plot_snapshots(frames, args.output, args.color, titles=titles)


def _profiles(args):
    from ..analysis import Profiles
    from ..plotting.profiles import plot_profiles

    traj = _traj(args, args.dump)
    prof = Profiles(traj, None if args.bin_width_um is None else args.bin_width_um * 1e-6)
    n = len(traj)
    k = args.frame if args.frame >= 0 else n + args.frame
    if not 0 <= k < max(n, 1):
        raise UserError(f"--frame: {args.frame} is not allowed; -{n}..{n - 1}")
    prof.run(start=k, stop=k + 1, on_error="keep")
    if prof.n_frames == 0:
        raise UserError(f"{args.dump}: frame {k} not readable ({prof.error or traj.error})")
    return plot_profiles(prof.results, args.output, 0, title=f"{Path(args.dump).name}, frame {k}")


def _timeseries(args):
    from ..analysis import DepositAnalysis
    from ..plotting.timeseries import plot_timeseries

    a = DepositAnalysis(_traj(args, args.dump)).run(on_error="keep")
    if a.error is not None:
        print(f"epd figure: error: {a.error} (drawing the {len(a.rows)} frames before it)", file=sys.stderr)
    if not a.rows:
        raise UserError(f"{args.dump}: no readable frame")
    plot_timeseries(a, args.output, title=str(args.dump))
    return args.output, a.error


def _animation(args):
    from ..plotting.animation import animate

    path, n, err = animate(_traj(args, args.dump), args.output, args.color,
                           max_frames=args.max_frames, fps=args.fps)
    if err is not None:
        print(f"epd figure: error: {err} (animated the {n} pictures before it)", file=sys.stderr)
    return path, err


def run(args) -> int:
    handlers = {"zeta": _zeta, "ph": _ph, "snapshot": _snapshot, "profiles": _profiles,
                "timeseries": _timeseries, "animation": _animation}
    try:
        from ..plotting.common import check_output_file  # matplotlib only when a figure is made

        check_output_file(args.output, (".gif",) if args.kind == "animation" else (".png", ".pdf"))
        out = handlers[args.kind](args)
    except InputError as exc:
        raise UserError(str(exc)) from None
    err = None
    if isinstance(out, tuple):
        out, err = out
    print(out)
    return 1 if err is not None else 0
