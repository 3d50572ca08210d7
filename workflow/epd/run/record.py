"""run.json: the record of a run (docs/architecture.md "Run outputs"), always true, written atomically.

Keys: ``status`` (running, completed, failed, interrupted), ``run_id``, ``steps`` / ``n_steps``,
``simulated_time_s``, ``wall_time_s``, ``atom_steps_per_s``, ``mpi_ranks`` (ranks actually used),
scene (name, sha256, content), ``inputs`` (the files the scene reads: path and sha256), ``deck_sha256``
(the deck without comments, epd.content), ``file_sha256`` (name -> sha256 of every file the deck wrote into the
folder, in.lammps included; ``--resume`` refuses a folder where one differs), versions, ``interaction``, output intervals, ``dt_limit_s``, deck
``warnings``, ``table_report``, ``model_choices`` (what the effects resolved at build, e.g. the contact
softening and its Hertz overlap), ``stopped`` (the decided-stop rule's record, docs/analysis.md), ``segments`` (one per ``epd run`` / ``--resume``, written at its start and updated at every
restart: a segment killed without a word is ``killed`` after the next ``--resume``), ``last_restart``,
``restarts`` (name -> step, bytes, sha256, recorded when written), ``files`` (the deck's files),
``lammps_warnings`` (count and the distinct messages of log.lammps), per segment ``lammps_timer`` (LAMMPS's
timer summed over the segment's runs, with the ranks' spread: epd.run.lammps_log), ``error`` / ``failed_at_step``,
``interrupted_at_step`` / ``signal``.

Writes go to a temporary file in the folder then ``os.replace``; the temporary is removed when the write
fails. When the disk is full the folder's space reserve is released and the write retried once.
"""

from __future__ import annotations

import contextlib
import importlib.metadata
import json
import math
import os
import re
import signal
import time
from collections import Counter
from pathlib import Path

import numpy as np

from .. import __version__
from ..content import input_hashes
from ..contract import LOG_FILE, RESTART_DIR
from .lammps_log import balance_summary, run_timings

MAX_WARNING_KINDS = 20


def read_json(path: Path) -> dict:
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    return str(o)


def write_json(path: Path, data: dict, on_full=None) -> None:
    """Write ``data`` to ``path`` atomically; ``on_full()`` frees space before the one retry on ENOSPC."""
    text = json.dumps(data, indent=2, default=_json_default) + "\n"
    for attempt in (0, 1):
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        try:
            with tmp.open("w") as fh:
                fh.write(text)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, path)
            return
        except OSError as exc:
            with contextlib.suppress(OSError):
                tmp.unlink()
            if attempt == 0 and on_full is not None and exc.errno in (28, 122):  # ENOSPC, EDQUOT
                on_full()
                continue
            raise


def versions() -> dict:
    try:
        wheel = importlib.metadata.version("lammps")
    except importlib.metadata.PackageNotFoundError:  # pragma: no cover
        wheel = None
    return {"epd_version": __version__, "lammps_package_version": wheel}


def finite_or_none(v):
    return float(v) if v is not None and math.isfinite(float(v)) else None


_WARN_RE = re.compile(r"^WARNING(?: on proc \d+)?: (.*?)(?: \(src/[^)]*\))?\s*$")


def lammps_warnings(log: Path, offset: int = 0) -> Counter:
    """The WARNING lines of ``log`` from byte ``offset`` on, counted by message (source location dropped)."""
    out: Counter = Counter()
    with contextlib.suppress(OSError), log.open("rb") as fh:
        fh.seek(offset)
        for raw in fh:
            if raw.startswith(b"WARNING"):
                m = _WARN_RE.match(raw.decode("utf-8", "replace"))
                if m:
                    out[m.group(1)[:200]] += 1
    return out


def log_timer(log: Path, offset: int = 0) -> dict | None:
    """LAMMPS's timer of the runs in ``log`` from byte ``offset`` on (epd.run.lammps_log.balance_summary)."""
    try:
        with log.open("rb") as fh:
            fh.seek(offset)
            text = fh.read().decode("utf-8", "replace")
    except OSError:
        return None
    return balance_summary(run_timings(text)) or None


def merge_warnings(old: dict | None, new: Counter) -> dict:
    """run.json's ``lammps_warnings``: {count, messages: [{message, count}] (most frequent first)}."""
    counts: Counter = Counter()
    for item in (old or {}).get("messages", []):
        counts[item["message"]] += int(item["count"])
    counts.update(new)
    total = int((old or {}).get("count", 0)) + sum(new.values())
    return {"count": total,
            "messages": [{"message": m, "count": c} for m, c in counts.most_common(MAX_WARNING_KINDS)]}


def setup_recovery(folder: Path, record: dict) -> str:
    """The one command that recovers a folder whose set-up was interrupted (run.json ``starting``: no step ran,
    its files may be partial): the same run started again in place."""
    scene = record.get("scene_source") or "SCENE"
    return f"start it again with `epd run {scene} -o {folder} --overwrite`"


# -- the record of a driver (epd.run.driver.Driver) ------------------------------------------


def base_json(driver, old: dict) -> dict:
    deck = driver.deck
    scene = deck.scene
    return {
        "status": "running",
        "run_id": driver.run_id,
        "lammps_units": "micro",
        "dimension": int(driver.lmp.extract_setting("dimension")),
        "dt_s": driver.dt_s,
        "seed": deck.seed,
        "steps": driver.step,
        "n_steps": int(deck.n_steps),
        "simulated_time_s": driver.step * driver.dt_s,
        "wall_time_s": 0.0,
        "atom_steps_per_s": None,
        "natoms": driver.natoms,
        "scene_name": driver.name,
        "scene_sha256": scene.sha256,
        "scene": scene.to_dict(),
        "inputs": input_hashes(scene.to_dict()),
        "deck_sha256": deck.sha256,
        "file_sha256": dict(old.get("file_sha256") or {}),
        **versions(),
        "lammps_version": str(driver.lmp.version()),
        "interaction": dict(deck.interaction) or None,
        "dump_every": int(deck.dump_every),
        "restart_every": int(deck.restart_every),
        "thermo_every": int(deck.thermo_every),
        "callback_every": deck.callback.every if deck.callback is not None else None,
        "mpi_ranks": driver.nranks,
        "dt_limit_s": finite_or_none(deck.dt_limit_s),
        "warnings": list(deck.warnings),
        "table_report": dict(deck.table_report),
        "model_choices": dict(getattr(deck, "model_choices", {}) or {}),
        "files": sorted(deck.files),
        # a segment still "running" in the old record was killed without a word (SIGKILL, power cut): it ran
        # up to its last record (end_step, wall_time_s as of its last restart)
        "segments": [s | {"status": "killed"} if s.get("status") == "running" else s
                     for s in old.get("segments", [])],
        "restarts": dict(old.get("restarts", {})),
        "last_restart": old.get("last_restart"),
        "lammps_warnings": old.get("lammps_warnings") or {"count": 0, "messages": []},
        "error": None,
    }


def finish_json(driver, seg: dict, result, status: str, error: str | None,
                 log_offset: int, signum: int = 0) -> None:
    data = driver.data
    warns = lammps_warnings(driver.folder / LOG_FILE, log_offset)
    data["lammps_warnings"] = merge_warnings(data.get("lammps_warnings"), warns)
    seg.update(end_step=driver.step if result is None else result.last_step, status=status,
               wall_time_s=result.wall_time_s if result is not None else time.perf_counter() - seg.pop("_t0"),
               lammps_warnings=sum(warns.values()), lammps_timer=log_timer(driver.folder / LOG_FILE, log_offset))
    seg.pop("_t0", None)
    if result is not None:
        seg["atom_steps_per_s"] = result.atom_steps_per_s
        seg["callback"] = result.callback
    driver.segment_t0 = None
    data["segments"][-1] = seg  # the running entry written at its start
    done = [s for s in data["segments"] if s.get("status") in ("completed", "interrupted", "killed")]
    wall = sum(s["wall_time_s"] for s in done)
    atom_steps = sum(driver.natoms * (s["end_step"] - s["start_step"]) for s in done)
    step = driver.last_restart[0] if driver.last_restart and status != "completed" else driver.step
    data.update(
        status=status, steps=step, simulated_time_s=step * driver.dt_s, wall_time_s=wall,
        atom_steps_per_s=atom_steps / wall if wall > 0 else None,
        last_restart=f"{RESTART_DIR}/{driver.last_restart[1].name}" if driver.last_restart else None,
        error=error, failed_at_step=driver.fail_step if status == "failed" else None,
        interrupted_at_step=driver.step if status == "interrupted" else None,
        signal=signal.Signals(signum).name if signum else None,
    )
    driver.save_json()
