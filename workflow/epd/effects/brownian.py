"""Thermal (Brownian) noise."""

from __future__ import annotations

from .base import Effect

#: Debye-scale structure that needs the well resolution: a barrier (above the lowest energy beyond it) or a
#: secondary well deeper than this (kT). Below kT/2 a feature changes the Boltzmann weight by < e^0.5 and holds a
#: particle no longer than free diffusion across it (Kramers: residence ~ exp(depth/kT)); the analysis calls a well
#: secondary only from 3 kT and a barrier effective from 10 kT (pair_potential), 6-20x above this.
STRUCTURE_KT = 0.5


def debye_structure(land) -> str | None:
    """What in a felt landscape (``FeltLandscape``) is structure on the Debye scale above ``STRUCTURE_KT``, or None.

    A smooth attraction to a well at contact is not: its depth is resolved by the contact limits (gamma/k)."""
    floor = min(0.0, land.secondary_minimum_kT if land.secondary_minimum_kT is not None else 0.0)
    if land.barrier_kT is not None and land.barrier_kT - floor > STRUCTURE_KT:
        return f"barrier {land.barrier_kT:.3g} kT at {land.barrier_h_m * 1e9:.3g} nm"
    if land.secondary_minimum_kT is not None and land.secondary_minimum_kT < -STRUCTURE_KT:
        return f"secondary well {land.secondary_minimum_kT:.3g} kT at {land.secondary_minimum_h_m * 1e9:.3g} nm"
    return None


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
        """The well resolution, where a felt landscape has a barrier or a secondary well (``debye_structure``)."""
        if not model.has_tables:
            return {}
        res = model.data["numerics"]["well_resolution_debye"]
        n = len(loads.landscapes)
        if n and not any(debye_structure(land) for land in loads.landscapes):
            model.dt_notes.append(
                f"DLVO well resolution sqrt(2 D dt) <= {res:g}/kappa not applied: none of the {n} felt "
                f"landscape{'s' * (n != 1)} has a barrier or a secondary well beyond {STRUCTURE_KT:g} kT (the wells "
                "at contact are resolved by the contact limits)")
            return {}
        kmax = max(b.kappa_per_m for b in model.bins)
        dmax = max(c.D for c in model.classes)
        return {f"DLVO well resolution sqrt(2 D dt) <= {res:g}/kappa": (res / kmax) ** 2 / (2.0 * dmax)}
