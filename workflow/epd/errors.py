"""Errors users see. Each names the field, the value and what is allowed."""

from __future__ import annotations


class InputError(ValueError):
    """Bad user input (scene key, CLI option, function argument).

    The message has the form ``<field>: <value> is not allowed; <allowed>``.
    """

    def __init__(self, field: str, value, allowed: str):
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field}: {value!r} is not allowed; {allowed}")


class SimulationError(RuntimeError):
    """A run that failed: names the scene, the step and the likely cause."""
