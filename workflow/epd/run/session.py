"""One ``epd run`` / ``--resume``: validate and claim the folder on rank 0, start the driver, keep run.json true.

:func:`execute` is what :func:`epd.run.run_deck` and :func:`epd.run.resume_deck` call. Rank 0 checks
the step counts, creates and locks the folder, claims it for a new run (or finds the verified restart of
the run to resume) and every rank leaves with the same error when that fails. Then the deck files are
written (new run) or the dump is cut back to the restart (resume), LAMMPS starts, the chunks run, and
whatever ends the run (completion, a failure, a signal, a full disk, any exception) is recorded in
run.json before the lock is released.
"""

from __future__ import annotations

import contextlib
import sys
import time
import uuid
from pathlib import Path

from ..contract import DECK_FILE, DUMP_FILE, LOG_FILE, RESTART_DIR, RUN_JSON, SCENE_FILE, restart_name
from ..errors import InputError, RunInterrupted, SimulationError, UserError, one_line, short
from . import record as rec
from .driver import MAX_STEPS, Driver, RunResult, check_steps, stop_on_signal
from .folder import RunFolder, is_disk_full, sha256_file, truncate_dump
from .mpi import world_comm


def _verified_restart(folder: RunFolder, record: dict) -> tuple[int, Path]:
    """The latest restart of the run recorded in run.json whose size and sha256 match the record."""
    where = short(str(folder.path))
    run_id = record.get("run_id")
    if not record:
        raise UserError(f"--resume {where}: {RUN_JSON} cannot be read (not a JSON record): this folder cannot be resumed")
    if not run_id:
        raise UserError(f"--resume {where}: run.json has no run id (a run of an older epd): start a new run")
    recorded = sorted(((int(v["step"]), name, v) for name, v in (record.get("restarts") or {}).items()
                       if isinstance(v, dict) and name == restart_name(v.get("step", -1), run_id)), reverse=True)
    present = [(s, n, v) for s, n, v in recorded if (folder.restart_dir / n).is_file()]
    if not present:
        raise InputError("--resume", str(folder.path), f"a run folder with restart files of run {run_id} in "
                         f"{RESTART_DIR}/ (none is left)")
    step, name, v = present[0]
    path = folder.restart_dir / name
    earlier = f"; remove it to resume from step {present[1][0]}" if len(present) > 1 else ""
    size = path.stat().st_size
    if size != int(v["bytes"]):
        raise UserError(f"--resume {where}: {RESTART_DIR}/{name} is corrupted ({size} bytes, {v['bytes']} when "
                        f"written){earlier}")
    if sha256_file(path) != v["sha256"]:
        raise UserError(f"--resume {where}: {RESTART_DIR}/{name} is corrupted (its sha256 differs from the one "
                        f"recorded when it was written){earlier}")
    return step, path


def verify_deck_files(folder: Path, record: dict, deck=None) -> None:
    """Refuse to resume a folder whose deck files (in.lammps, tables, data file, scene.yaml) are not the ones the
    run wrote (their sha256 in run.json ``file_sha256``) or, given ``deck``, not the ones it builds now (what
    ``epd run --resume`` checks with the deck the installed epd builds from scene.yaml: there, files with a recorded
    sha256 are checked by it alone, and in.lammps and unrecorded files must equal the rebuilt ones).

    LAMMPS reads the tables and the data file from the folder, so an edited table would be run silently."""
    where = short(str(folder))
    recorded = record.get("file_sha256") or {}
    expected = {DECK_FILE: deck.text(), **deck.files} if deck is not None else {}
    new_run = f"start a new run (`epd run {where}/{SCENE_FILE} -o NEW_DIR`)"
    names = [DECK_FILE, *sorted(set(expected) | set(recorded) - {DECK_FILE})]
    for name in names:
        path = folder / name
        if (name in recorded or name in expected) and not path.is_file():
            raise UserError(f"--resume {where}: {name} is missing (the run read it); {new_run}")
        if name in recorded and sha256_file(path) != recorded[name]:
            raise UserError(f"--resume {where}: {name} changed since the run wrote it (its sha256 differs from the "
                            f"one in {RUN_JSON} file_sha256): restore it, or {new_run}")
    # a file verified by its recorded hash is the run's own (a benchmark's prepared data file, say); the deck
    # text is always compared, since the resume runs the commands the installed epd builds
    for name in names:
        if name in recorded and name != DECK_FILE:
            continue
        if name in expected and (folder / name).read_bytes() != expected[name].encode():
            raise UserError(f"--resume {where}: {name} differs from the one the installed epd builds from "
                            f"{SCENE_FILE} (the code or the table cache changed since the run); {new_run}")


def _prepare(deck, folder: RunFolder, *, steps, resume: bool, overwrite: bool):
    """Rank 0: validate, lock and claim the folder; returns (run_id, restart, stop, old record, note)."""
    if steps is not None:
        steps = check_steps(steps)
    n_steps = int(deck.n_steps)
    if n_steps > MAX_STEPS:
        raise InputError("process.duration_s", f"{n_steps} steps", f"at most {MAX_STEPS:.0e} steps of dt")
    if resume:
        if not (folder.path / RUN_JSON).is_file():
            raise InputError("--resume", str(folder.path), f"a run folder written by `epd run` (with {RUN_JSON} "
                             f"and restart files in {RESTART_DIR}/)")
        folder.create()
        folder.lock()
        old = rec.read_json(folder.path / RUN_JSON)
        if old.get("status") == "starting":
            raise UserError(f"--resume {short(str(folder.path))}: its run never started (its set-up was interrupted "
                            f"before step 0; no restart): {rec.setup_recovery(folder.path, old)}")
        restart = _verified_restart(folder, old)
        verify_deck_files(folder.path, old)  # (the deck given is the caller's: resume_deck may change it)
        stop = n_steps if steps is None else restart[0] + steps
        if stop <= restart[0]:
            raise InputError("--steps", steps, f"the run already reached step {restart[0]} of {n_steps}; "
                             "pass --steps N to continue N more steps")
        return old["run_id"], restart, stop, old, None
    folder.create()
    folder.lock()
    note = folder.claim_new(overwrite, rec.read_json)
    return uuid.uuid4().hex[:12], None, (n_steps if steps is None else steps), {}, note


def _share(driver: Driver, fn):
    """Run ``fn`` on rank 0 and give its result (or its user-facing error) to every rank."""
    out = err = None
    if driver.rank == 0:
        try:
            out = fn()
        except Exception as exc:
            err = exc
    failed = driver.bcast(None if err is None else (isinstance(err, SimulationError), str(err)))
    if err is not None:
        raise err
    if failed is not None:
        raise (SimulationError if failed[0] else UserError)(failed[1])
    return driver.bcast(out)


def execute(deck, folder, *, steps, progress, comm, chunk_steps, ghost_sync, resume, overwrite=False) -> RunResult:
    if comm == "auto":
        comm = world_comm()
    rf = RunFolder(folder, option="--resume" if resume else "-o")
    driver = Driver(deck, rf, comm=comm, progress=progress, chunk_steps=chunk_steps, ghost_sync=ghost_sync,
                     resume=resume)
    try:
        try:
            prepared = _share(driver, lambda: _prepare(deck, rf, steps=steps, resume=resume, overwrite=overwrite))
        except BaseException:
            if driver.rank == 0:
                rf.abandon()  # refused before anything was written: no lock file left in a folder not ours
            raise
        run_id, restart, stop, old, note = prepared
        if note and driver.rank == 0:
            print(f"epd run: {note}", file=sys.stderr)
        driver.run_id = run_id
        return _run(driver, restart, stop, old)
    finally:
        driver.close()
        if driver.rank == 0:
            rf.release_reserve()
            rf.unlock()


def _run(driver: Driver, restart, stop: int, old: dict) -> RunResult:
    deck, folder = driver.deck, driver.folder

    def write_files() -> int:
        """Rank 0: the deck's files (new run) or the dump cut back to the restart (resume); the log's size."""
        try:
            (folder / RESTART_DIR).mkdir(exist_ok=True)
            if restart is None:
                # first of all a record: a folder left half-written (a full disk, a kill) is still known as this
                # run's, and says how to start it again
                source = Path(str(getattr(deck.scene, "source", "inline")))
                starting = {"status": "starting", "run_id": driver.run_id, "scene_name": driver.name, "steps": 0,
                            "scene_source": str(source.resolve()) if source.is_file() else None,
                            "files": sorted(deck.files)}
                rec.write_json(folder / RUN_JSON, starting)
                try:
                    with stop_on_signal("writing the run folder"):
                        deck.write(folder)
                        _write_scene_yaml(deck.scene, folder / SCENE_FILE)
                except RunInterrupted as exc:
                    raise RunInterrupted(f"scene {driver.name!r}: {exc} (before step 0; {RUN_JSON} says starting); "
                                         f"{rec.setup_recovery(folder, starting)}", exc.signum, 0) from None
                written.update({n: sha256_file(folder / n) for n in (DECK_FILE, SCENE_FILE, *sorted(deck.files))})
                rec.write_json(folder / RUN_JSON, {**starting, "file_sha256": written})
            else:
                truncate_dump(folder / DUMP_FILE, restart[0])
        except OSError as exc:
            raise SimulationError(f"scene {driver.name!r}: cannot write the run folder {folder}: "
                                  f"{exc.strerror or exc}") from None
        driver.run_folder.make_reserve()
        with contextlib.suppress(OSError):
            return (folder / LOG_FILE).stat().st_size if restart is not None else 0
        return 0

    written: dict[str, str] = {}  # name -> sha256 of the deck's files as written (rank 0, new runs)
    log_offset = _share(driver, write_files)
    driver.barrier()
    driver.last_restart = restart
    driver.start_lammps(restart)
    limit = rec.finite_or_none(deck.dt_limit_s)
    seg: dict = {}
    if driver.rank == 0:
        announced = any(w.startswith(("UNSTABLE TIME STEP", "TIME STEP BEYOND")) for w in deck.warnings)
        if limit is not None and driver.dt_s > limit and not announced:
            print(f"epd run: warning: scene {driver.name!r}: dt = {driver.dt_s:.3g} s is above the stability "
                  f"limit {limit:.3g} s of the stiffest interaction (forced through); watch for a failure",
                  file=sys.stderr)
        for w in deck.warnings:
            print(f"epd run: warning: scene {driver.name!r}: {w}", file=sys.stderr)
        driver.data = rec.base_json(driver, old)
        if written:
            driver.data["file_sha256"] = written
        seg = {"start_step": driver.step, "end_step": None, "mpi_ranks": driver.nranks,
               "resumed_from": f"{RESTART_DIR}/{restart[1].name}" if restart else None, "_t0": time.perf_counter()}
        # the segment is in run.json from its start and kept up to date at every restart (Driver.save_json), so a
        # run killed without a word (SIGKILL, power cut) still records it; --resume marks it killed
        driver.data["segments"].append({k: v for k, v in seg.items() if k != "_t0"}
                                       | {"status": "running", "wall_time_s": 0.0})
        driver.segment_t0 = seg["_t0"]
        driver.save_json()
    result = None
    status, error, signum = "failed", None, 0
    try:
        result = driver.run_steps(stop)
        status = "completed"
        return result
    except RunInterrupted as exc:
        status, signum = "interrupted", exc.signum
        raise
    except SimulationError as exc:
        error = str(exc)
        raise
    except OSError as exc:
        err = driver.disk_error(driver.step, f"writing the run folder failed: {exc.strerror or exc}") \
            if is_disk_full(exc) or isinstance(exc, PermissionError) else None
        error = str(err or exc)
        if err is not None:
            raise err from None
        raise
    except KeyboardInterrupt:
        status, error = "interrupted", "KeyboardInterrupt outside the signal handler"
        raise
    except Exception as exc:
        error = one_line(f"{type(exc).__name__}: {exc}")
        raise
    finally:
        if driver.rank == 0 and driver.data:
            with contextlib.suppress(OSError):  # nothing more to do when not even run.json can be written
                rec.finish_json(driver, seg, result, status, error, log_offset, signum)
        if driver.rank == 0 and result is not None:
            warned = driver.data["lammps_warnings"]
            if warned["count"]:
                # the shipped scenes' decks raise none: name the one that came, so it is not a riddle
                first = warned["messages"][0]["message"] if warned["messages"] else ""
                print(f"epd run: {warned['count']} LAMMPS warning(s) in log.lammps (most often: {first!r}), "
                      "summarised in run.json lammps_warnings", file=sys.stderr)


def _write_scene_yaml(scene, path: Path) -> None:
    import yaml

    path.write_text(yaml.safe_dump(scene.to_dict(), sort_keys=False))
