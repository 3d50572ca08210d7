"""Content identity: the SHA-256 of the files a scene reads and of the deck a scene builds (docs/integrity.md).

A result is identified by the content of everything that decided it, never by a name or a path:

- :func:`input_hashes` -- the files a scene names (every scene key of kind ``path_or_default``: today
  ``particles.zeta_csv``), by the SHA-256 of their bytes. A campaign point id hashes them with the scene
  (:func:`epd.campaign.spec.point_id`) and run.json records them (``inputs``).
- :func:`deck_sha256` -- the deck as LAMMPS runs it: ``in.lammps`` and every file it reads (tables, data
  file), each without its comments (and the data file without its title line, which LAMMPS skips), so a
  changed time step, step count, table value or any numerics value the deck states changes it, and a
  changed comment, epd version or scene description does not. run.json records it (``deck_sha256``); the
  campaign table and the report's kept summaries compare it with the deck their point builds now.
"""

from __future__ import annotations

import hashlib
import re
from collections.abc import Mapping
from pathlib import Path

from .contract import DATA_FILE, DECK_FILE

_COMMENT = re.compile(r"(?:^|\s)#.*$")


def sha256_file(path) -> str:
    """SHA-256 (hex) of a file's bytes."""
    h = hashlib.sha256()
    with Path(path).open("rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def without_comments(text: str) -> str:
    """``text`` without ``#`` comments (whole lines or trailing), trailing blanks and empty lines."""
    lines = (_COMMENT.sub("", line).rstrip() for line in text.splitlines())
    return "\n".join(line for line in lines if line)


def deck_sha256(deck_text: str, files: Mapping[str, str]) -> str:
    """SHA-256 of a deck's text and its files (name -> text), comments dropped (module docstring)."""
    h = hashlib.sha256()
    for name, text in [(DECK_FILE, deck_text), *sorted(files.items())]:
        if name == DATA_FILE:
            text = text.split("\n", 1)[1] if "\n" in text else ""  # the title line: LAMMPS skips it
        body = without_comments(text).encode()
        h.update(f"{name}\0{len(body)}\0".encode())
        h.update(body)
    return h.hexdigest()


def input_keys() -> list[tuple[str, ...]]:
    """The key paths of the scene keys that name a file (fields of kind ``path_or_default``)."""
    from .scene import SCHEMA

    return [(section, key) for section, fields in SCHEMA.items() for key, f in fields.items()
            if f.kind == "path_or_default"]


def input_files(scene: Mapping) -> dict[str, Path]:
    """``{key path: file}`` of the files a scene names (its ``default`` values are epd's own data, part of
    the code, and identified by the deck they build); relative paths are left as given."""
    out = {}
    for path in input_keys():
        cur = scene
        for k in path:
            cur = cur.get(k) if isinstance(cur, Mapping) else None
        if isinstance(cur, str) and cur != "default":
            out[".".join(path)] = Path(cur)
    return out


def input_hashes(scene: Mapping) -> dict[str, dict]:
    """``{key path: {path, sha256}}`` of the files a scene names that exist (a missing one is the scene
    check's to refuse); what run.json records as ``inputs``."""
    return {key: {"path": str(p), "sha256": sha256_file(p)} for key, p in input_files(scene).items() if p.is_file()}


def input_difference(recorded: Mapping | None, scene_now: Mapping) -> str | None:
    """Why the files a run read (run.json ``inputs``) are not what its scene names now, or None: the first key
    whose file is missing or whose SHA-256 differs, or that the run recorded no hash (an older epd)."""
    now = input_hashes(scene_now)
    files = input_files(scene_now)
    recorded = recorded or {}
    for key in sorted(files):
        old = recorded.get(key)
        if not isinstance(old, Mapping) or "sha256" not in old:
            return f"{key} {files[key]}: the run recorded no sha256 of it (made by an older epd)"
        if key not in now:
            return f"{key} {files[key]}: the file is gone (sha256 {old['sha256'][:12]} when the run read it)"
        if now[key]["sha256"] != old["sha256"]:
            return (f"{key} {files[key]}: its content changed since the run read it (sha256 {old['sha256'][:12]}, "
                    f"now {now[key]['sha256'][:12]})")
    return None
