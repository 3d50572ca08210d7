"""Errors users see. Each names the field, the value and what is allowed; the CLI prints them as one line.

Exit codes of ``epd`` (epd.cli): :class:`InputError` and :class:`UserError` are bad input (2), a
:class:`SimulationError` is a failed run (1), :class:`RunInterrupted` is 128 + the signal number
(130 for SIGINT, 143 for SIGTERM).
"""

from __future__ import annotations

MAX_VALUE_CHARS = 80  # a value is quoted with at most this many characters in a message


def short(value, limit: int = MAX_VALUE_CHARS) -> str:
    """``repr(value)`` cut to ``limit`` characters (a 30 MB value must not make a 30 MB error line)."""
    try:
        text = repr(value) if not isinstance(value, str) else repr(value[: limit + 1])
    except Exception:
        text = f"<{type(value).__name__}>"
    text = " ".join(text.split())
    if len(text) > limit:
        size = f"{len(value)} chars" if isinstance(value, str) else type(value).__name__
        text = f"{text[: limit - 3]}... ({size})"
    return text


def one_line(text: str, limit: int = 400) -> str:
    """``text`` on one line, at most ``limit`` characters."""
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


class InputError(ValueError):
    """Bad user input (scene key, CLI option, function argument).

    The message has the form ``<field>: <value> is not allowed; <allowed>``.
    """

    def __init__(self, field: str, value, allowed: str):
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field}: {short(value)} is not allowed; {allowed}")


class UserError(Exception):
    """An error caused by user input with a free-form one-line message (exit code 2)."""


class SimulationError(RuntimeError):
    """A run that failed: names the scene, the step and the likely cause."""


class RunInterrupted(RuntimeError):
    """A run stopped by SIGINT/SIGTERM at a chunk boundary, its restart and last dump frame written."""

    def __init__(self, message: str, signum: int, step: int):
        self.signum = signum
        self.step = step
        super().__init__(message)
