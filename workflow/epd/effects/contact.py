"""Hertz contact with friction, particle-particle and particle-cathode (pair_style granular, fix wall/gran)."""

from __future__ import annotations

from ..scene import F
from .base import Effect


class Contact(Effect):
    """Hertz normal contact with Mindlin tangential friction.

    F_n = (4/3) E* sqrt(R*) delta^{3/2} (N), delta = a_i + a_j - r the overlap (m), R* = a_i a_j/(a_i + a_j)
    (a for the wall), E* = 1/((1-nu^2)/E + (1-nu^2)/E) with E = young_GPa x numerics.contact_softening
    (the softening is reported in the deck header). LAMMPS: ``granular hertz/material E damping nu
    tangential mindlin NULL x_gamma_t mu``; the cathode (y = 0, with effect electrode) is a
    ``fix wall/gran`` of the same material. Damping: none under the overdamped integrator (the solvent
    damps); ``damping tsuji`` with the restitution coefficient under dem.
    """

    name = "contact"
    order = 30
    parameters = {
        "friction": F("float", 0.3, "Coulomb friction coefficient mu", "", 0, 10),
        "restitution": F("float", 0.5, "coefficient of restitution (dem only, damping tsuji)", "", 0.01, 1.0),
    }

    def model_args(self, ctx) -> str:
        v = ctx.var
        E = v("contact_E", ctx.lmp.pressure_to_lammps(ctx.young_used_Pa), "softened Young's modulus (1e3 Pa)")
        nu = v("contact_nu", ctx.data["particles"]["poisson"], "Poisson ratio")
        mu = v("contact_mu", self.params["friction"], "friction coefficient")
        if ctx.integrator == "dem":
            e = v("contact_e", self.params["restitution"], "coefficient of restitution (damping tsuji)")
            return f"hertz/material {E} {e} {nu} tangential mindlin NULL 1.0 {mu} damping tsuji"
        zero = v("contact_damping", 0.0, "no normal/tangential damping: overdamped dynamics")
        return f"hertz/material {E} {zero} {nu} tangential mindlin NULL {zero} {mu}"

    def to_lammps(self, ctx) -> str:
        args = self.model_args(ctx)
        sub = "granular " if ctx.pair_hybrid else ""
        lines = ["# pair_coeff * * [granular] hertz/material E damping nu tangential mindlin k_t x_gamma_t mu",
                 f"pair_coeff * * {sub}{args}"]
        if "electrode" in ctx.names:
            lines += ["# the cathode plane y = 0: same contact model (wall of the particle material)",
                      f"fix cathode_contact all wall/gran granular {args} yplane 0.0 NULL"]
        return self.section("Hertz contact", lines)
