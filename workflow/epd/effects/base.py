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

from dataclasses import dataclass
from typing import ClassVar

from ..errors import InputError
from ..fields import Field


@dataclass(frozen=True)
class Loads:
    """What the deck knows before the limits: the push on a particle (N, the sum of ``max_load_N``), the largest
    pair and wall attractions (N), whether the primary minimum at a pair / at the wall is reachable, and the felt
    landscapes (``epd.pair_potential.FeltLandscape``) of every pair of atom types and, with electrode DLVO, of every
    type at the cathode (empty without DLVO tables)."""

    push_N: float
    pair_attraction_N: float
    pair_reachable: bool
    wall_attraction_N: float
    wall_reachable: bool
    landscapes: tuple = ()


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

    @classmethod
    def check_with(cls, effects: dict[str, dict]) -> None:
        """Refuse parameters of other effects that this one would silently override (InputError).

        ``effects``: effect name -> validated parameters, for every effect of the scene.
        """

    def to_lammps(self, ctx) -> str:
        """The effect's deck section. Default: its formula only (an effect with pair terms is in the tables)."""
        return self.section("pair terms (summed into the pair tables)", [])

    def pair_styles(self, ctx) -> list[str]:
        """Pair styles besides the tables, with their pair_style arguments (pair_style hybrid/overlay sums
        them), e.g. ``["granular"]``. Default: none."""
        return []

    # --- what an effect tells the deck (every hook optional; the deck sums or collects them) ---------------
    #: the effect's pair style needs ghost velocities (comm_modify vel yes)
    needs_ghost_velocities: ClassVar[bool] = False
    #: thermal noise in the integrator (fix brownian rng gaussian)
    thermal_noise: ClassVar[bool] = False
    #: the effect provides the cathode boundary at y = 0 (the deck then closes only the top)
    closes_cathode: ClassVar[bool] = False
    #: extra per-atom dump columns
    dump_columns: ClassVar[tuple[str, ...]] = ()
    #: the effect changes atom types during the run (state bins): type-dependent groups must be dynamic
    retypes_particles: ClassVar[bool] = False

    def cathode_profile(self) -> str | None:
        """The concentration profile of the cathode model the effect drives, or None."""
        return None

    def ph_range(self, conditions, duration_s: float, height_m: float) -> tuple[float, float] | None:
        """The pH range the effect makes the suspension reach (state bins), or None (the bulk pH only)."""
        return None

    def field_V_m(self, bulk_field_V_m: float) -> float | None:
        """The reference field the effect imposes (V/m), or None."""
        return None

    def max_field_V_m(self, model) -> float | None:
        """The largest local field the effect produces during the run (V/m), or None."""
        return None

    def max_load_N(self, model) -> float:
        """The largest compressive push on one particle from this effect (N): sets the contact load."""
        return 0.0

    def dt_limits(self, model, loads) -> dict[str, float]:
        """Time-step limits (s) by name; ``loads``: the deck's :class:`Loads`. May add ``model.dt_notes``."""
        return {}

    def header_lines(self, model) -> list[str]:
        """Lines for the deck header (what a reader must know, e.g. a softened contact)."""
        return []

    def initial_charge(self, model, size_class) -> float | None:
        """LAMMPS charge of a particle of ``size_class`` in the bulk state, or None."""
        return None

    def wall_state(self, model):
        """The cathode as a sphere-plate partner (:class:`epd.pair_potential.WallState`) when the effect asks for
        wall tables of the pair terms, else None."""
        return None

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
