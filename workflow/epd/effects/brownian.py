"""Thermal (Brownian) noise."""

from __future__ import annotations

from .base import Effect

WELL_RESOLUTION = 0.1  # sqrt(2 D dt) <= this / kappa_max: the noise step resolves the DLVO well


class Brownian(Effect):
    """Thermal noise consistent with the Stokes drag: <dx^2> = 2 D dt per dimension, D = kT/gamma (m^2/s).

    brownian integrator: ``fix brownian ... rng gaussian`` (without this effect: ``rng none``,
    deterministic). dem: ``fix langevin T T m/gamma seed`` per size class (drag + noise).
    """

    name = "brownian"
    order = 50
    requires = ("drag",)
    requires_why = "the noise amplitude follows from the drag (fluctuation-dissipation)"
    thermal_noise = True

    def to_lammps(self, ctx) -> str:
        m = ctx.model
        T = ctx.var("temperature", m.data["suspension"]["temperature_K"], "K")
        lines = []
        if m.overdamped:
            lines.append("# noise on: fix integrate_s* use rng gaussian (fixes section)")
        else:
            for c in m.classes:
                damp = ctx.var(f"langevin_damp_s{c.index}", ctx.lmp.time_to_lammps(c.mass / c.gamma),
                               f"m/gamma size class {c.index} (us)")
                seed = ctx.var(f"seed_noise_s{c.index}", ctx.seed(100 + c.index), "")
                lines.append(f"fix noise_s{c.index} {c.group} langevin {T} {T} {damp} {seed}")
        return self.section("thermal noise", lines)

    def dt_limits(self, model, loads) -> dict[str, float]:
        if not model.has_tables:
            return {}
        kmax = max(b.kappa_per_m for b in model.bins)
        dmax = max(c.D for c in model.classes)
        return {"DLVO well resolution sqrt(2 D dt) <= 0.1/kappa": (WELL_RESOLUTION / kmax) ** 2 / (2.0 * dmax)}
