"""Gravity with buoyancy."""

from __future__ import annotations

from ..fields import F
from ..physics.gravity import net_weight_N
from .base import Effect


class Gravity(Effect):
    """Gravity minus buoyancy: F = (rho_p - rho_f) (4/3) pi a^3 g (N), along -y (toward the cathode) or +y.

    ``fix addforce`` per size class (a constant force, so buoyancy is exact and the mass is not used).
    """

    name = "gravity"
    order = 80
    parameters = {
        "g_m_s2": F("float", 9.81, "gravitational acceleration", "m/s^2", 0, 1000),
        "direction": F("choice", "-y", "direction of gravity", choices=("-y", "+y")),
    }

    def to_lammps(self, ctx) -> str:
        sign = -1.0 if self.params["direction"] == "-y" else 1.0
        lines = []
        for c in ctx.model.classes:
            f = sign * self._weight_N(ctx.model, c.radius_m)
            fv = ctx.var(f"gravity_F_s{c.index}", ctx.lmp.force_to_lammps(f), "net weight, 1e-9 N")
            lines.append(f"fix gravity_s{c.index} {c.group} addforce 0.0 {fv} 0.0")
        return self.section("gravity and buoyancy", lines)

    def _weight_N(self, model, radius_m) -> float:
        d = model.data
        return float(net_weight_N(radius_m, d["particles"]["density_kg_m3"], d["suspension"]["fluid_density_kg_m3"],
                                  self.params["g_m_s2"]))

    def max_load_N(self, model) -> float:
        return max(abs(self._weight_N(model, c.radius_m)) for c in model.classes)
