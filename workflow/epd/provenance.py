"""Where results come from: the git commit of a source tree and whether it differs from that commit."""

from __future__ import annotations

import subprocess
from pathlib import Path


def git_state(repo: str | Path, exclude: tuple[str, ...] = ()) -> dict:
    """``{"commit": HEAD or None, "dirty": bool or None}`` of the git tree at ``repo``.

    ``dirty`` counts tracked files only, not the paths in ``exclude`` (relative to ``repo``: a regenerated
    report modifies its committed page and data, and that alone is not a dirty source tree). Both are None
    outside git or without a git executable.
    """

    def git(*args):
        try:
            res = subprocess.run(["git", "-C", str(repo), *args], capture_output=True, text=True, timeout=20)
        except (OSError, subprocess.SubprocessError):
            return None
        return res.stdout.strip() if res.returncode == 0 else None

    commit = git("rev-parse", "HEAD")
    if commit is None:
        return {"commit": None, "dirty": None}
    # ":/" is the whole work tree, also when ``repo`` is a folder inside it
    status = git("status", "--porcelain", "--untracked-files=no", "--", ":/", *[f":(exclude){p}" for p in exclude])
    return {"commit": commit, "dirty": None if status is None else bool(status)}
