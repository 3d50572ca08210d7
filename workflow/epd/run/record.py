"""run.json: the record of a run (docs/architecture.md "Run outputs"), always true, written atomically.

Keys: ``status`` (running, completed, failed, interrupted), ``run_id``, ``steps`` / ``n_steps``,
``simulated_time_s``, ``wall_time_s``, ``atom_steps_per_s``, ``mpi_ranks`` (ranks actually used),
scene (name, sha256, content), versions, ``interaction``, output intervals, ``dt_limit_s``, deck
``warnings``, ``table_report``, ``segments`` (one per ``epd run`` / ``--resume``), ``last_restart``,
``restarts`` (name -> step, bytes, sha256, recorded when written), ``files`` (the deck's files),
``lammps_warnings`` (count and the distinct messages of log.lammps), ``error`` / ``failed_at_step``,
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
from collections import Counter
from pathlib import Path

import numpy as np

from .. import __version__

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


def merge_warnings(old: dict | None, new: Counter) -> dict:
    """run.json's ``lammps_warnings``: {count, messages: [{message, count}] (most frequent first)}."""
    counts: Counter = Counter()
    for item in (old or {}).get("messages", []):
        counts[item["message"]] += int(item["count"])
    counts.update(new)
    total = int((old or {}).get("count", 0)) + sum(new.values())
    return {"count": total,
            "messages": [{"message": m, "count": c} for m, c in counts.most_common(MAX_WARNING_KINDS)]}
