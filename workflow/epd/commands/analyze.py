"""``epd analyze``: packing density, order, clusters, suspension state and t_c of LAMMPS dumps.

Examples::

    epd analyze runs/paper_stable/dump.lammpstrj --json          # units, dt, interaction from run.json
    epd analyze my.dump --length-unit nm --dt-s 1e-6 --radius-nm 250 --zeta-mV 30 --debye-length-nm 10 -o out/
    epd analyze my.dump --scene paper_flocculated                # interaction of a shipped scene
    epd analyze rsa.dump --region-um "y=2:20" --json             # a region instead of the deposit band

``--json`` prints ``frames`` (per frame: time_s, packing_density, psi6, deposit_count, state, ...),
``final`` (the last frame) and ``t_c_s`` (null if not reached); several dumps give a JSON list.
Nothing is guessed: without a run.json (or ``--scene``, or ``--zeta-mV`` with
``--debye-length-nm``) the DLVO bonds, the state and t_c are ``unknown``; without a cathode (a
periodic y boundary, or no run.json/scene naming one: ``--cathode ylo`` names the lower y
boundary) there are no deposit metrics and packing and order cover all particles. Each such
gap is one ``note:`` line on stderr saying what to pass.
``-o DIR`` writes frames.csv, profiles.csv, clusters.csv, particles.csv, bonds.csv and
analysis.json (a sub-folder per dump when there are several) into a new or empty folder;
``--overwrite`` replaces a previous analysis there (its files only: a folder holding anything
else is refused, so no table of another analysis is left beside the new ones). A truncated or corrupt dump is
reported on stderr as ``<file>: frame <k>: <reason>``; the frames before it are still analysed and
written, and the exit code is 1.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from ..cli import UserError
from ..errors import InputError

_NEIGHBORS = ("voronoi", "voronoi-unweighted", "cutoff", "nearest")
MAX_PROFILE_BINS = 100_000  # y-profile bins of one frame (a 1e-300 um width asked for 1e301 of them)


def _positive(option):
    def conv(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{option}: {text!r} is not a number") from None
        if not (math.isfinite(v) and v > 0):
            raise argparse.ArgumentTypeError(f"{option}: {text!r} is not allowed; a finite number > 0")
        return v

    return conv


def _fraction(option):
    def conv(text):
        v = _positive(option)(text)
        if v > 1:
            raise argparse.ArgumentTypeError(f"{option}: {text!r} is not allowed; a fraction in (0, 1]")
        return v

    return conv


def add_dump_options(p: argparse.ArgumentParser) -> None:
    """Options that say how to read a dump (shared with ``epd figure``)."""
    g = p.add_argument_group("reading the dump (defaults from the run.json beside it)")
    g.add_argument("--scene", metavar="SCENE", default=None,
                   help="scene name or YAML whose interaction (radius, zeta, kappa, h_min) and dt apply "
                        "when there is no run.json")
    g.add_argument("--run-json", metavar="FILE", default=None, help="the run's run.json (default: beside the dump)")
    g.add_argument("--no-run-json", action="store_true", help="ignore any run.json")
    g.add_argument("--length-unit", choices=("um", "m", "nm", "A"), default=None,
                   help="length unit of the dump (default: run.json, else um = LAMMPS units micro)")
    g.add_argument("--dt-s", type=_positive("--dt-s"), default=None, help="time step in s (time = step x dt)")
    g.add_argument("--radius-nm", type=_positive("--radius-nm"), default=None,
                   help="particle radius when the dump has no radius column (default: run.json, else 420)")
    g.add_argument("--dimension", type=int, choices=(2, 3), default=None,
                   help="2 or 3 (default: run.json, else 2 when all z are equal)")
    g.add_argument("--zeta-mV", type=float, default=None, help="bulk zeta potential (mV) for the DLVO bonds")
    g.add_argument("--debye-length-nm", type=_positive("--debye-length-nm"), default=None,
                   help="bulk Debye length 1/kappa (nm) for the DLVO bonds")
    g.add_argument("--cathode", choices=("ylo", "none"), default=None,
                   help="the deposition electrode: the lower y boundary, or none (default: from run.json or --scene)")


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "analyze",
        help="packing density, psi6, clusters, suspension state and t_c of LAMMPS dumps",
        description=__doc__.splitlines()[0],
        epilog="State criteria, thresholds and definitions: docs/analysis.md",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument("dumps", nargs="+", metavar="DUMP", help="LAMMPS text dump(s) with id, type, x y z [radius ...]")
    add_dump_options(p)
    g = p.add_argument_group("analysis")
    g.add_argument("--region-um", metavar="SPEC", default=None,
                   help="measure packing and order in a region instead of the deposit band, "
                        "e.g. 'y=2:20' or 'x=0:10,y=5:' (um, absolute coordinates)")
    g.add_argument("--method", choices=("voronoi", "exact"), default="voronoi", help="packing-density estimator")
    g.add_argument("--neighbors", choices=_NEIGHBORS, default="voronoi", help="neighbours of psi6 / Q6")
    g.add_argument("--contact-gap", type=float, default=0.25,
                   help="contact: surface gap <= this x mean radius of the pair (deposit, coordination)")
    g.add_argument("--bound-kT", type=float, default=1.0, help="a pair is bound when V_DLVO <= -this (kT)")
    g.add_argument("--coagulated-fraction", type=_fraction("--coagulated-fraction"), default=0.5,
                   help="coagulated when this fraction of the zone is primary-bound; also the t_c threshold")
    g.add_argument("--flocculated-fraction", type=_fraction("--flocculated-fraction"), default=0.3,
                   help="flocculated when this fraction of the zone is secondary-bound")
    g.add_argument("--zone-thickness-um", type=_positive("--zone-thickness-um"), default=None,
                   help="suspension zone: up to this far above the mean front (default: all non-deposit particles)")
    g.add_argument("--bin-width-um", type=_positive("--bin-width-um"), default=None,
                   help="y-profile bin width (default: one mean diameter)")
    g.add_argument("--start", type=int, default=None, help="first frame (Python slice)")
    g.add_argument("--stop", type=int, default=None, help="stop frame (Python slice)")
    g.add_argument("--step", type=int, default=None, help="frame step >= 1 (Python slice)")
    p.add_argument("--json", action="store_true", help="print JSON (frames, final, t_c_s)")
    p.add_argument("-o", "--output", metavar="DIR", default=None,
                   help="write CSV tables and analysis.json here (a new or empty folder)")
    p.add_argument("--overwrite", action="store_true", help="replace a previous epd analyze output in DIR")
    p.set_defaults(func=run)


def _scene_meta(scene: str) -> dict:
    """run.json-like metadata (interaction, dt_s, dimension, lammps_units) of a scene's deck."""
    from ..deck import build_deck
    from ..scene import load_scene

    sc = load_scene(scene)
    deck = build_deck(sc)
    inter = deck.interaction() if callable(getattr(deck, "interaction", None)) else getattr(deck, "interaction", None)
    meta = {"lammps_units": "micro", "dt_s": float(deck.dt_s), "interaction": dict(inter or {}),
            "_source": f"scene {sc.name}", "scene": sc.to_dict()}
    dim = (sc.to_dict().get("domain") or {}).get("dimension")
    if dim is not None:
        meta["dimension"] = int(dim)
    return meta


def trajectory_from_args(args, path):
    """A DumpTrajectory for ``path`` from the shared dump options (UserError on bad input)."""
    from ..analysis.dump import DumpFrameError, DumpTrajectory, find_run_json

    run_json = None
    if args.no_run_json:
        run_json = False
    elif args.run_json:
        run_json = Path(args.run_json)
        if not run_json.is_file():
            raise UserError(f"--run-json: {args.run_json!r} is not allowed; an existing run.json file")
    if args.scene and run_json is not False and (run_json is not None or find_run_json(path) is not None):
        print(f"epd analyze: note: {path}: run.json found, --scene {args.scene} not used", file=sys.stderr)
    elif args.scene:
        try:
            run_json = _scene_meta(args.scene)
        except InputError as exc:
            raise UserError(f"--scene: {exc}") from None
    inter = {}
    if args.zeta_mV is not None:
        if not (math.isfinite(args.zeta_mV) and abs(args.zeta_mV) < 1000):
            raise UserError(f"--zeta-mV: {args.zeta_mV!r} is not allowed; a finite potential |zeta| < 1000 mV")
        inter["zeta_V"] = args.zeta_mV * 1e-3
    if args.debye_length_nm is not None:
        inter["kappa_per_m"] = 1.0 / (args.debye_length_nm * 1e-9)
    if not Path(path).is_file():
        raise UserError(f"DUMP: {str(path)!r} is not allowed; an existing LAMMPS dump file")
    traj = DumpTrajectory(path, run_json=run_json, length_unit=args.length_unit, dt_s=args.dt_s,
                          radius_m=None if args.radius_nm is None else args.radius_nm * 1e-9,
                          dimension=args.dimension, interaction=inter or None, cathode=args.cathode)
    if traj.n_frames == 0:  # not one readable frame: the file is not a dump we can read (bad input)
        reason = traj.error.reason if traj.error is not None else "no frame"
        raise UserError(f"DUMP: {str(path)!r} is not allowed; a LAMMPS text dump (frame 0: {_short(reason)})")
    try:
        traj.read(0)  # a frame 0 that does not parse (e.g. NaN coordinates) is bad input, found before any work
    except DumpFrameError as exc:
        raise UserError(f"DUMP: {str(path)!r} is not allowed; a LAMMPS text dump (frame 0: {_short(exc.reason)})") from None
    return traj


def _short(text: str, n: int = 80) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= n else text[: n - 3] + "..."


def print_notes(command: str, traj) -> None:
    """The trajectory's notes (what is unknown and what to pass), one line each on stderr."""
    for note in getattr(traj, "notes", ()):
        print(f"epd {command}: note: {traj.path}: {note}", file=sys.stderr)


def check_output_folder(option: str, folder) -> Path:
    """``folder`` can be created or written: not a file or device, a writable ancestor (UserError)."""
    import os

    p = Path(folder)
    if p.exists() and not p.is_dir():
        raise UserError(f"{option}: {str(p)!r} is not allowed; a folder (it is {'a file' if p.is_file() else 'not a folder'})")
    anc = p
    while not anc.exists():
        anc = anc.parent
    if not anc.is_dir():
        raise UserError(f"{option}: {str(p)!r} is not allowed; a folder path ({str(anc)!r} is not a folder)")
    if not os.access(anc, os.W_OK | os.X_OK):
        raise UserError(f"{option}: {str(p)!r} is not allowed; a writable folder ({str(anc)!r} is read-only)")
    try:  # a read-only file system or a virtual one (/proc, /sys) refuses here, before any work
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserError(f"{option}: {str(p)!r} is not allowed; a folder that can be created "
                        f"({exc.strerror or exc})") from None
    return p


#: the files :meth:`epd.analysis.DepositAnalysis.write_tables` writes (in DIR, or in a sub-folder per dump)
ANALYSIS_FILES = frozenset({"frames.csv", "profiles.csv", "clusters.csv", "particles.csv", "bonds.csv",
                            "analysis.json"})


def claim_analysis_folder(folder: Path, overwrite: bool) -> str | None:
    """Make sure ``folder`` (existing) may receive a new analysis: empty, or with ``overwrite`` a previous
    analysis only, which is removed (so no stale table stays). Returns a note of what was removed."""
    entries = sorted(folder.iterdir())
    if not entries:
        return None

    def ours(p: Path) -> bool:
        if p.is_symlink():
            return False
        if p.is_dir():
            return all(q.is_file() and not q.is_symlink() and q.name in ANALYSIS_FILES for q in p.iterdir())
        return p.is_file() and p.name in ANALYSIS_FILES

    foreign = [p.name for p in entries if not ours(p)]
    if foreign:
        raise UserError(f"-o: {str(folder)!r} is not allowed; a new or empty folder (it holds "
                        f"{_short(', '.join(foreign), 120)}, which epd analyze did not write)")
    if not overwrite:
        raise UserError(f"-o: {str(folder)!r} is not allowed; a new or empty folder (it holds a previous "
                        f"analysis: {_short(', '.join(p.name for p in entries), 120)}); pass --overwrite to "
                        "replace it")
    removed = 0
    for p in entries:
        for q in sorted(p.iterdir()) if p.is_dir() else [p]:
            q.unlink()
            removed += 1
        if p.is_dir():
            p.rmdir()
    return f"-o {folder}: --overwrite removed the previous analysis ({removed} files)"


def check_frame_range(args, n_frames: int, path) -> None:
    if args.step is not None and args.step < 1:
        raise UserError(f"--step: {args.step} is not allowed; an integer >= 1 (every step-th frame)")
    if args.start is not None and args.stop is not None and 0 <= args.stop < args.start:
        raise UserError(f"--start: {args.start} is not allowed; <= --stop ({args.stop})")
    if not range(n_frames)[slice(args.start, args.stop, args.step)]:
        raise UserError(f"--start/--stop: {args.start}:{args.stop} is not allowed; a range with frames of "
                        f"{path} (0..{n_frames - 1})")


def _analysis(args, traj):
    from ..analysis import BondClassifier, DepositAnalysis, DepositSettings, Region, StateCriteria

    selection = None
    if args.region_um:
        try:
            r = Region.parse(args.region_um)
        except InputError:
            raise UserError(f"--region-um: {args.region_um!r} is not allowed; 'axis=lo:hi[,axis=lo:hi]' with "
                            "axis x, y or z in um (an empty side is unbounded)") from None
        selection = Region(**{k: (None if v is None else v * 1e-6) for k, v in vars(r).items()})
    if not (math.isfinite(args.contact_gap) and args.contact_gap >= 0):
        raise UserError(f"--contact-gap: {args.contact_gap!r} is not allowed; a finite number >= 0")
    if not (math.isfinite(args.bound_kT) and args.bound_kT >= 0):
        raise UserError(f"--bound-kT: {args.bound_kT!r} is not allowed; a finite energy >= 0 (kT)")
    if args.bin_width_um is not None:
        height_um = float(traj.read(0).box_length_m[1]) * 1e6
        if height_um / args.bin_width_um > MAX_PROFILE_BINS:
            raise UserError(f"--bin-width-um: {args.bin_width_um!r} is not allowed; at least "
                            f"{height_um / MAX_PROFILE_BINS:.3g} um (at most {MAX_PROFILE_BINS} bins over the "
                            f"box height of {traj.path}, {height_um:.4g} um)")
    settings = DepositSettings(gap_factor=args.contact_gap)
    return DepositAnalysis(
        traj, selection=selection, method=args.method, neighbors=args.neighbors, settings=settings,
        classifier=BondClassifier(bound_kT=args.bound_kT, contact_gap_factor=args.contact_gap),
        criteria=StateCriteria(coagulated_fraction=args.coagulated_fraction,
                               flocculated_fraction=args.flocculated_fraction),
        zone_thickness_m=None if args.zone_thickness_um is None else args.zone_thickness_um * 1e-6,
        bin_width_m=None if args.bin_width_um is None else args.bin_width_um * 1e-6,
    )


def _fmt(v, spec):
    width = int("".join(c for c in spec.split(".")[0] if c.isdigit()) or 0)
    return "-".rjust(width) if v is None else format(v, spec)


def _print_text(a) -> None:
    d = a.to_dict()
    print(f"{d.get('dump')}: {d['n_frames']} frames, dimension {d.get('dimension')}, "
          f"length unit {d.get('length_unit')}, dt {d.get('dt_s')} s, interaction from {d['interaction']['source']}, "
          + (f"cathode at y = {d['cathode_y_m']:g} m" if d.get("cathode") else "no cathode"))
    order = "psi6" if d.get("dimension", 2) == 2 else "q6"
    print(f"  {'frame':>5} {'time (s)':>10} {'deposit':>7} {'packing':>8} {order:>6} {'coord':>5} "
          f"{'f_prim':>6} {'f_sec':>6} {'clusters':>8}  state")
    for f in d["frames"]:
        print(f"  {f['frame']:5d} {_fmt(f['time_s'], '10.4g')} {_fmt(f['deposit_count'], '7d')} "
              f"{_fmt(f['packing_density'], '8.4f')} {_fmt(f[order], '6.3f')} {_fmt(f['coordination_mean'], '5.2f')} "
              f"{_fmt(f['f_primary'], '6.3f')} {_fmt(f['f_secondary'], '6.3f')} {f['n_clusters']:8d}  {f['state']}")
    tc = d["t_c_s"]
    # without the interaction no pair is known to be primary-bound: t_c is unknown, not "not reached"
    unknown = "unknown (no interaction parameters: pass --scene, or --zeta-mV and --debye-length-nm)"
    print(f"  t_c (primary-bound fraction of the zone >= {d['t_c_threshold']:g}): "
          + (unknown if not d.get("interaction_known", True) else "not reached" if tc is None else f"{tc:.4g} s"))


def run(args) -> int:
    try:
        trajs = [trajectory_from_args(args, p) for p in args.dumps]
        for p, t in zip(args.dumps, trajs):
            check_frame_range(args, len(t), p)
        analyses = [_analysis(args, t) for t in trajs]
    except InputError as exc:
        raise UserError(str(exc)) from None
    if args.overwrite and not args.output:
        raise UserError("--overwrite: is not allowed without -o DIR (it replaces a previous analysis in DIR)")
    if args.output:
        existed = Path(args.output).is_dir()
        check_output_folder("-o", args.output)
        note = claim_analysis_folder(Path(args.output), args.overwrite) if existed else None
        if note:
            print(f"epd analyze: note: {note}", file=sys.stderr)
    for t in trajs:
        print_notes("analyze", t)
    failed = False
    outputs = []
    used = set()
    for path, a in zip(args.dumps, analyses):
        try:
            a.run(start=args.start, stop=args.stop, step=args.step, on_error="keep")
        except InputError as exc:
            raise UserError(f"{path}: {exc}") from None
        if a.error is not None:
            if not len(a.rows):  # not one frame analysed: bad input (e.g. NaN coordinates in frame 0)
                raise UserError(f"DUMP: {str(path)!r} is not allowed; readable frames ({_short(a.error)})")
            failed = True
            print(f"epd analyze: error: {a.error} (the {len(a.rows)} frames before it were analysed)",
                  file=sys.stderr)
        if args.output:
            out = Path(args.output)
            if len(args.dumps) > 1:
                name = Path(path).parent.name + "_" + Path(path).stem
                k = 2
                while name in used:
                    name = f"{Path(path).parent.name}_{Path(path).stem}_{k}"
                    k += 1
                used.add(name)
                out = out / name
            try:
                a.write_tables(out)
            except OSError as exc:
                raise UserError(f"-o: {str(out)!r} is not allowed; a writable folder ({exc.strerror or exc})") from None
        outputs.append(a)
    if args.json:
        docs = [a.to_dict() for a in outputs]
        print(json.dumps(docs[0] if len(docs) == 1 else docs, allow_nan=False))
    else:
        for a in outputs:
            _print_text(a)
    return 1 if failed else 0
