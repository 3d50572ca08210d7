"""The ``epd`` command line. Each subcommand lives in ``epd.commands.<name>``.

A command module defines ``register(subparsers)`` which adds its parser and
sets ``func`` (called with the parsed args; returns an exit code).
Add a command by adding its module name to COMMANDS.

One error path for every command (:func:`main`): whatever a command raises reaches the user as one line
``epd <command>: error: <cause>`` on stderr, never as a traceback (the hidden option ``--debug``, anywhere
on the command line, shows it). Exit codes: 0 done, 1 a failed run or an internal error, 2 bad input
(options, scene, files and folders given), 128 + N a run stopped by signal N (130 SIGINT, 143 SIGTERM).
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys
import threading

from . import __version__
from .errors import InputError, RunInterrupted, SimulationError, UserError, one_line

__all__ = ["COMMANDS", "UserError", "build_parser", "cli_reference_markdown", "error_line", "main"]

COMMANDS = [
    "potential",
    "ph",
    "deck",
    "run",
    "analyze",
    "figure",
    "demo",
    "cache",
    "plan",
]


class _Parser(argparse.ArgumentParser):
    """argparse with its usage errors on one line (exit 2), like every other error of epd."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {one_line(message)} (see `{self.prog} --help`)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="epd", description=__doc__.splitlines()[0])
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


class Terminated(KeyboardInterrupt):
    """SIGTERM outside a run's chunks (deck build, analysis), raised like Ctrl-C's KeyboardInterrupt so that
    it ends the command the same way: one line, exit 143 (the run's driver catches both itself)."""


def _terminate(signum, frame):
    raise Terminated()


def error_line(exc: BaseException) -> tuple[int, str]:
    """(exit code, one-line message) for an exception that ended a command."""
    if isinstance(exc, RunInterrupted):
        return 128 + exc.signum, one_line(str(exc))
    if isinstance(exc, Terminated):
        return 143, "interrupted (SIGTERM)"
    if isinstance(exc, (InputError, UserError)):
        return 2, one_line(str(exc), 600)
    if isinstance(exc, SimulationError):
        return 1, one_line(str(exc), 1200)
    if isinstance(exc, KeyboardInterrupt):
        return 130, "interrupted (SIGINT)"
    if isinstance(exc, UnicodeDecodeError):
        return 2, f"a file given is not UTF-8 text (byte {exc.start}: {exc.reason}); is it a binary file?"
    if isinstance(exc, OSError):
        where = f"{exc.filename}: " if exc.filename else ""
        return 2, one_line(f"{where}{exc.strerror or exc}")
    if isinstance(exc, MemoryError):
        return 1, "out of memory"
    return 1, one_line(f"internal error: {type(exc).__name__}: {exc} (`epd --debug ...` shows the traceback)")


def _prints() -> bool:
    """Only the first task of a launch prints (every rank of an MPI run goes through main)."""
    from .run.mpi import detect_launch

    return detect_launch().rank == 0


def cli_reference_markdown(width: int = 100) -> str:
    """docs/reference/cli.md: the ``--help`` of every command and subcommand, from the parsers themselves.

    ``width`` fixes argparse's line width (it otherwise follows the terminal), so the page is the same everywhere.
    """
    import os

    def walk(parser: argparse.ArgumentParser, level: int) -> list[str]:
        out = [f"{'#' * level} `{parser.prog}`", "", "```text", parser.format_help().rstrip(), "```", ""]
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for sub in dict.fromkeys(action.choices.values()):  # aliases name one parser more than once
                    out += walk(sub, min(level + 1, 3))
        return out

    columns = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = str(width + 2)
    try:
        lines = ["# Command-line reference", "",
                 "Generated from the argparse parsers by `epd.cli.cli_reference_markdown()` "
                 "(tests/test_docs.py keeps this page in sync: regenerate with `.venv/bin/python -c "
                 "'from epd.cli import cli_reference_markdown as f; print(f(), end=\"\")' > docs/reference/cli.md`).",
                 "Every command prints one line naming the field, the value and the allowed range on bad input "
                 "(exit 2), one line naming the scene, the step and the likely cause on a failed run (exit 1), "
                 "and never a traceback (`epd --debug ...` shows it).", ""]
        lines += walk(build_parser(), 2)
    finally:
        if columns is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = columns
    return "\n".join(lines).rstrip() + "\n"


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    argv = [a for a in argv if a != "--debug"]
    parser = build_parser()
    args = parser.parse_args(argv)
    main_thread = threading.current_thread() is threading.main_thread()  # (a test may call main in a thread)
    old = signal.signal(signal.SIGTERM, _terminate) if main_thread else None
    try:
        return int(args.func(args) or 0)
    except SystemExit:
        raise
    except BaseException as exc:
        if debug:
            raise
        code, line = error_line(exc)
        if _prints():
            label = "" if isinstance(exc, RunInterrupted) else "error: "
            print(f"epd {args.command}: {label}{line}", file=sys.stderr)
        return code
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, old)


if __name__ == "__main__":
    sys.exit(main())
