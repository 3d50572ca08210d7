"""``epd run``: build a scene's deck and run it with LAMMPS in-process; ``--resume DIR`` continues a run.

    epd run SCENE -o DIR [--steps N] [--no-progress] [--np N]
    epd run --resume DIR [--steps N] [--no-progress] [--np N]

SCENE is a scene file or the name of a shipped scene. Under MPI launch it as
``LD_LIBRARY_PATH=$PWD/.venv/lib .venv/bin/mpirun -np 2 .venv/bin/epd run ...`` (mpirun and libmpi
live in the venv) or pass ``--np 2``, which does exactly that. A failed run prints one line and
exits with code 1; its dumps and restarts are kept.
"""

from __future__ import annotations

import subprocess
import sys

from ..errors import InputError, SimulationError


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "run",
        help="run a scene with LAMMPS (progress bar, restarts, run.json); --resume continues a run",
        description=__doc__.splitlines()[0],
    )
    p.add_argument("scene", nargs="?", help="scene file or shipped scene name")
    p.add_argument("-o", "--output", metavar="DIR", help="run folder (created)")
    p.add_argument("--resume", metavar="DIR", help="continue the run in DIR from its last restart")
    p.add_argument("--steps", type=int, metavar="N",
                   help="run N steps (with --resume: N more steps) instead of the scene's duration")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--np", type=int, default=1, metavar="N",
                   help="run on N MPI ranks (re-launches itself under the venv's mpirun)")
    p.set_defaults(func=main)


def _relaunch(args) -> int:
    from ..run import mpirun_command  # noqa: PLC0415

    argv = ["run"]
    if args.resume:
        argv += ["--resume", args.resume]
    else:
        argv += [args.scene, "-o", args.output]
    if args.steps is not None:
        argv += ["--steps", str(args.steps)]
    if args.no_progress:
        argv.append("--no-progress")
    cmd, env = mpirun_command(args.np, argv)
    return subprocess.call(cmd, env=env)


def main(args) -> int:
    from ..run import launched_under_mpi, resume_folder, run_scene, world_comm  # noqa: PLC0415

    if args.resume and (args.scene or args.output):
        raise InputError("epd run", "--resume with SCENE/-o", "either `epd run SCENE -o DIR` or `epd run --resume DIR`")
    if not args.resume and not (args.scene and args.output):
        raise InputError("epd run", args.scene or "", "`epd run SCENE -o DIR` or `epd run --resume DIR`")
    if args.np < 1:
        raise InputError("--np", args.np, "a positive number of MPI ranks")
    if args.np > 1 and not launched_under_mpi():
        return _relaunch(args)
    comm = world_comm()
    rank = comm.Get_rank() if comm is not None else 0
    kw = dict(steps=args.steps, progress=not args.no_progress, comm=comm)
    try:
        if args.resume:
            result = resume_folder(args.resume, **kw)
        else:
            result = run_scene(args.scene, args.output, **kw)
    except SimulationError as exc:
        if rank == 0:
            print(f"epd run: error: {exc}", file=sys.stderr)
        return 1
    except InputError as exc:
        if rank == 0:
            print(f"epd run: error: {exc}", file=sys.stderr)
        return 2
    if rank == 0:
        print(
            f"epd run: {result.folder}: steps {result.first_step}..{result.last_step}, {result.natoms} particles, "
            f"t = {result.simulated_time_s:.6g} s, {result.atom_steps_per_s:.3g} atom-steps/s, "
            f"wall {result.wall_time_s:.1f} s"
        )
    return 0
