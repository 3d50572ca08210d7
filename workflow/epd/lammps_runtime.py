"""Import and create LAMMPS instances from the PyPI wheel, with no environment set by hand.

The ``mpich`` wheel installs ``libmpi.so.12`` into ``<venv>/lib``, which the
dynamic loader does not search, so ``from lammps import lammps`` fails with
"libmpi.so.12: cannot open shared object file". Loading the library once with
RTLD_GLOBAL before the import fixes it (see shared/hpc-notes.md).
"""

from __future__ import annotations

import ctypes
import os
import sys
from pathlib import Path

_LIBMPI_LOADED = False


def venv_lib_dir() -> Path:
    """The ``lib`` folder of the running interpreter's prefix (where the mpich wheel puts libmpi)."""
    return Path(sys.prefix) / "lib"


def preload_libmpi() -> None:
    """Load ``libmpi.so.12`` globally if the mpich wheel provides it. Idempotent."""
    global _LIBMPI_LOADED
    if _LIBMPI_LOADED:
        return
    lib = venv_lib_dir() / "libmpi.so.12"
    if lib.exists():
        ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
    _LIBMPI_LOADED = True


def lammps_module():
    """Return the ``lammps`` Python module, ready to use."""
    preload_libmpi()
    import lammps

    return lammps


def new_lammps(*, log: str | os.PathLike | None = None, screen: bool = False, comm=None, extra_args=()):
    """Create a ``lammps.lammps`` instance.

    Parameters
    ----------
    log : path or None
        LAMMPS log file; None writes no log.
    screen : bool
        Echo LAMMPS output to the terminal.
    comm : mpi4py communicator or None
        Under ``mpirun``, pass ``MPI.COMM_WORLD`` (mpi4py must be imported first).
    """
    mod = lammps_module()
    args = ["-log", str(log) if log is not None else "none", "-nocite"]
    if not screen:
        args += ["-screen", "none"]
    args += list(extra_args)
    if comm is not None:
        return mod.lammps(cmdargs=args, comm=comm)
    return mod.lammps(cmdargs=args)


def mpi_environment() -> dict[str, str]:
    """Environment for launching ``mpirun`` / the ``lmp`` binary from this venv.

    Those are native programs: only LD_LIBRARY_PATH set before they start lets
    them find libmpi (shared/hpc-notes.md).
    """
    env = dict(os.environ)
    lib = str(venv_lib_dir())
    env["LD_LIBRARY_PATH"] = lib + (os.pathsep + env["LD_LIBRARY_PATH"] if env.get("LD_LIBRARY_PATH") else "")
    return env
