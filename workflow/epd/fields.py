"""Typed scene keys: the :class:`Field` declarations that scenes and effects share.

Its own module so that effects can declare their parameters without importing the scene loader (which imports
the effects): no import circle.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

from .errors import InputError

NAME_RE = re.compile(r"^[A-Za-z0-9_-]{1,64}$")
TEXT_RE = re.compile(r"^[A-Za-z0-9 _.,;:()+/=%-]{0,200}$")


@dataclass(frozen=True)
class Field:
    """One scene key: its kind, default, allowed range and documentation.

    kind: "int" | "float" | "bool" | "name" | "text" | "choice" | "float_or_auto" | "path_or_default"
    | "vector" (list of floats of length in ``length``).
    """

    kind: str
    default: Any
    doc: str
    unit: str = ""
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    choices: tuple = ()
    length: tuple = ()
    nullable: bool = False

    def allowed(self) -> str:
        if self.kind in ("choice",):
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind == "bool":
            return "true or false"
        if self.kind == "name":
            return "a name of 1-64 characters from [A-Za-z0-9_-]"
        if self.kind == "text":
            return "one line of at most 200 characters from [A-Za-z0-9 _.,;:()+/=%-]"
        if self.kind == "path_or_default":
            return "'default' or a path to a CSV file with columns pH,zeta_mV"
        rng = self._range()
        if self.kind == "vector":
            n = " or ".join(str(k) for k in self.length)
            return f"a list of {n} numbers, each {rng}"
        base = {"int": "an integer", "float": "a number", "float_or_auto": "'auto' or a number"}[self.kind]
        return f"{base} {rng}".strip() + (" or null" if self.nullable else "")

    def _range(self) -> str:
        u = f" {self.unit}" if self.unit else ""
        if self.lo is not None and self.hi is not None:
            op = "<" if self.lo_open else "<="
            return f"in {self.lo:g} {op} x <= {self.hi:g}{u}"
        if self.lo is not None:
            return f"{'>' if self.lo_open else '>='} {self.lo:g}{u}"
        if self.hi is not None:
            return f"<= {self.hi:g}{u}"
        return ""

    def check(self, path: str, value):
        """Return the validated value (ints as int, floats as float) or raise InputError."""
        if value is None and self.nullable:
            return None
        k = self.kind
        if k == "bool":
            if not isinstance(value, bool):
                raise InputError(path, value, self.allowed())
            return value
        if k == "choice":
            if not isinstance(value, str) or value not in self.choices:
                raise InputError(path, value, self.allowed())
            return value
        if k == "name":
            if not isinstance(value, str) or not NAME_RE.match(value):
                raise InputError(path, value, self.allowed())
            return value
        if k == "text":
            if not isinstance(value, str) or not TEXT_RE.match(value):
                raise InputError(path, value, self.allowed())
            return value
        if k == "path_or_default":
            if not isinstance(value, str) or not value or "\n" in value:
                raise InputError(path, value, self.allowed())
            return value
        if k == "float_or_auto" and value == "auto":
            return "auto"
        if k == "vector":
            if not isinstance(value, list) or len(value) not in self.length:
                raise InputError(path, value, self.allowed())
            return [self._number(f"{path}[{i}]", v, float) for i, v in enumerate(value)]
        if k == "int":
            return self._number(path, value, int)
        return self._number(path, value, float)

    def _number(self, path, value, typ):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise InputError(path, value, self.allowed())
        if typ is int:
            if isinstance(value, float):
                if not value.is_integer():
                    raise InputError(path, value, self.allowed())
            v: float = int(value)
        else:
            v = float(value)
            if not math.isfinite(v):
                raise InputError(path, value, self.allowed())
        if self.lo is not None and (v < self.lo or (self.lo_open and v == self.lo)):
            raise InputError(path, value, self.allowed())
        if self.hi is not None and v > self.hi:
            raise InputError(path, value, self.allowed())
        return v


def F(kind, default, doc, unit="", lo=None, hi=None, **kw) -> Field:
    return Field(kind, default, doc, unit, lo, hi, **kw)
