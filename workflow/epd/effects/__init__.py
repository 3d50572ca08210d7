"""Effects: the composable physics of a scene, one module each (see :mod:`epd.effects.base`).

REGISTRY maps the names a scene lists under ``effects`` to their classes, in the order their
sections appear in a deck.

=============== ==========================================================================
name            LAMMPS
=============== ==========================================================================
van_der_waals   pair_style table (vdW, Eq. 5; with double_layer in the same tables)
double_layer    pair_style table (EDL, Eqs. 6-8), one table per pair of (state bin, size class)
contact         pair_style granular hertz/material + mindlin friction; fix wall/gran at the cathode
drag            fix brownian gamma_t (brownian) / fix viscous (dem)
brownian        fix brownian rng gaussian (brownian) / fix langevin (dem)
drift           fix efield with the electrophoretic charge q = gamma mu E/(qe2f E_ref)
electrolysis    fix property/atom d_pH d_zeta_V d_kappa_per_m + fix external pf/callback (Python)
gravity         fix addforce (weight minus buoyancy)
electrode       fix wall/reflect ylo (+ fix wall/table per atom type, dynamic groups, when dlvo: true)
=============== ==========================================================================
"""

from __future__ import annotations

import copy
import importlib
import pkgutil

from .base import Effect


def _discover() -> dict[str, type[Effect]]:
    """Every Effect subclass defined in a module of this package, by ``order`` (the order of deck sections).

    A new effect is one new module here: nothing else registers it.
    """
    for mod in pkgutil.iter_modules(__path__):
        if mod.name != "base":
            importlib.import_module(f"{__name__}.{mod.name}")
    classes: list[type[Effect]] = []
    stack = list(Effect.__subclasses__())
    while stack:
        cls = stack.pop()
        stack += cls.__subclasses__()
        if cls.name:
            classes.append(cls)
    classes.sort(key=lambda c: (c.order, c.name))
    names = [c.name for c in classes]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise RuntimeError(f"effect names defined twice: {sorted(dup)}")
    return {c.name: c for c in classes}


REGISTRY: dict[str, type[Effect]] = _discover()

__all__ = ["REGISTRY", "Effect", "make_effect"]


def make_effect(name: str, params: dict | None = None) -> Effect:
    """An effect object by its scene name; ``params`` completed with the declared defaults."""
    cls = REGISTRY[name]
    full = {k: copy.deepcopy(f.default) for k, f in cls.parameters.items()}
    full.update(params or {})
    return cls(full)
