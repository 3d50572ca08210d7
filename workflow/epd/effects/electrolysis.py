"""Cathode electrolysis: the Nernst-layer pH model updates every particle's state through the callback."""

from __future__ import annotations

import numpy as np

from .. import lammps_units as U
from ..contract import CALLBACK_FIX, CALLBACK_SWITCH, STATE_COLUMNS
from ..errors import InputError
from ..fields import F
from ..physics import electrochem, mobility
from ..physics.state_lookup import ParticleStateTable
from .base import Effect


class Electrolysis(Effect):
    """Local pH, zeta and kappa from the cathode pH model (paper Eqs. 9-13), every N steps in Python.

    epd.physics.electrochem.local_state(conditions, y, t) gives pH(y, t), kappa(y, t) and the local field
    E = j/sigma(y, t). The handler sets, for each local atom: d_pH, d_zeta_V = zeta(pH) (V),
    d_kappa_per_m (1/m) (``fix property/atom``); its atom type = (state bin of pH) x size classes +
    size class + 1, so its pair tables (and, with electrode dlvo, its wall table: flags i_wall_N) switch to the
    bin's (zeta, kappa); and, with effect drift, its
    electrophoretic charge q = gamma mu(zeta, kappa, a) E(y, t)/(qe2f E_ref). LAMMPS:
    ``fix epd_callback all external pf/callback N 1`` (N = numerics.callback_interval).
    """

    name = "electrolysis"
    order = 70
    requires_any = ("double_layer", "drift")
    requires_why = "the local pH acts on particles only through their double layer or their drift"
    dump_columns = STATE_COLUMNS
    retypes_particles = True
    parameters = {
        "profile": F("choice", "linear", "base profile: Eq. 13 (linear Nernst layer) or the exact ierfc solution",
                     choices=tuple(electrochem.PROFILES)),
    }

    def to_lammps(self, ctx) -> str:
        m = ctx.model
        every = ctx.var("callback_every", m.data["numerics"]["callback_interval"], "steps between callbacks")
        ph0 = ctx.var("state_pH0", m.data["suspension"]["ph0"], "bulk pH")
        z0 = ctx.var("state_zeta0", m.bins[m.bulk_bin].zeta_V, "bulk zeta (V)")
        k0 = ctx.var("state_kappa0", m.bulk_kappa, "bulk kappa (1/m)")
        ctx.add_property(["fix epd_state all property/atom d_pH d_zeta_V d_kappa_per_m ghost yes"])
        ctx.add_initial([f"set group all d_pH {ph0}", f"set group all d_zeta_V {z0}",
                         f"set group all d_kappa_per_m {k0}"])
        lines = [f"# closure {m.data['suspension']['closure']}, profile {self.params['profile']}; pH range "
                 f"{m.bins[0].ph_lo:.4f}..{m.bins[-1].ph_hi:.4f} in {len(m.bins)} bins",
                 # guarded so that plain `lmp -in in.lammps` runs: epd run defines the variable as 1 first
                 # (an index variable is not redefined); without it the states stay at their initial values
                 f"variable {CALLBACK_SWITCH} index 0",
                 f'if "${{{CALLBACK_SWITCH}}} == 1" then "fix {CALLBACK_FIX} all external pf/callback {every} 1" '
                 "else \"print 'epd: no Python callback (deck not started by epd): particle states (type, charge, "
                 "pH, zeta, kappa) stay frozen at their initial values'\""]
        return self.section("cathode pH model (Python callback)", lines)

    @classmethod
    def check_with(cls, effects: dict[str, dict]) -> None:
        # the callback drives each particle with the local field j/sigma(y, t), so a given drift field
        # would only set the reference field of fix efield and change nothing the particles feel
        field = effects.get("drift", {}).get("field_V_m", "auto")
        if field != "auto":
            raise InputError("effects.drift.field_V_m", field,
                             "'auto' with effect electrolysis (the callback applies the local field j/sigma of the "
                             "Nernst layer; to impose a field, remove electrolysis)")

    def callback(self, ctx):
        return StateHandler.from_context(ctx)

    def cathode_profile(self) -> str | None:
        return str(self.params["profile"])

    def ph_range(self, conditions, duration_s: float, height_m: float) -> tuple[float, float] | None:
        lo, hi = electrochem.ph_range(conditions, duration_s, x_max_m=height_m)
        return float(lo), float(hi)

    def max_field_V_m(self, model) -> float | None:
        t = model.data["process"]["duration_s"] * np.linspace(0, 1, 201) ** 2
        return float(np.max(electrochem.local_state(model.conditions, 0.0, t).field_V_m))


class StateHandler:
    """Callable ``handler(cb)``: set type, q and d_pH/d_zeta_V/d_kappa_per_m of local atoms from the pH model."""

    def __init__(self, conditions, zeta_curve, edges, n_classes, class_radii_m, gamma, field_ref_lammps, drift,
                 viscosity, eps_r, wall_types=0):
        self.conditions = conditions
        self.zeta = zeta_curve
        self.edges = np.asarray(edges, dtype=float)
        self.n_classes = int(n_classes)
        self.radii = np.asarray(class_radii_m, dtype=float)
        self.gamma = np.asarray(gamma, dtype=float)
        self.field_ref_lammps = float(field_ref_lammps)
        self.drift = bool(drift)
        self.viscosity = viscosity
        self.eps_r = eps_r
        self.wall_types = int(wall_types)  # > 0: set the flags i_wall_N = (type == N) of the electrode groups
        self._table = None  # ParticleStateTable, built at the first call (perf: the callback's fixed cost)

    @classmethod
    def from_context(cls, ctx):
        m = ctx.model
        return cls(m.conditions, m.zeta_curve, m.bin_edges, len(m.classes), [c.radius_m for c in m.classes],
                   [c.gamma for c in m.classes], m.field_ref_lammps if m.field_ref_lammps else 1.0,
                   "drift" in m.names, m.data["suspension"]["viscosity_Pa_s"], m.data["suspension"]["eps_r"],
                   m.n_types if m.wall_dlvo else 0)

    def state(self, y_m, t_s, radius_m):
        """(type, q, pH, zeta_V, kappa_per_m) for atoms at heights y_m (m) at time t_s (s).

        From a table in the base excess (epd.physics.state_lookup): within 1e-10 in pH and 1e-9
        relative of :meth:`state_exact`, at a fraction of its per-call cost.
        """
        if self._table is None:
            self._table = ParticleStateTable(self.conditions, self.zeta, self.radii, self.gamma, self.viscosity,
                                             self.eps_r, self.drift)
            self._q_per_N = U.efield_charge_to_lammps(1.0, self.field_ref_lammps)  # q is linear in the force
        rows = self._table.state(y_m, t_s)
        ph, zeta, kappa = rows[0], rows[1], rows[2]
        b = np.searchsorted(self.edges[1:-1], ph, side="right")  # = clip(searchsorted(edges) - 1, 0, K - 1)
        if len(self.radii) == 1:
            typ = (b + 1).astype(np.int32)
            force = rows[3] if self.drift else None
        else:
            c = np.argmin(np.abs(np.asarray(radius_m)[:, None] - self.radii[None, :]), axis=1)
            typ = (b * self.n_classes + c + 1).astype(np.int32)
            force = rows[3 + c, np.arange(len(ph))] if self.drift else None
        q = force * self._q_per_N if self.drift else np.zeros(len(ph))
        return typ, q, ph, zeta, kappa

    def state_exact(self, y_m, t_s, radius_m):
        """:meth:`state` by the exact chain (electrochem.local_state, zeta, mobility): the reference."""
        st = electrochem.local_state(self.conditions, np.maximum(np.asarray(y_m, dtype=float), 0.0), float(t_s))
        ph = np.asarray(st.pH, dtype=float)
        zeta = np.asarray(self.zeta(ph), dtype=float)
        kappa = np.asarray(st.kappa_per_m, dtype=float)
        k = len(self.edges) - 1
        b = np.clip(np.searchsorted(self.edges, ph, side="right") - 1, 0, k - 1)
        c = np.argmin(np.abs(np.asarray(radius_m)[:, None] - self.radii[None, :]), axis=1)
        typ = (b * self.n_classes + c + 1).astype(np.int32)
        q = np.zeros_like(ph)
        if self.drift:
            f = mobility.drift_force(zeta, kappa, self.radii[c], np.asarray(st.field_V_m), self.viscosity, self.eps_r)
            q = U.efield_charge_to_lammps(f, self.field_ref_lammps)
        return typ, q, ph, zeta, kappa

    def __call__(self, cb):
        n = cb.nlocal
        if n == 0:
            return
        typ, q, ph, zeta, kappa = self.state(cb.x_m[:n, 1], cb.time_s, cb.radius_m[:n])
        cb.type[:n] = typ
        if self.drift:
            cb.q[:n] = q
        cb.props["d_pH"][:n] = ph
        cb.props["d_zeta_V"][:n] = zeta
        cb.props["d_kappa_per_m"][:n] = kappa
        for t in range(1, self.wall_types + 1):
            cb.props[f"i_wall_{t}"][:n] = typ == t
