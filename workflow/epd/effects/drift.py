"""Electrophoretic drift in the applied field (fix efield with the electrophoretic charge)."""

from __future__ import annotations

from .. import lammps_units as U
from ..errors import InputError
from ..fields import F
from ..physics import mobility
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
        "field_V_m": F("float_or_auto", "auto",
                       "field magnitude; 'auto' = j/sigma of the bulk suspension (with electrolysis only 'auto': "
                       "the local j/sigma)", "V/m",
                       0, 1e7, lo_open=True),
    }

    def to_lammps(self, ctx) -> str:
        m = ctx.model
        e = ctx.var("drift_E_ref", -m.field_ref_lammps, "reference field along y (V/um; -: toward the cathode)")
        lines = [f"# field {m.field_ref_V_m:.6g} V/m toward the cathode; q = gamma mu E/(qe2f |E_ref|)",
                 f"fix drift all efield 0.0 {e} 0.0"]
        for c in m.classes:
            qv = ctx.var(f"drift_q_s{c.index}", self.initial_charge(m, c), f"electrophoretic charge, size class "
                         f"{c.index} (bulk state)")
            ctx.add_initial([f"set group {c.group} charge {qv}"])
        return self.section("electrophoretic drift", lines)

    def field_V_m(self, bulk_field_V_m: float) -> float | None:
        if self.params["field_V_m"] != "auto":
            return float(self.params["field_V_m"])
        if not bulk_field_V_m > 0:
            raise InputError("process.current_density_mA_cm2", 0.0,
                             "> 0 for effect drift with field_V_m: auto (or give effects.drift.field_V_m)")
        return float(bulk_field_V_m)

    def initial_charge(self, model, size_class) -> float | None:
        """q = F_drift / (qe2f E_ref) in the bulk state, F_drift = gamma mu E_ref (physics.mobility.drift_force)."""
        if model.field_ref_V_m == 0:
            return 0.0
        b, s = model.bins[model.bulk_bin], model.data["suspension"]
        f = mobility.drift_force(b.zeta_V, model.bulk_kappa, size_class.radius_m, model.field_ref_V_m,
                                 s["viscosity_Pa_s"], s["eps_r"])
        return float(U.efield_charge_to_lammps(f, model.field_ref_lammps))

    def max_load_N(self, model) -> float:
        s = model.data["suspension"]
        return float(mobility.drift_force(max(abs(b.zeta_V) for b in model.bins), max(b.kappa_per_m for b in model.bins),
                                          max(c.radius_m for c in model.classes), model.field_max_V_m,
                                          s["viscosity_Pa_s"], s["eps_r"]))
