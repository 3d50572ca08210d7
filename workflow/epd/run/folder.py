"""The run folder: who owns it, its lock, its verified restarts, its dump, and the paths LAMMPS is given.

Ownership: a folder belongs to one run. ``epd run SCENE -o DIR`` starts only in a missing or empty
folder (``--overwrite`` removes the previous run's files, named in one line, and nothing else);
``--resume DIR`` continues only the run recorded in ``DIR/run.json``. The whole run holds an exclusive
``flock`` on ``DIR/.epd.lock``: a second run into the folder is refused at once.

Restarts are named ``restart/restart.<step>.<run id>.bin``; their size and sha256 are recorded in
run.json when written, and a resume reads only a restart of its own run whose size and checksum match.

Paths: the deck's text names its files relative to the folder (``in.lammps`` runs as is with
``lmp -in in.lammps`` from the folder). The driver never changes the process' working directory: it
hands LAMMPS the setup with those names (the deck's ``files`` and the dump) resolved to absolute paths
(:func:`resolve_paths`), and absolute log, restart and read_restart paths.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import hashlib
import os
import re
import shutil
from collections.abc import Iterable
from pathlib import Path

from ..contract import LOCK_FILE, RESERVE_FILE, RESTART_DIR, RUN_FILES, RUN_JSON
from ..errors import UserError, short

_RESTART_RE = re.compile(r"^restart\.(\d+)(?:\.([0-9a-f]+))?\.bin$")
_RECORD_TMP_RE = re.compile(r"^\.run\.json\.\d+\.tmp$")  # run.json being written when its writer was killed
RESERVE_BYTES = 256 * 1024  # freed when the disk is full, so run.json can still be written
MIN_FREE_BYTES = 1 << 20  # a chunk does not start with less free space than this (plus its estimate)
_BAD_PATH_CHARS = set("\"'$\n\r\t")


def lammps_path(path: os.PathLike | str) -> str:
    """An absolute path as one LAMMPS argument (double-quoted when it holds a space)."""
    s = str(path)
    return f'"{s}"' if " " in s else s


def resolve_paths(text: str, folder: Path, names: Iterable[str]) -> str:
    """``text`` with every word equal to one of ``names`` replaced by its absolute path in ``folder``."""
    names = sorted({n for n in names if n}, key=len, reverse=True)
    if not names:
        return text
    pattern = re.compile(r"(?<!\S)(" + "|".join(re.escape(n) for n in names) + r")(?!\S)")
    return pattern.sub(lambda m: lammps_path(folder / m.group(1)).replace("\\", "\\\\"), text)


def check_path(folder: Path, option: str) -> None:
    """Refuse folder paths LAMMPS cannot take as one argument (quotes, ``$``, control characters)."""
    bad = sorted(_BAD_PATH_CHARS & set(str(folder)))
    if bad:
        raise UserError(f"{option} {short(str(folder))}: a run folder path must not contain "
                        f"{' '.join(repr(c) for c in bad)} (LAMMPS reads its files by these paths)")


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def restart_files(folder, run_id: str | None = None) -> list[tuple[int, Path]]:
    """The restart files of a run folder as (step, path), sorted by step (only ``run_id``'s when given)."""
    d = Path(folder) / RESTART_DIR
    out = []
    if d.is_dir():
        for p in d.iterdir():
            m = _RESTART_RE.match(p.name)
            if m and (run_id is None or m.group(2) == run_id):
                out.append((int(m.group(1)), p))
    return sorted(out)


def last_restart(folder) -> tuple[int, Path] | None:
    files = restart_files(folder)
    return files[-1] if files else None


def truncate_dump(path, last_step: int) -> int:
    """Drop the frames of a text dump after ``last_step`` (a crashed run's tail). Returns frames kept.

    A frame cut short (a full disk, a killed run) is dropped as well.
    """
    path = Path(path)
    if not path.exists():
        return 0
    kept = 0
    cut = None
    with path.open("rb") as fh:
        offset = 0
        expect_step = False
        frame_start = 0
        for line in fh:
            if expect_step:
                try:
                    step = int(line.split()[0])
                except (ValueError, IndexError):
                    step = last_step + 1
                if step > last_step:
                    cut = frame_start
                    break
                kept += 1
                expect_step = False
            elif line.startswith(b"ITEM: TIMESTEP"):
                frame_start = offset
                expect_step = True
            offset += len(line)
        if cut is None and not expect_step and offset and not _ends_with_newline(fh, offset):
            cut = frame_start  # the last frame ends mid-line
            kept -= 1
    if cut is not None:
        with path.open("r+b") as fh:
            fh.truncate(cut)
    return kept


def _ends_with_newline(fh, size: int) -> bool:
    fh.seek(size - 1)
    return fh.read(1) == b"\n"


def free_bytes(folder: Path) -> int:
    st = os.statvfs(folder)
    return st.f_bavail * st.f_frsize


def is_disk_full(exc: BaseException) -> bool:
    return isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT)


class RunFolder:
    """A run folder on rank 0: lock, ownership checks, the space reserve. Other ranks only read paths."""

    def __init__(self, path, *, option: str = "-o"):
        self.path = Path(path).expanduser().absolute()
        self.option = option
        self._lock_fd: int | None = None

    @property
    def restart_dir(self) -> Path:
        return self.path / RESTART_DIR

    # -- ownership --------------------------------------------------------------------------

    def _refuse(self, why: str) -> UserError:
        return UserError(f"{self.option} {short(str(self.path))}: {why}")

    def create(self) -> None:
        check_path(self.path, self.option)
        if self.path.exists() and not self.path.is_dir():
            raise self._refuse("is a file, not a folder")
        try:
            self.path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise self._refuse(f"cannot create the folder: {exc.strerror}") from None
        if not os.access(self.path, os.W_OK | os.X_OK):
            raise self._refuse("the folder is not writable")

    def lock(self) -> None:
        """Take the run's exclusive lock (held until :meth:`unlock`); refuse when another run holds it."""
        try:
            fd = os.open(self.path / LOCK_FILE, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise self._refuse(f"cannot write in the folder: {exc.strerror}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            raise self._refuse("another run is using this folder right now (its lock is held); "
                               "wait for it or choose another folder") from None
        self._lock_fd = fd

    def unlock(self) -> None:
        if self._lock_fd is not None:
            with contextlib.suppress(OSError):
                fcntl.flock(self._lock_fd, fcntl.LOCK_UN)
                os.close(self._lock_fd)
            self._lock_fd = None

    def entries(self) -> list[Path]:
        return sorted(p for p in self.path.iterdir() if p.name not in (LOCK_FILE, RESERVE_FILE))

    def claim_new(self, overwrite: bool, read_json) -> str | None:
        """Make sure a new run may start here; with ``overwrite`` remove the previous run's files.

        Returns a one-line note of what ``--overwrite`` removed (None when nothing was there).
        """
        entries = self.entries()
        if not entries:
            return None
        old = read_json(self.path / RUN_JSON) if (self.path / RUN_JSON).exists() else {}
        status = old.get("status", "unknown")
        if status == "running":  # we hold the lock, so that run is gone without a word (killed, power cut)
            status = "killed while running"
        what = (f"holds run {old.get('run_id') or '?'} ({status} at step {old.get('steps')})"
                if old else f"is not empty ({len(entries)} entries)")
        if not overwrite:
            if status == "starting":  # its set-up was interrupted: nothing ran, nothing to continue
                scene = old.get("scene_source") or "SCENE"
                raise self._refuse(f"{what}: its set-up was interrupted before step 0 and nothing ran; start it "
                                   f"again with `epd run {scene} -o {self.path} --overwrite`")
            hint = (f"continue it with `epd run --resume {short(str(self.path))}`, or " if old else "")
            raise self._refuse(f"{what}; {hint}pass --overwrite to replace it (or choose another folder)")
        ours = set(RUN_FILES) | set(old.get("files") or ()) | {RUN_JSON + ".tmp"}
        foreign = [p.name for p in entries if p.name not in ours and p.name != RESTART_DIR
                   and not _RECORD_TMP_RE.match(p.name)]
        if foreign or not old:
            raise self._refuse(
                f"--overwrite replaces only a previous run's files, and this folder holds others "
                f"({short(', '.join(foreign or [p.name for p in entries]))}); choose another folder")
        removed = 0
        for p in entries:
            if p.name == RESTART_DIR:
                for _, f in restart_files(self.path):
                    f.unlink()
                    removed += 1
                with contextlib.suppress(OSError):
                    p.rmdir()
            elif p.is_dir():
                shutil.rmtree(p)
                removed += 1
            else:
                p.unlink()
                removed += 1
        return f"--overwrite: removed run {old.get('run_id') or '?'} ({removed} files) from {self.path}"

    # -- the space reserve ------------------------------------------------------------------

    def make_reserve(self) -> None:
        """Keep RESERVE_BYTES allocated so run.json can be written after the disk filled up."""
        p = self.path / RESERVE_FILE
        try:
            if p.exists() and p.stat().st_size >= RESERVE_BYTES:
                return
            with p.open("wb") as fh:
                fh.write(b"\0" * RESERVE_BYTES)
        except OSError:  # no room for it: run without (a partial reserve would only take the last bytes)
            with contextlib.suppress(OSError):
                p.unlink()

    def release_reserve(self) -> None:
        with contextlib.suppress(OSError):
            (self.path / RESERVE_FILE).unlink()

    def drop_reserve(self) -> None:
        self.release_reserve()
