"""The chunk driver: a deck runs in ``run C`` chunks, checked after each, with restarts and signals.

(Over 400 lines on purpose: the chunk loop, its after-chunk checks, restarts, the last frame and the
signal stop all act on one LAMMPS instance and one per-chunk state; split, they would pass that state around.)

:class:`Driver` holds one LAMMPS instance of a run (epd.run.session prepares the folder and records):
it starts LAMMPS with the deck's setup (file names resolved to absolute paths), runs the chunks, checks
them, writes restarts and the last dump frame, and turns failures into one-line errors.

Chunk ends fall on multiples of ``deck.restart_every`` and of a chunk length of about 2e7 atom-steps (at
most MAX_CHUNK_STEPS; deterministic, and chunking does not change the trajectory, see epd.callback
"Chunk boundaries"); they are generated one at a time (memory does not depend on the step count).
After every chunk the driver checks that no atom was lost and that positions and forces are finite,
and that the disk has room for the next chunk; it writes ``restart/restart.<step>.<run id>.bin`` when
due and at the end, and a last dump frame at the final step when the dump interval skips it.

Decided stop: with ``process.stop: decided`` the driver evaluates :class:`epd.analysis.decided.DecidedStop` at
every chunk end before the last (rank 0, on the gathered positions; the verdict is broadcast); when it fires,
that chunk end becomes the run's last step (restart, dump frame, run.json ``stopped``, status completed).

Signals: SIGINT and SIGTERM only set a flag (nothing is raised inside LAMMPS or the ctypes callback);
at the next chunk end all ranks agree on it, the driver writes a restart and a dump frame of that
step, run.json says ``interrupted`` with the step, and :class:`epd.errors.RunInterrupted` carries the
signal (``epd run`` exits 128 + signal: 130 / 143). ``--resume`` continues exactly from there.
"""

from __future__ import annotations

import contextlib
import math
import signal
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..callback import CallbackError, Dispatcher, property_atom_names
from ..contract import ARM_CALLBACK, DUMP_FILE, DUMP_ID, LOG_FILE, RESTART_DIR, RUN_JSON, restart_name
from ..errors import InputError, RunInterrupted, SimulationError, one_line
from ..lammps_runtime import new_lammps
from ..presets import dt_origin
from . import record as rec
from .diagnosis import INSTABILITY, diagnose, lammps_message
from .folder import MIN_FREE_BYTES, RunFolder, free_bytes, lammps_path, resolve_paths, sha256_file

CHUNK_ATOM_STEPS = 2e7  # target atom-steps per chunk (about 2 s at 1e7 atom-steps/s)
MAX_CHUNK_STEPS = 100_000  # so that a stop request waits at most a few seconds even for tiny scenes
MAX_STEPS = 10**10  # upper bound of --steps and of a deck's step count
_SIGNALS = (signal.SIGINT, signal.SIGTERM)


@dataclass
class RunResult:
    """What a finished run (or run segment) did. ``final`` holds tag-sorted arrays of the end state."""

    folder: Path
    first_step: int
    last_step: int
    natoms: int
    wall_time_s: float
    atom_steps_per_s: float
    simulated_time_s: float
    restart: Path | None
    callback: dict | None = None
    final: dict = field(default_factory=dict)
    run_id: str = ""
    stopped: str | None = None  # why the decided-stop rule ended the run before its duration

    @property
    def steps_run(self) -> int:
        return self.last_step - self.first_step


def chunk_ends(start: int, stop: int, restart_every: int, chunk: int) -> Iterator[int]:
    """Steps at which chunks end, lazily: multiples of ``chunk`` and of ``restart_every`` in (start, stop], and stop."""
    s = start
    while s < stop:
        nxt = stop
        for every in (restart_every, chunk):
            if every and every > 0:
                nxt = min(nxt, (s // every + 1) * every)
        s = nxt
        yield s


def check_steps(value, option: str = "--steps") -> int:
    """A step count from the user: an integer in 1..MAX_STEPS."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not 1 <= int(value) <= MAX_STEPS:
        raise InputError(option, value, f"a whole number of steps from 1 to {MAX_STEPS:.0e}")
    return int(value)


class _StopFlag:
    """SIGINT/SIGTERM handler that records the first signal and returns (never raises)."""

    def __init__(self):
        self.signum = 0
        self._old: dict = {}

    def __call__(self, signum, frame):
        if not self.signum:
            self.signum = int(signum)

    def install(self) -> None:
        if threading.current_thread() is not threading.main_thread():
            return  # signals reach only the main thread; a run in a thread stops with its caller
        for s in _SIGNALS:
            self._old[s] = signal.signal(s, self)

    def restore(self) -> None:
        for s, old in self._old.items():
            with contextlib.suppress(Exception):
                signal.signal(s, old)
        self._old.clear()


@contextlib.contextmanager
def stop_on_signal(what: str):
    """Set-up (deck build, writing the run folder): SIGINT/SIGTERM raise :class:`RunInterrupted` at once, so
    that the caller records the interruption and names the command that recovers (without a handler SIGTERM
    would end the process without a word). The chunk loop has its own handler (``_StopFlag``)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        raise RunInterrupted(f"interrupted by {signal.Signals(signum).name} while {what}", int(signum), 0)

    old = {s: signal.signal(s, handler) for s in _SIGNALS}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


class Driver:
    def __init__(self, deck, folder: RunFolder, *, comm, progress, chunk_steps, ghost_sync, resume):
        self.deck = deck
        self.run_folder = folder
        self.folder = folder.path
        self.comm = comm
        self.rank = comm.Get_rank() if comm is not None else 0
        self.nranks = comm.Get_size() if comm is not None else 1
        self.progress = progress and self.rank == 0
        self.chunk_steps = chunk_steps
        self.ghost_sync = ghost_sync
        self.resume = resume
        self.name = str(deck.scene.name)
        self.dt_s = float(deck.dt_s)
        self.run_id = ""
        self.lmp: Any = None  # the lammps instance once started (untyped module)
        self.dispatcher: Dispatcher | None = None
        self.last_restart: tuple[int, Path] | None = None
        self.step = 0
        self.first_step = 0
        self.natoms = 0
        self.has_dump = False
        self.data: dict = {}  # run.json (rank 0)
        self.stop = _StopFlag()
        self._initial = None
        self._good = None
        self._good_step = 0
        self._restart_bytes = 0
        self._dump_bytes_per_chunk = 0
        self.fail_step: int | None = None
        self.segment_t0: float | None = None  # perf_counter at the start of the running segment (rank 0)
        self.stop_rule: Any = None  # epd.analysis.decided.DecidedStop when the scene asks for process.stop: decided
        self._stopped_reason: str | None = None

    # collectives that degrade to no-ops in serial
    def barrier(self):
        if self.comm is not None:
            self.comm.Barrier()

    def allsum(self, v):
        return self.comm.allreduce(v) if self.comm is not None else v

    def allmax(self, v):
        if self.comm is None:
            return v
        from mpi4py import MPI

        return self.comm.allreduce(v, op=MPI.MAX)

    def bcast(self, v):
        return self.comm.bcast(v, root=0) if self.comm is not None else v

    # -- messages ---------------------------------------------------------------------------

    def error(self, step: int, what: str, cause: str) -> SimulationError:
        self.fail_step = step
        kept = f"{RESTART_DIR}/{self.last_restart[1].name}" if self.last_restart is not None else "no restart"
        return SimulationError(
            f"scene {self.name!r}, step {step} (t = {step * self.dt_s:.6g} s): {what}; "
            f"likely cause: {cause} [kept: dumps and {kept} in {self.folder}]"
        )

    def disk_error(self, step: int, what: str) -> SimulationError:
        return self.error(step, what, f"the disk of {self.folder} is full or not writable: free space, then "
                                      f"`epd run --resume {self.folder}` continues from the last restart")

    # -- state ------------------------------------------------------------------------------

    def local_state(self):
        lmp = self.lmp
        n = int(lmp.extract_global("nlocal"))
        tag = np.array(lmp.numpy.extract_atom("id", nelem=n), dtype=np.int64)
        x = np.array(lmp.numpy.extract_atom("x", nelem=n, dim=3), dtype=float).reshape(n, 3)
        r = np.array(lmp.numpy.extract_atom("radius", nelem=n), dtype=float)
        f = np.array(lmp.numpy.extract_atom("f", nelem=n, dim=3), dtype=float).reshape(n, 3)
        return tag, x, r, f

    def gathered_state(self, extra=("type", "q")) -> dict:
        """Tag-sorted global arrays of id, x, radius (+ type, q), on every rank."""
        tag, x, r, _ = self.local_state()
        n = len(tag)
        cols = {"id": tag, "x": x, "radius": r}
        for name in extra:
            if name == "q" and int(self.lmp.extract_setting("q_flag")) != 1:
                continue
            cols[name] = np.array(self.lmp.numpy.extract_atom(name, nelem=n))
        if self.comm is not None:
            cols = {k: np.concatenate(self.comm.allgather(v)) for k, v in cols.items()}
        order = np.argsort(cols["id"], kind="stable")
        return {k: v[order] for k, v in cols.items()}

    def check(self, step: int) -> None:
        """After a chunk: no lost atoms, finite positions and forces, no handler exception."""
        if self.dispatcher is not None:
            try:
                self.dispatcher.raise_if_failed()
            except CallbackError as exc:
                self.fail_step = exc.step
                raise SimulationError(
                    f"scene {self.name!r}, step {exc.step}: {exc} [kept: dumps and restarts in {self.folder}]"
                ) from exc.original
        lmp = self.lmp
        n = int(lmp.extract_global("nlocal"))
        x = lmp.numpy.extract_atom("x", nelem=n, dim=3)
        f = lmp.numpy.extract_atom("f", nelem=n, dim=3)
        bad_x = int(n - np.isfinite(x).all(axis=1).sum()) if n else 0
        bad_f = int(n - np.isfinite(f).all(axis=1).sum()) if n else 0
        total, bad_x, bad_f = self.allsum(n), self.allsum(bad_x), self.allsum(bad_f)
        if total != self.natoms:
            what = f"lost atoms: {self.natoms - total} of {self.natoms} left the box"
            raise self.error(step, what, self.diagnose())
        if bad_x or bad_f:
            what = f"non-finite values: {bad_x} positions and {bad_f} forces are NaN or inf"
            raise self.error(step, what, self.diagnose())

    def remember_good(self, step: int) -> None:
        self._good = self.local_state()
        self._good_step = step

    def _gather(self, state):
        if state is None or self.comm is None:
            return state
        return tuple(np.concatenate(self.comm.allgather(a)) for a in state)

    def diagnose(self, message: str = "") -> str:
        try:
            good, initial = self._gather(self._good), self._gather(self._initial)
            now = self._gather(self.local_state())
            box = self.box()
        except Exception:
            good = initial = now = box = None
        return diagnose(dt_s=self.dt_s, limit_s=float(self.deck.dt_limit_s), good=good, initial=initial,
                        now=now, box=box, first_chunk=self._good_step == self.first_step, message=message,
                        dt_origin=dt_origin((getattr(self.deck.scene, "data", None) or {}).get("numerics") or {}))

    def box(self):
        boxlo, boxhi, _xy, _yz, _xz, periodicity, _ = self.lmp.extract_box()
        return np.array(boxlo), np.array(boxhi), np.array(periodicity, bool)

    # -- LAMMPS -----------------------------------------------------------------------------

    def resolved(self, text: str) -> str:
        return resolve_paths(text, self.folder, [*self.deck.files, DUMP_FILE])

    def start_lammps(self, restart: tuple[int, Path] | None) -> None:
        log = self.folder / LOG_FILE
        if restart is None:
            self.lmp = new_lammps(log=log, comm=self.comm)
            setup = self.deck.setup
        else:
            self.lmp = new_lammps(log=None, comm=self.comm)
            self.lmp.command(f"log {lammps_path(log)} append")
            setup = self.deck.resume_setup(lammps_path(restart[1]))
        if self.deck.callback is not None:
            self.lmp.command(ARM_CALLBACK)  # arms the deck's guarded fix external (callback set below)
        try:
            self.lmp.commands_string(self.resolved(setup))
        except Exception as exc:
            what = "resuming" if restart is not None else "setting up"
            raise SimulationError(
                f"scene {self.name!r}: LAMMPS refused the deck while {what}: {lammps_message(exc)}"
            ) from None
        self.has_dump = bool(self.lmp.has_id("dump", DUMP_ID))
        if restart is not None and self.has_dump:
            # the frame at the restart step is already in the dump
            self.lmp.command(f"dump_modify {DUMP_ID} delay {restart[0] + 1}")
        spec = self.deck.callback
        if spec is not None:
            self.dispatcher = Dispatcher(self.lmp, spec.fix_id, spec.handlers, self.dt_s, comm=self.comm,
                                         prop_names=property_atom_names(setup), ghost_sync=self.ghost_sync,
                                         ghost_charge=spec.ghost_charge)
            self.dispatcher.install()
        self.natoms = int(self.lmp.get_natoms())
        self.step = self.first_step = int(self.lmp.extract_global("ntimestep"))
        self._initial = self.local_state()
        self.remember_good(self.step)

    def chunk_length(self) -> int:
        if self.chunk_steps:
            return int(self.chunk_steps)
        c = min(MAX_CHUNK_STEPS, max(1, int(CHUNK_ATOM_STEPS / max(self.natoms, 1))))
        every = self.deck.callback.every if self.deck.callback is not None else 1
        return max(every, (c // every) * every)

    def lammps_run(self, n: int, post: str) -> None:
        try:
            self.lmp.command(f"run {n} post {post}")
        except Exception as exc:
            step = int(self.lmp.extract_global("ntimestep"))
            msg = lammps_message(exc)
            if type(exc).__name__ == "MPIAbortException":
                print(f"epd run: error: scene {self.name!r}, step {step}: LAMMPS: {one_line(msg)}", file=sys.stderr)
                self.comm.Abort(1)
            if any(k in msg.lower() for k in INSTABILITY):
                raise self.error(step, f"LAMMPS: {msg}", self.diagnose(msg)) from None
            if self.rank == 0 and free_bytes(self.folder) < MIN_FREE_BYTES:
                raise self.disk_error(step, f"LAMMPS: {msg}") from None
            raise self.error(step, f"LAMMPS: {msg}", "see log.lammps") from None

    def write_restart(self, step: int) -> None:
        path = self.folder / RESTART_DIR / restart_name(step, self.run_id)
        try:
            self.lmp.command(f"write_restart {lammps_path(path)}")
        except Exception as exc:
            raise self.disk_error(step, f"writing {RESTART_DIR}/{path.name} failed: {lammps_message(exc)}") from None
        self.barrier()
        bad = None
        if self.rank == 0:
            # LAMMPS does not notice a write cut short by a full disk: a filesystem with no room left
            # after the write may hold a truncated file, which must never be recorded as good
            if free_bytes(self.folder) < 64 * 1024:
                with contextlib.suppress(OSError):
                    path.unlink()
                bad = f"writing {RESTART_DIR}/{path.name} filled the disk (file removed)"
            else:
                size = path.stat().st_size
                self._restart_bytes = size
                self.data.setdefault("restarts", {})[path.name] = {
                    "step": step, "bytes": size, "sha256": sha256_file(path)}
        bad = self.bcast(bad)
        if bad:
            raise self.disk_error(step, bad)
        self.last_restart = (step, path)

    def check_space(self, step: int) -> None:
        """Refuse to start a chunk the disk cannot hold (LAMMPS would write truncated dumps silently)."""
        short_of = None
        if self.rank == 0:
            need = MIN_FREE_BYTES + 2 * (self._restart_bytes + self._dump_bytes_per_chunk)
            free = free_bytes(self.folder)
            if free < need:
                short_of = f"only {free / 1e6:.3g} MB free, the next chunk needs about {need / 1e6:.3g} MB"
        short_of = self.bcast(short_of)
        if short_of:
            raise self.disk_error(step, f"disk nearly full: {short_of}")

    def write_last_frame(self, step: int) -> bool:
        """A dump frame at ``step`` when the dump interval skips it (the run's last or interrupted step)."""
        every = int(self.deck.dump_every)
        if not self.has_dump or every <= 0 or step % every == 0:
            return False
        self.lmp.command(f"dump_modify {DUMP_ID} every 1")
        self.lammps_run(0, "no")
        self.lmp.command(f"dump_modify {DUMP_ID} every {every}")
        return True

    def record_stop(self, step: int, verdict) -> None:
        """run.json ``stopped``: the rule, when it fired and why (rank 0)."""
        self._stopped_reason = verdict.reason
        if self.rank == 0:
            ev = {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in verdict.evidence.items()}
            self.data["stopped"] = {"rule": "decided", "at_step": int(step), "at_time_s": step * self.dt_s,
                                    "duration_s": int(self.deck.n_steps) * self.dt_s, "reason": verdict.reason,
                                    "evidence": ev}

    def decided(self, step: int):
        """The decided-stop rule at ``step`` (the same verdict on every rank), or None without the rule."""
        if self.stop_rule is None:
            return None
        state, box = self.gathered_state(extra=("type",)), self.box()
        verdict, failed = None, None
        if self.rank == 0:
            try:
                verdict = self.stop_rule.check(state, box, step)
            except Exception as exc:  # every rank leaves with the same error (no rank waits in a collective)
                failed = one_line(f"{type(exc).__name__}: {exc}")
        verdict, failed = self.bcast((verdict, failed))
        if failed:
            raise self.error(step, f"the decided-stop rule failed: {failed}",
                             "a bug in epd.analysis.decided (set process.stop: duration to run on)")
        return verdict

    def save_json(self, **kw) -> None:
        if self.rank == 0:
            self.data.update(kw)
            if self.segment_t0 is not None:  # the running segment (the last one) as far as it got
                self.data["segments"][-1].update(end_step=self.data.get("steps", self.step),
                                                 wall_time_s=time.perf_counter() - self.segment_t0)
            rec.write_json(self.folder / RUN_JSON, self.data, on_full=self.run_folder.release_reserve)

    # -- the run ----------------------------------------------------------------------------

    def run_steps(self, stop: int) -> RunResult:
        lmp = self.lmp
        start = self.step
        restart_every = int(self.deck.restart_every or 0)
        bar = _progress_bar(self.progress, stop - start, self.name)
        dump = self.folder / DUMP_FILE
        if (self.deck.scene.to_dict().get("process") or {}).get("stop", "duration") != "duration":
            from ..analysis.decided import DecidedStop  # the analysis (MDAnalysis) only for runs that ask

            self.stop_rule = DecidedStop.from_deck(self.deck)
        if self.rank == 0 and self.stop_rule is not None:
            self.data.setdefault("stopped", None)
        t0 = time.perf_counter()
        self.stop.install()
        try:
            # a zero-length first chunk computes the initial forces (checked, and kept for diagnosis)
            self.lammps_run(0, "no")
            self.check(start)
            if self.dispatcher is not None:
                self.dispatcher.rewind(start)  # the next run recomputes step `start` as a straight run has it
            self.remember_good(start)
            for end in chunk_ends(start, stop, restart_every, self.chunk_length()):
                self.check_space(self.step)
                n = end - self.step
                size0 = dump.stat().st_size if self.rank == 0 and dump.exists() else 0
                self.lammps_run(n, "yes" if end == stop else "no")
                if self.rank == 0 and dump.exists():
                    self._dump_bytes_per_chunk = max(self._dump_bytes_per_chunk, dump.stat().st_size - size0)
                self.step = end
                self.check(end)
                verdict = self.decided(end) if end < stop else None
                if verdict is not None and verdict.decided:
                    self.record_stop(end, verdict)
                    stop = end  # the state is final: this chunk end is the run's last step
                signum = self.allmax(self.stop.signum) if end < stop else 0  # at the last step: completed
                restart_due = end == stop or bool(restart_every and end % restart_every == 0) or bool(signum)
                rewound = self.dispatcher.rewind(end) if self.dispatcher is not None else False
                if restart_due:
                    self.write_restart(end)
                if end == stop or signum:
                    framed = self.write_last_frame(end)
                    if rewound and not framed:
                        # leave the instance as the continuous run has it (post-handler state)
                        assert self.dispatcher is not None  # rewinds happen only with a callback
                        self.dispatcher.dispatch(end, int(lmp.extract_global("nlocal")))
                    self.check(end)
                self.remember_good(end)
                if bar is not None:
                    bar.update(n)
                    bar.set_postfix_str(f"t = {end * self.dt_s:.4g} s", refresh=True)
                if restart_due and self.last_restart is not None:
                    self.save_json(steps=end, simulated_time_s=end * self.dt_s,
                                   last_restart=f"{RESTART_DIR}/{self.last_restart[1].name}")
                if end == stop:
                    break
                if signum:
                    name = signal.Signals(signum).name
                    raise RunInterrupted(
                        f"scene {self.name!r}: interrupted by {name} at step {end} (t = {end * self.dt_s:.6g} s); "
                        f"restart and dump frame written; continue with `epd run --resume {self.folder}`",
                        signum, end)
        finally:
            self.stop.restore()
            if bar is not None:
                bar.close()
        wall = time.perf_counter() - t0
        steps_run = stop - start
        return RunResult(
            folder=self.folder, first_step=start, last_step=stop, natoms=self.natoms, wall_time_s=wall,
            atom_steps_per_s=self.natoms * steps_run / wall if wall > 0 else math.inf,
            simulated_time_s=stop * self.dt_s,
            restart=self.last_restart[1] if self.last_restart else None,
            callback=self.dispatcher.stats.as_dict() if self.dispatcher is not None else None,
            final=self.gathered_state(), run_id=self.run_id, stopped=self._stopped_reason)

    def close(self):
        if self.lmp is not None:
            with contextlib.suppress(Exception):
                self.lmp.close()
            self.lmp = None


def _progress_bar(enabled: bool, total: int, name: str):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="step", unit_scale=True, file=sys.stderr, desc=name, dynamic_ncols=True,
                mininterval=0.5)
