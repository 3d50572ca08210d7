"""The Effect base class: one physical ingredient of a scene, rendered as one deck section.

Modelled on HOOMD-blue's forces (hoomd/md/pair/pair.py): a docstring with the formula and units,
typed parameters declared as :class:`epd.scene.Field` (checked when the scene is loaded, never
when LAMMPS runs), and explicit requirements on other effects. An effect contributes

- ``to_lammps(ctx)``: one commented deck section (str) with its commands and nothing else;
- optionally commands that initialise per-atom state (``ctx.add_initial``) or declare per-atom
  properties (``ctx.add_property``) in the particles section;
- optionally ``callback(ctx)``: a handler ``handler(cb: CallbackContext) -> None`` that the run driver
  calls every ``numerics.callback_interval`` steps through ``fix epd_callback external``.

``ctx`` is the :class:`epd.deck.DeckContext` of the deck being built.
"""

from __future__ import annotations

from typing import ClassVar

from ..errors import InputError
from ..scene import Field


class Effect:
    """Base class. Subclasses set ``name``, ``parameters``, ``requires``/``requires_any``."""

    name: ClassVar[str] = ""
    #: position of the effect's section in a deck (registry order)
    order: ClassVar[int] = 100
    #: effects that cannot be in the same scene (alternatives, e.g. two models of one force)
    excludes: ClassVar[tuple[str, ...]] = ()
    #: typed parameters (scene: ``effects: [{name: {parameter: value}}]``)
    parameters: ClassVar[dict[str, Field]] = {}
    #: other effects this one needs in every integrator
    requires: ClassVar[tuple[str, ...]] = ()
    #: at least one of these must be present
    requires_any: ClassVar[tuple[str, ...]] = ()
    #: per integrator, extra requirements: {"dem": ("drag",)}
    requires_with: ClassVar[dict[str, tuple[str, ...]]] = {}
    #: why the requirement exists (appended to the error)
    requires_why: ClassVar[str] = ""

    def __init__(self, params: dict | None = None):
        self.params = dict(params or {})

    @classmethod
    def check_requirements(cls, names: list[str], integrator: str) -> None:
        need = list(cls.requires) + list(cls.requires_with.get(integrator, ()))
        for other in need:
            if other not in names:
                raise InputError(
                    "effects", names,
                    f"effect '{cls.name}' needs effect '{other}' (integrator {integrator})"
                    + (f": {cls.requires_why}" if cls.requires_why else ""),
                )
        for other in cls.excludes:
            if other in names:
                raise InputError("effects", names, f"effect '{cls.name}' and effect '{other}' are alternatives: "
                                 "choose one")
        if cls.requires_any and not any(o in names for o in cls.requires_any):
            raise InputError("effects", names, f"effect '{cls.name}' needs one of {', '.join(cls.requires_any)}"
                             + (f": {cls.requires_why}" if cls.requires_why else ""))

    def to_lammps(self, ctx) -> str:  # pragma: no cover - abstract
        raise NotImplementedError

    def pair_terms(self, s1, s2, medium) -> tuple:
        """Pair interaction terms (:class:`epd.pair_potential.Term`) between particle states s1 and s2.

        The deck tabulates the sum of every effect's terms, the analysis judges bonds with the same sum
        (epd.pair_potential). Default: none.
        """
        return ()

    def wall_terms(self, s, wall, medium) -> tuple:
        """Sphere-plate terms between a particle state and the cathode (:class:`epd.pair_potential.WallState`)."""
        return ()

    def callback(self, ctx):
        """Handler for the run-time callback, or None (the default: no Python in the time loop)."""
        return None

    def section(self, title: str, lines: list[str], doc: str | None = None) -> str:
        """A commented deck section: banner, the first docstring paragraph, then ``lines``."""
        doc = doc if doc is not None else (self.__doc__ or "").strip().split("\n\n")[0]
        out = ["", "#" + "-" * 78, f"# effect: {self.name} -- {title}"]
        out += ["# " + line.strip() for line in doc.splitlines() if line.strip()]
        out += ["#" + "-" * 78]
        return "\n".join(out + lines)

    def __repr__(self):
        return f"{type(self).__name__}({self.params!r})"
