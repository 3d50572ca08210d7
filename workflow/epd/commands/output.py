"""Checks of the files and folders a command writes, before any work: one line naming the option and the cause."""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import UserError, short


def check_output_file(option: str, path, extensions=(".png", ".pdf")) -> Path:
    """``path`` may be written: a known extension, an existing writable parent folder, not a folder itself.

    Missing parent folders are not created (a typo in a path must not grow a folder tree silently).
    """
    p = Path(path).expanduser()
    where = short(str(path))
    if extensions and p.suffix.lower() not in extensions:
        raise UserError(f"{option} {where}: unknown file type {short(p.suffix or '(none)')}; "
                        f"allowed: {', '.join(extensions)}")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise UserError(f"{option} {where}: the folder {short(str(parent))} does not exist (create it first)")
    if p.is_dir():
        raise UserError(f"{option} {where}: is a folder, not a file")
    if not os.access(parent, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise UserError(f"{option} {where}: not writable")
    return p
