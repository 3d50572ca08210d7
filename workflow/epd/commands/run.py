"""``epd run``: build a scene's deck and run it with LAMMPS in-process; ``--resume DIR`` continues a run.

    epd run SCENE -o DIR [--steps N] [--no-progress] [--np N] [--overwrite]
    epd run --resume DIR [--steps N] [--no-progress] [--np N]

SCENE is a scene file or the name of a shipped scene. DIR must be missing or empty (``--overwrite``
replaces a previous run there); one run at a time holds it. Under MPI launch it as
``LD_LIBRARY_PATH=$PWD/.venv/lib .venv/bin/mpirun -np 2 .venv/bin/epd run ...`` (mpirun and libmpi
live in the venv), under ``srun`` as is, or pass ``--np 2``, which re-launches under the venv's mpirun.
A failed run prints one line and exits with code 1, keeping its dumps and restarts; Ctrl-C / SIGTERM
stop at the next chunk end (restart and dump frame written, exit 130 / 143).
"""

from __future__ import annotations

import signal
import subprocess

from ..errors import InputError, UserError


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "run",
        help="run a scene with LAMMPS (progress bar, restarts, run.json); --resume continues a run",
        description=__doc__.splitlines()[0],
    )
    p.add_argument("scene", nargs="?", help="scene file or shipped scene name")
    p.add_argument("-o", "--output", metavar="DIR", help="run folder (created; must be empty)")
    p.add_argument("--resume", metavar="DIR", help="continue the run in DIR from its last restart")
    p.add_argument("--overwrite", action="store_true", help="replace a previous run in DIR (its files only)")
    p.add_argument("--steps", type=int, metavar="N",
                   help="run N steps (with --resume: N more steps) instead of the scene's duration")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--np", type=int, default=None, metavar="N",
                   help="run on N MPI ranks (re-launches itself under the venv's mpirun)")
    p.set_defaults(func=main)


def _relaunch(args) -> int:
    from ..run import mpirun_command

    argv = ["run"]
    if args.resume:
        argv += ["--resume", args.resume]
    else:
        argv += [args.scene, "-o", args.output]
    if args.overwrite:
        argv.append("--overwrite")
    if args.steps is not None:
        argv += ["--steps", str(args.steps)]
    if args.no_progress:
        argv.append("--no-progress")
    cmd, env = mpirun_command(args.np, argv)
    child = subprocess.Popen(cmd, env=env)

    def forward(signum, frame):  # Ctrl-C / SIGTERM go to mpirun, which passes them to every rank
        child.send_signal(signum)

    old = {s: signal.signal(s, forward) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        code = child.wait()
    finally:
        for s, h in old.items():
            signal.signal(s, h)
    return code if code >= 0 else 128 - code


def main(args) -> int:
    from ..run import check_steps, detect_launch, resume_folder, run_scene, world_comm
    from ..run.mpi import check_np

    if args.resume and (args.scene or args.output):
        raise InputError("epd run", "--resume with SCENE/-o", "either `epd run SCENE -o DIR` or `epd run --resume DIR`")
    if not args.resume and not (args.scene and args.output):
        raise InputError("epd run", args.scene or "", "`epd run SCENE -o DIR` or `epd run --resume DIR`")
    if args.resume and args.overwrite:
        raise InputError("--overwrite", "with --resume", "--overwrite only with `epd run SCENE -o DIR`")
    if args.steps is not None:
        check_steps(args.steps)
    launch = detect_launch()
    if args.np is not None:
        if launch.parallel:
            raise UserError(f"--np {args.np}: epd is already one of {launch.tasks} tasks of a launcher "
                            f"({launch.source}); drop --np (the launch decides the ranks) or run without the launcher")
        check_np(args.np)  # before anything starts: not hundreds of ranks on 2 cores
        if args.np > 1:
            return _relaunch(args)
    comm = world_comm()
    rank = comm.Get_rank() if comm is not None else 0
    kw = dict(steps=args.steps, progress=not args.no_progress, comm=comm)
    if args.resume:
        result = resume_folder(args.resume, **kw)
    else:
        result = run_scene(args.scene, args.output, overwrite=args.overwrite, **kw)
    if rank == 0:
        print(
            f"epd run: {result.folder}: steps {result.first_step}..{result.last_step}, {result.natoms} particles, "
            f"t = {result.simulated_time_s:.6g} s, {result.atom_steps_per_s:.3g} atom-steps/s, "
            f"wall {result.wall_time_s:.1f} s, {comm.Get_size() if comm is not None else 1} MPI rank(s)"
        )
        if result.stopped:
            print(f"epd run: stopped before the duration (process.stop: decided): {result.stopped}")
    return 0
