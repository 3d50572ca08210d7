"""Run a deck in-process through the ``lammps`` Python module (driver side of docs/deck_run_interface.md).

API
---
``run_deck(deck, folder, steps=None, progress=True)``
    Write the deck into ``folder`` (missing or empty; ``overwrite=True`` replaces a previous run) and run
    it from step 0. Returns a :class:`RunResult`.
``resume_deck(deck, folder, steps=None, progress=True)``
    Continue the run in ``folder`` from its last verified restart, up to ``deck.n_steps`` (or ``steps``
    more), appending to the dump and the log; step numbers and the clock continue.
``run_scene(scene, folder, ...)`` / ``resume_folder(folder, ...)``
    The same from a scene (path, shipped name or ``Scene``) or from a run folder (its ``scene.yaml``);
    what ``epd run`` calls.

The package
-----------
``session`` (one run or resume: claim, start, record), ``driver`` (chunks, checks, restarts, signals), ``folder`` (ownership, lock, verified restarts, dump
surgery, absolute paths for LAMMPS), ``record`` (run.json, LAMMPS warnings), ``diagnosis`` (the likely
cause of a failure), ``mpi`` (launcher detection, COMM_WORLD, ``--np`` re-launch). A failure (LAMMPS
error, lost atoms, non-finite values, a handler exception, a full disk) becomes one
:class:`epd.errors.SimulationError` naming the scene, the step and the likely cause; the dumps and the
restarts written before it are kept, and ``run.json`` records ``status: "failed"`` and the message.
SIGINT/SIGTERM stop at the next chunk end (:class:`epd.errors.RunInterrupted`).

Files of a run folder: ``in.lammps`` and the deck's files, ``scene.yaml`` (the validated scene, used by
``--resume``), ``log.lammps``, ``dump.lammpstrj``, ``restart/restart.<step>.<run id>.bin``, ``run.json``
and the lock ``.epd.lock`` (docs/architecture.md "Run outputs").

Under MPI every rank runs the same driver: mpi4py is imported before LAMMPS is created with
``comm=MPI.COMM_WORLD``, handlers see each rank's local atoms, and only rank 0 writes files other than
LAMMPS' own and prints.
"""

from __future__ import annotations

from pathlib import Path

from ..contract import RUN_JSON, SCENE_FILE
from ..errors import InputError, UserError, short
from .driver import CHUNK_ATOM_STEPS, MAX_STEPS, RunResult, check_steps, chunk_ends, stop_on_signal
from .folder import last_restart, restart_files, truncate_dump
from .mpi import detect_launch, launched_under_mpi, mpirun_command, world_comm
from .record import read_json, setup_recovery
from .session import execute, verify_deck_files

__all__ = [
    "CHUNK_ATOM_STEPS", "MAX_STEPS", "RunResult", "build_scene_deck", "check_steps", "chunk_ends",
    "detect_launch", "last_restart", "launched_under_mpi", "mpirun_command", "restart_files", "resume_deck",
    "resume_folder", "run_deck", "run_scene", "truncate_dump", "world_comm",
]


def run_deck(deck, folder, *, steps: int | None = None, progress: bool = True, comm="auto",
             chunk_steps: int | None = None, ghost_sync: bool = True, overwrite: bool = False) -> RunResult:
    """Write ``deck`` into ``folder`` and run it from step 0 for ``steps`` (default ``deck.n_steps``) steps.

    ``comm``: an mpi4py communicator, None (serial) or "auto" (COMM_WORLD when launched as several
    tasks). ``chunk_steps`` overrides the chunk length (results do not depend on it). ``overwrite``
    replaces a previous run in ``folder`` (otherwise a non-empty folder is refused).
    Raises :class:`epd.errors.SimulationError` on failure (one line, names scene, step and cause).
    """
    return execute(deck, folder, steps=steps, progress=progress, comm=comm, chunk_steps=chunk_steps,
                   ghost_sync=ghost_sync, resume=False, overwrite=overwrite)


def resume_deck(deck, folder, *, steps: int | None = None, progress: bool = True, comm="auto",
                chunk_steps: int | None = None, ghost_sync: bool = True) -> RunResult:
    """Continue the run in ``folder`` from its last verified restart up to ``deck.n_steps`` (or ``steps`` more)."""
    return execute(deck, folder, steps=steps, progress=progress, comm=comm, chunk_steps=chunk_steps,
                   ghost_sync=ghost_sync, resume=True)


def build_scene_deck(scene):
    """The deck of a scene given as a ``Scene``, a path or a shipped scene name."""
    from ..deck import build_deck
    from ..scene import Scene, load_scene

    if not isinstance(scene, Scene):
        scene = load_scene(scene)
    return build_deck(scene)


def run_scene(scene, folder, **kw) -> RunResult:
    """``epd run SCENE -o DIR``: build the deck of ``scene`` and run it (keywords as :func:`run_deck`)."""
    with stop_on_signal("building the deck (nothing was written to the run folder); run the same command again"):
        deck = build_scene_deck(scene)
    return run_deck(deck, folder, **kw)


def resume_folder(folder, **kw) -> RunResult:
    """``epd run --resume DIR``: rebuild the deck from ``DIR/scene.yaml`` and continue the run."""
    folder = Path(folder)
    scene_file = folder / SCENE_FILE
    record = read_json(folder / RUN_JSON)
    if record.get("status") == "starting":  # before scene.yaml: an interrupted set-up may not have written it
        raise UserError(f"--resume {short(str(folder))}: its run never started (its set-up was interrupted before "
                        f"step 0; no restart): {setup_recovery(folder.absolute(), record)}")
    if not scene_file.is_file():
        raise InputError("--resume", str(folder), f"a run folder written by `epd run` (with {SCENE_FILE})")
    with stop_on_signal("building the deck (the run folder is unchanged); run the same command again"):
        deck = build_scene_deck(scene_file)
    verify_deck_files(folder, record, deck)  # the run's files: as written, and as this epd builds them
    return resume_deck(deck, folder, **kw)
