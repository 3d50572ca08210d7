"""Electrophoretic drift in the applied field (fix efield with the electrophoretic charge)."""

from __future__ import annotations

from ..scene import F
from .base import Effect


class Drift(Effect):
    """Electrophoresis: F = gamma mu E (N), mu = (2 eps0 eps_r zeta/(3 eta)) f(kappa a) (Henry/Ohshima, m^2/(V s)).

    Never the bare DLVO charge (Eq. 7 charge times E is ~100x too fast). The field points from the anode
    to the cathode (-y), E = j/sigma (V/m) under constant current (``field_V_m: auto``, the bulk
    conductivity) or a given value. LAMMPS: ``fix efield 0 -E_ref 0`` with each particle's
    electrophoretic charge q = gamma mu E/(qe2f E_ref) (LAMMPS numbers, units micro qe2f = 1: see
    epd.lammps_units), so q E_ref = gamma mu E exactly. Without electrolysis q is set once per size class
    from the bulk state; with electrolysis the callback sets q from the local mobility and local field.
    """

    name = "drift"
    order = 60
    requires = ("drag",)
    requires_why = "the electrophoretic force gamma mu E drives the drift velocity mu E only against Stokes drag"
    parameters = {
        "field_V_m": F("float_or_auto", "auto", "field magnitude; 'auto' = j/sigma of the bulk suspension", "V/m",
                       0, 1e7, lo_open=True),
    }

    def to_lammps(self, ctx) -> str:
        e = ctx.var("drift_E_ref", -ctx.field_ref_lammps, "reference field along y (V/um; -: toward the cathode)")
        lines = [f"# field {ctx.field_ref_V_m:.6g} V/m toward the cathode; q = gamma mu E/(qe2f |E_ref|)",
                 f"fix drift all efield 0.0 {e} 0.0"]
        for c in ctx.classes:
            qv = ctx.var(f"drift_q_s{c.index}", ctx.bulk_drift_charge(c), f"electrophoretic charge, size class {c.index}"
                         " (bulk state)")
            ctx.add_initial([f"set group {c.group} charge {qv}"])
        return self.section("electrophoretic drift", lines)
