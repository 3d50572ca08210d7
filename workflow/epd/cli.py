"""The ``epd`` command line. Each subcommand lives in ``epd.commands.<name>``.

A command module defines ``register(subparsers)`` which adds its parser and
sets ``func`` (called with the parsed args; returns an exit code).
Add a command by adding its module name to COMMANDS.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from . import __version__
from .errors import InputError

COMMANDS = [
    "potential",
    "ph",
    "deck",
    "run",
    "analyze",
    "figure",
    "demo",
]


class UserError(Exception):  # noqa: N818
    """An error caused by user input: printed as one line, exit code 2, no traceback."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="epd", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"epd {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        try:
            mod = importlib.import_module(f"epd.commands.{name}")
        except ModuleNotFoundError as exc:  # a command whose module is not written yet
            if exc.name == f"epd.commands.{name}":
                continue
            raise
        mod.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (UserError, InputError) as exc:
        print(f"epd {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
