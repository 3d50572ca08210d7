"""MPI plumbing of a run: which launcher started us, the communicator to join, and ``--np`` re-launches.

``mpirun`` and the MPI library of the ``mpich`` wheel live in the venv; a native program only finds
``libmpi`` through ``LD_LIBRARY_PATH`` set before it starts. Launch with::

    LD_LIBRARY_PATH=$PWD/.venv/lib .venv/bin/mpirun -np 2 .venv/bin/epd run SCENE -o DIR

or let epd do it: ``epd run SCENE -o DIR --np 2`` re-launches itself that way (:func:`mpirun_command`).

Launchers are recognised by what they put in the environment (:func:`detect_launch`): Hydra/PMI
(``PMI_SIZE``/``PMI_RANK``, also srun --mpi=pmi2), Open MPI (``OMPI_COMM_WORLD_SIZE``/``_RANK``) and
srun (``SLURM_STEP_NUM_TASKS`` or ``SLURM_NTASKS`` with ``SLURM_PROCID``, only inside a job step:
``SLURM_STEP_ID`` set; a batch script alone is one process). With several tasks every one joins
``MPI.COMM_WORLD`` (mpi4py, imported before LAMMPS) and they run one simulation together. When the
process cannot join the launcher's MPI (N singleton copies, each with COMM_WORLD of size 1: the
launcher's MPI is not the venv's MPICH), :func:`world_comm` refuses with one line instead of running N
copies into one folder or silently one rank.

Launches are bounded by what can run at once (:func:`check_np`, :func:`check_local_ranks`): ``--np N``
above the cores this process may use (or, inside a Slurm job, above its ``SLURM_NTASKS``) is refused
before anything starts, and so is a launch that puts more ranks on this node (``MPI_LOCALNRANKS``, set by
Hydra) than it has cores: the ranks of one simulation wait for each other at every step, so
oversubscribed they only crawl (and ``--np 1000`` on 2 cores starts hundreds of processes and hangs).
"""

from __future__ import annotations

import contextlib
import os
import sys
import warnings
from dataclasses import dataclass

from ..errors import InputError, UserError
from ..lammps_runtime import mpi_environment, venv_lib_dir

MAX_RANKS = 4096  # upper bound of --np (a sanity bound, far above a single node)

# (size variable, rank variable, launcher) in the order they are trusted
_LAUNCHER_VARS = (
    ("PMI_SIZE", "PMI_RANK", "MPI (PMI)"),
    ("OMPI_COMM_WORLD_SIZE", "OMPI_COMM_WORLD_RANK", "Open MPI"),
    ("PMIX_SIZE", "PMIX_RANK", "PMIx"),
    ("MPI_LOCALNRANKS", "MPI_LOCALRANKID", "MPI"),
)


@dataclass(frozen=True)
class Launch:
    """What the launcher declares: ``tasks`` processes, this one is ``rank``; ``source`` names the variable."""

    tasks: int = 1
    rank: int = 0
    source: str = ""

    @property
    def parallel(self) -> bool:
        return self.tasks > 1


def _int(env, name) -> int | None:
    with contextlib.suppress(TypeError, ValueError):
        return int(env.get(name))
    return None


def detect_launch(environ=None) -> Launch:
    """The launcher's declared task count and this process' rank (1 task when nothing launched us)."""
    env = os.environ if environ is None else environ
    for size_var, rank_var, _ in _LAUNCHER_VARS:
        size = _int(env, size_var)
        if size is not None and size > 1:
            return Launch(size, _int(env, rank_var) or 0, f"{size_var}={size}")
    if env.get("SLURM_STEP_ID") is not None or env.get("SLURM_STEPID") is not None:
        for size_var in ("SLURM_STEP_NUM_TASKS", "SLURM_NTASKS"):
            size = _int(env, size_var)
            if size is not None and size > 1:
                return Launch(size, _int(env, "SLURM_PROCID") or 0, f"srun {size_var}={size}")
    return Launch()


def task_limit(environ=None) -> tuple[int, str]:
    """How many ranks may run at once here, and whence: the Slurm job's tasks inside a job, else the cores
    this process may run on (its CPU affinity, which a container or ``taskset`` narrows)."""
    env = os.environ if environ is None else environ
    tasks = _int(env, "SLURM_NTASKS")
    if env.get("SLURM_JOB_ID") is not None and tasks is not None and tasks >= 1:
        return tasks, f"the Slurm job's tasks, SLURM_NTASKS={tasks}"
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    return cores, f"the cores this process may use: {cores}"


def check_np(np_: int, environ=None) -> int:
    """``--np`` within 1 and :func:`task_limit` (InputError with both numbers otherwise)."""
    if not 1 <= np_ <= MAX_RANKS:
        raise InputError("--np", np_, f"a number of MPI ranks from 1 to {MAX_RANKS}")
    limit, whence = task_limit(environ)
    if np_ > limit:
        raise InputError("--np", np_, f"at most {limit} ranks ({whence}); more ranks than that only wait for "
                         "each other")
    return np_


def check_local_ranks(environ=None) -> None:
    """Refuse a launch that put more ranks on this node than it has cores (Hydra's ``MPI_LOCALNRANKS``)."""
    env = os.environ if environ is None else environ
    local = _int(env, "MPI_LOCALNRANKS")
    if local is None or local <= 1 or env.get("SLURM_JOB_ID") is not None:
        return  # under Slurm the allocation decides (srun places the tasks it was given)
    limit, whence = task_limit(env)
    if local > limit:
        raise UserError(f"launched as {local} ranks on this node (MPI_LOCALNRANKS={local}) but at most {limit} "
                        f"can run at once ({whence}); launch at most {limit} ranks (mpirun -np {limit})")


def launched_under_mpi() -> bool:
    """True when a launcher (mpirun/mpiexec/srun) started this process as one of several tasks."""
    return detect_launch().parallel


def world_comm():
    """``MPI.COMM_WORLD`` when launched as several tasks that share it (mpi4py imported first), else None.

    Raises :class:`epd.errors.UserError` when the launcher declares N > 1 tasks but this process'
    COMM_WORLD does not have N ranks (it cannot join the launcher's MPI).
    """
    launch = detect_launch()
    if not launch.parallel:
        return None
    check_local_ranks()
    with warnings.catch_warnings():  # mpi4py's own "suspicious MPI execution environment": ours below says more
        warnings.simplefilter("ignore", RuntimeWarning)
        from mpi4py import MPI  # import before creating LAMMPS

    size = MPI.COMM_WORLD.Get_size()
    if size != launch.tasks:
        raise UserError(
            f"launched as {launch.tasks} tasks ({launch.source}) but this process' MPI sees {size} rank(s): "
            "it cannot join the launcher's MPI (epd uses the venv's MPICH); refusing to run "
            f"{launch.tasks} separate copies. Use the venv's mpirun or `epd run --np N`, or srun --mpi=pmi2")
    return MPI.COMM_WORLD if size > 1 else None


def mpirun_command(np_: int, args: list[str]) -> tuple[list[str], dict[str, str]]:
    """The command and environment that run ``epd <args>`` on ``np_`` MPI ranks from this venv."""
    mpirun = venv_lib_dir().parent / "bin" / "mpirun"
    cmd = [str(mpirun), "-np", str(int(np_)), sys.executable, "-m", "epd.cli", *args]
    return cmd, mpi_environment()
