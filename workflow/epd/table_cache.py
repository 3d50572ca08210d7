"""The disk cache of tables: entries by content, each verified by its checksum when read (docs/integrity.md).

Where: ``$EPD_CACHE_DIR/tables`` (default ``~/.cache/epd/tables``; ``EPD_CACHE_DIR=off`` disables it), at most
``EPD_CACHE_MAX_MB`` (default 1000 MB, least recently used evicted on write). What: a key is a SHA-256 of
everything that determines an entry (:func:`cache_key`: the epd version and source, and what the caller
passes: epd.tables' N search results and tables); an entry is a JSON value or a set of numpy arrays.

An entry file is ``epd-cache-entry 1 sha256=<64 hex>\\n`` followed by its payload (JSON text or an ``.npz``),
the checksum being the SHA-256 of the payload. A read checks it: an entry whose checksum does not match, that
cannot be parsed or that lacks the header (a changed digit, a flipped byte, a truncated file) is a miss: it is
removed, the caller rebuilds it, and one warning line names the entry. It is never used.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import io
import json
import math
import os
import re
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from .errors import InputError

#: environment variable naming the epd cache folder (tables go to <it>/tables); "off" disables the cache
CACHE_ENV = "EPD_CACHE_DIR"
#: environment variable capping the cache's size (MB, default CACHE_MAX_MB_DEFAULT; least recently used evicted)
CACHE_MAX_ENV = "EPD_CACHE_MAX_MB"
CACHE_MAX_MB_DEFAULT = 1000.0
_ENTRY = re.compile(r"[0-9a-f]{64}\.(npz|json)")
_STALE_TMP_S = 3600.0  # a temporary file this old is a writer's leftover (killed mid-write), not one in progress
MAGIC = b"epd-cache-entry 1 sha256="
_HEADER_BYTES = len(MAGIC) + 64 + 1


@functools.lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """SHA-256 of the epd version and of every module of the package: a cached table is never served to other code."""
    from . import __version__

    h = hashlib.sha256(__version__.encode())
    root = Path(__file__).resolve().parent
    for p in sorted(root.rglob("*.py")):
        h.update(str(p.relative_to(root)).encode())
        h.update(p.read_bytes())
    return h.hexdigest()


def cache_key(obj) -> str:
    """The key of an entry: SHA-256 of the code fingerprint and ``obj`` (JSON; floats round-trip exactly)."""
    text = json.dumps([code_fingerprint(), obj], sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()


def cache_max_bytes() -> int:
    """The size cap from ``EPD_CACHE_MAX_MB`` (a number >= 0; 0 keeps nothing), in bytes."""
    env = os.environ.get(CACHE_MAX_ENV)
    if env is None or not env.strip():
        return int(CACHE_MAX_MB_DEFAULT * 2**20)
    try:
        mb = float(env)
    except ValueError:
        mb = math.nan
    if not (math.isfinite(mb) and mb >= 0):
        raise InputError(CACHE_MAX_ENV, env, "a size in MB >= 0 (e.g. 1000)")
    return int(mb * 2**20)


def table_cache_folder() -> Path | None:
    """``$EPD_CACHE_DIR/tables`` or ``~/.cache/epd/tables``; None when EPD_CACHE_DIR=off.

    Refuses (InputError) an EPD_CACHE_DIR that names a file (or whose ``tables`` is a file): caching would
    otherwise be silently off."""
    env = os.environ.get(CACHE_ENV)
    if env is not None and env.strip().lower() in ("", "off", "none", "0"):
        return None
    root = Path(env).expanduser() if env else Path.home() / ".cache" / "epd"
    for p in (root, root / "tables"):
        if p.exists() and not p.is_dir():
            raise InputError(CACHE_ENV, env if env else str(root),
                             f"a folder for the table cache, or 'off' ({p} is a file)")
    return root / "tables"


def default_table_cache() -> TableCache | None:
    """The user's table cache (``table_cache_folder``, capped by ``EPD_CACHE_MAX_MB``); None when it is off."""
    folder = table_cache_folder()
    return None if folder is None else TableCache(folder, max_bytes=cache_max_bytes())


def _is_entry_file(path: Path) -> bool:
    """A file epd wrote as an entry: its name and its header say so."""
    try:
        with path.open("rb") as fh:
            return fh.read(len(MAGIC)) == MAGIC
    except OSError:
        return False


class TableCache:
    """Entries by content (a key, see :func:`cache_key`) in one folder, each verified by its checksum on read.

    Safe under concurrent writers: an entry is written to a temporary file in the folder and renamed into
    place, so a reader sees a whole entry or none. A damaged entry is a miss (removed, counted in ``damaged``,
    one warning line); a folder that cannot be written only costs the caching (counted in ``write_errors``).

    Size: at most ``max_bytes`` (None: unbounded). A hit touches the entry's mtime, so mtime orders entries by
    last use; a write that takes the folder over the cap evicts the least recently used entries (never the one
    just written) down to 90 % of it, and writers' temporary files older than an hour. :meth:`clear` deletes
    exactly the entries (files named like one that start with the entry header), whatever folder EPD_CACHE_DIR
    names.
    """

    def __init__(self, folder, max_bytes: int | None = None):
        self.folder = Path(folder)
        self.max_bytes = max_bytes
        self.hits = 0
        self.misses = 0
        self.damaged = 0
        self.write_errors = 0
        self.evicted = 0
        self._size: int | None = None  # bytes in the folder: scanned at the first write, then counted

    def entries(self) -> list[tuple[Path, int, float]]:
        """(path, bytes, mtime) of every file named like an entry, least recently used first."""
        out = []
        with contextlib.suppress(OSError):
            for sub in os.scandir(self.folder):
                if not (sub.is_dir(follow_symlinks=False) and len(sub.name) == 2):
                    continue
                with contextlib.suppress(OSError):
                    for e in os.scandir(sub.path):
                        if _ENTRY.fullmatch(e.name) and e.is_file(follow_symlinks=False):
                            with contextlib.suppress(OSError):
                                st = e.stat(follow_symlinks=False)
                                out.append((Path(e.path), st.st_size, st.st_mtime))
        return sorted(out, key=lambda t: t[2])

    def clear(self) -> tuple[int, int, list[tuple[Path, str]]]:
        """Delete every entry (and the emptied subfolders), nothing else: (files, bytes, [(entry, why not)])
        with the entries that could not be deleted (a read-only cache)."""
        n = size = 0
        failed: list[tuple[Path, str]] = []
        for path, nbytes, _ in self.entries():
            if not _is_entry_file(path):
                continue  # named like an entry, but not one epd wrote
            try:
                path.unlink()
            except OSError as exc:
                failed.append((path, exc.strerror or str(exc)))
                continue
            n, size = n + 1, size + nbytes
        with contextlib.suppress(OSError):
            for sub in os.scandir(self.folder):
                if sub.is_dir(follow_symlinks=False) and len(sub.name) == 2:
                    with contextlib.suppress(OSError):
                        os.rmdir(sub.path)  # only if empty
        self._size = None
        return n, size, failed

    def _remove_stale_tmp(self, age_s: float) -> None:
        now = time.time()
        for tmp in self.folder.glob("??/.tmp-*"):
            with contextlib.suppress(OSError):
                if now - tmp.stat().st_mtime >= age_s:
                    tmp.unlink()

    def _touch(self, path: Path) -> None:
        with contextlib.suppress(OSError):
            os.utime(path)

    def _enforce_cap(self, written: Path, nbytes: int) -> None:
        if self.max_bytes is None:
            return
        if self._size is None:
            self._size = sum(b for _, b, _ in self.entries())
        else:
            self._size += nbytes
        if self._size <= self.max_bytes:
            return
        entries = self.entries()  # rescan: other processes write here too
        total = sum(b for _, b, _ in entries)
        goal = int(0.9 * self.max_bytes)
        for path, b, _ in entries:
            if total <= goal:
                break
            if path == written:
                continue
            with contextlib.suppress(OSError):
                path.unlink()
                self.evicted += 1
            total -= b
        self._remove_stale_tmp(_STALE_TMP_S)
        self._size = total

    def _path(self, key: str, ext: str) -> Path:
        return self.folder / key[:2] / f"{key}.{ext}"

    def _write(self, path: Path, payload: bytes) -> None:
        data = MAGIC + hashlib.sha256(payload).hexdigest().encode() + b"\n" + payload
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=path.suffix)
            try:
                with os.fdopen(fd, "wb") as fh:
                    fh.write(data)
                os.replace(tmp, path)
            except BaseException:
                Path(tmp).unlink(missing_ok=True)
                raise
        except OSError:
            self.write_errors += 1
            return
        self._enforce_cap(path, len(data))

    def _read(self, path: Path) -> bytes | None:
        """The verified payload of an entry; None for a miss (absent, or damaged: removed and named)."""
        try:
            data = path.read_bytes()
        except FileNotFoundError:
            self.misses += 1
            return None
        except OSError as exc:
            return self._damaged(path, f"unreadable: {exc.strerror or exc}")
        head, payload = data[:_HEADER_BYTES], data[_HEADER_BYTES:]
        if not (head.startswith(MAGIC) and head.endswith(b"\n")):
            return self._damaged(path, "no entry header")
        if hashlib.sha256(payload).hexdigest().encode() != head[len(MAGIC):-1]:
            return self._damaged(path, "its checksum does not match its content")
        return payload

    def _damaged(self, path: Path, why: str) -> None:
        self.misses += 1
        self.damaged += 1
        with contextlib.suppress(OSError):
            path.unlink()
        print(f"epd: warning: table cache entry {path} is damaged ({why}); not used, rebuilt", file=sys.stderr)
        return None

    def get_json(self, key: str):
        """The JSON value stored under ``key``, or None (a miss)."""
        path = self._path(key, "json")
        payload = self._read(path)
        if payload is None:
            return None
        try:
            out = json.loads(payload)
        except ValueError:
            return self._damaged(path, "not JSON")
        self.hits += 1
        self._touch(path)
        return out

    def put_json(self, key: str, obj) -> None:
        self._write(self._path(key, "json"), json.dumps(obj).encode())

    def get_arrays(self, key: str) -> dict[str, np.ndarray] | None:
        """The arrays stored under ``key`` (name -> array), or None (a miss)."""
        path = self._path(key, "npz")
        payload = self._read(path)
        if payload is None:
            return None
        try:
            with np.load(io.BytesIO(payload), allow_pickle=False) as z:
                out = {k: np.array(z[k]) for k in z.files}
        except Exception as exc:  # a verified payload that numpy cannot read: never an internal error
            return self._damaged(path, f"not an npz: {type(exc).__name__}")
        self.hits += 1
        self._touch(path)
        return out

    def put_arrays(self, key: str, arrays: dict[str, np.ndarray]) -> None:
        buf = io.BytesIO()
        np.savez(buf, **arrays)  # type: ignore[arg-type]  # numpy stubs type **kwds as allow_pickle
        self._write(self._path(key, "npz"), buf.getvalue())
