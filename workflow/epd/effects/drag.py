"""Stokes drag."""

from __future__ import annotations

from ..physics import contact
from .base import Effect


class Drag(Effect):
    """Stokes drag gamma = 6 pi eta a (kg/s) per size class, F = -gamma v.

    brownian integrator: gamma is the ``gamma_t`` of ``fix brownian`` (fixes section). dem: ``fix viscous``
    per size class, or, with effect brownian, the damping of ``fix langevin`` (damp = m/gamma).
    LAMMPS drag unit: picogram/us = 1e-9 kg/s.
    """

    name = "drag"
    order = 40

    def to_lammps(self, ctx) -> str:
        m = ctx.model
        noise = any(e.thermal_noise for e in m.effects)
        lines = []
        for c in m.classes:
            g = ctx.var(f"gamma_s{c.index}", ctx.lmp.drag_to_lammps(c.gamma), f"6 pi eta a, size class {c.index} "
                        "(pg/us)")
            if not m.overdamped and not noise:
                lines.append(f"fix drag_s{c.index} {c.group} viscous {g}")
        if m.overdamped:
            lines.append("# applied by fix integrate_s* (fix brownian gamma_t) in the fixes section")
        elif noise:
            lines.append("# applied with the thermal noise by fix noise_s* (fix langevin)")
        return self.section("Stokes drag", lines)

    def dt_limits(self, model, loads) -> dict[str, float]:
        if model.overdamped:
            return {}
        # half the explicit drag's edge 2m/gamma (physics.contact.inertial_dt_limit with no stiffness)
        return {"inertial drag m/gamma": min(float(contact.inertial_dt_limit(c.mass, 0.0, c.gamma)) for c in model.classes)}
