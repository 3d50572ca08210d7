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

from .base import Effect
from .brownian import Brownian
from .contact import Contact
from .double_layer import DoubleLayer
from .drag import Drag
from .drift import Drift
from .electrode import Electrode
from .electrolysis import Electrolysis
from .gravity import Gravity
from .van_der_waals import VanDerWaals

REGISTRY: dict[str, type[Effect]] = {
    cls.name: cls
    for cls in (VanDerWaals, DoubleLayer, Contact, Drag, Brownian, Drift, Electrolysis, Gravity, Electrode)
}

__all__ = ["REGISTRY", "Effect"] + [cls.__name__ for cls in REGISTRY.values()]


def make_effect(name: str, params: dict | None = None) -> Effect:
    return REGISTRY[name](params)
