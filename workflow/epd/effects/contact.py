"""Hertz contact with friction, particle-particle and particle-cathode (pair_style gran/hertz/history or granular,
fix wall/gran)."""

from __future__ import annotations

import math

from ..constants import K_B
from ..errors import InputError
from ..fields import F
from ..physics import contact
from .base import Effect

OVERLAP_MARGIN = 3.0  # the tables reach this many times the Hertz overlap under the largest load
#: The largest multiple of the unbonded overdamped contact limit gamma/k_Hertz that numerics.dt_safety may take.
#: Lower than ``DT_SAFETY_MAX`` because the limit assumes one load per contact, while the lower contacts of a
#: deposit under a strong field carry the drift of the particles above and are stiffer; the runs that set it are
#: in the presets study (docs/studies/presets.md).
SOFT_CONTACT_SAFETY_MAX = 1.4


def _has_cathode(model) -> bool:
    return any(e.closes_cathode for e in model.effects)


def _deeper_tables_or_stiffer(inner_needed: float) -> str:
    """The remedy for a Hertz overlap deeper than the tables: raising ``table_inner_overlap`` only while the
    value it needs is allowed (an overlap of 745 % is no table to offer)."""
    from ..scene import SCHEMA

    hi = SCHEMA["numerics"]["table_inner_overlap"].hi
    assert hi is not None  # the schema bounds it
    if _up(inner_needed) <= hi:
        return f"stiffen the contact or raise table_inner_overlap to >= {_up(inner_needed):.2g} (more table points)"
    return f"stiffen the contact (table_inner_overlap would need {_up(inner_needed):.2g}, above its maximum {hi:g})"


def _up(x: float, digits: int = 2) -> float:
    """``x`` rounded up to ``digits`` significant digits: a bound a message suggests must itself pass."""
    if not x > 0:
        return x
    scale = 10.0 ** (math.floor(math.log10(x)) - digits + 1)
    return math.ceil(round(x / scale, 9)) * scale


class Contact(Effect):
    """Hertz normal contact with Mindlin tangential friction.

    F_n = (4/3) E* sqrt(R*) delta^{3/2} (N), delta = a_i + a_j - r the overlap (m), R* = a_i a_j/(a_i + a_j)
    (a for the wall), E* = 1/((1-nu^2)/E + (1-nu^2)/E) with E = young_GPa x numerics.contact_softening
    (the softening is reported in the deck header); tangential Mindlin 8 G* a s up to mu F_n (a = sqrt(R* delta)
    the contact radius, s the tangential displacement, G* from E and nu).

    LAMMPS, under the overdamped integrator (no damping: the solvent damps): ``pair_style gran/hertz/history
    kn kt 0 0 mu 0`` with kn = (4/3) E* and kt = 8 G*, the same forces as ``granular hertz/material E 0 nu
    tangential mindlin NULL 0 mu`` (both tested against the formulas, tests/effects/test_effect_contact.py)
    at less pair time in a deposit, where contacts take most of a step (docs/studies/speed.md). Under dem: ``granular hertz/material E e nu
    tangential mindlin NULL 1.0 mu damping tsuji`` (the restitution coefficient e). The cathode (y = 0, with
    effect electrode) is a ``fix wall/gran granular`` of the same material.
    """

    name = "contact"
    needs_ghost_velocities = True  # granular contact needs ghost velocities
    order = 30
    parameters = {
        "friction": F("float", 0.3, "Coulomb friction coefficient mu", "", 0, 10),
        "restitution": F("float", 0.5, "coefficient of restitution (dem only, damping tsuji)", "", 0.01, 1.0),
    }

    def model_args(self, ctx) -> str:
        v = ctx.var
        m = ctx.model
        E = v("contact_E", ctx.lmp.pressure_to_lammps(m.young_used_Pa), "softened Young's modulus (1e3 Pa)")
        nu = v("contact_nu", m.data["particles"]["poisson"], "Poisson ratio")
        mu = v("contact_mu", self.params["friction"], "friction coefficient")
        if not m.overdamped:
            e = v("contact_e", self.params["restitution"], "coefficient of restitution (damping tsuji)")
            return f"hertz/material {E} {e} {nu} tangential mindlin NULL 1.0 {mu} damping tsuji"
        zero = v("contact_damping", 0.0, "no normal/tangential damping: overdamped dynamics")
        return f"hertz/material {E} {zero} {nu} tangential mindlin NULL {zero} {mu}"

    def pair_styles(self, ctx) -> list[str]:
        if not ctx.model.overdamped:
            return ["granular"]
        m = ctx.model
        E, nu = m.young_used_Pa, m.data["particles"]["poisson"]
        kn = ctx.var("contact_kn", ctx.lmp.pressure_to_lammps(4.0 / 3.0 * float(contact.effective_modulus(E, nu))),
                     "Hertz kn = (4/3) E* (1e3 Pa)")
        kt = ctx.var("contact_kt", ctx.lmp.pressure_to_lammps(8.0 * float(contact.effective_shear_modulus(E, nu))),
                     "Mindlin kt = 8 G* (1e3 Pa)")
        mu = ctx.var("contact_mu", self.params["friction"], "friction coefficient")
        return [f"gran/hertz/history {kn} {kt} 0 0 {mu} 0"]

    def to_lammps(self, ctx) -> str:
        args = self.model_args(ctx)
        if ctx.model.overdamped:
            lines = ["# pair_style gran/hertz/history kn kt gamma_n gamma_t mu dampflag: F_n = kn sqrt(R*) delta^1.5, "
                     "F_t = kt a s <= mu F_n (a = sqrt(R* delta)); no damping",
                     "pair_coeff * * gran/hertz/history" if ctx.pair_hybrid else "pair_coeff * *"]
        else:
            sub = "granular " if ctx.pair_hybrid else ""
            lines = ["# pair_coeff * * [granular] hertz/material E damping nu tangential mindlin k_t x_gamma_t mu",
                     f"pair_coeff * * {sub}{args}"]
        if _has_cathode(ctx.model):
            lines += ["# the cathode plane y = 0: same contact model (wall of the particle material)",
                      f"fix cathode_contact all wall/gran granular {args} yplane 0.0 NULL"]
        return self.section("Hertz contact", lines)

    def header_lines(self, model) -> list[str]:
        d = model.data
        sft = d["numerics"]["contact_softening"]
        if sft == "auto":
            ch = model.model_choices.get(self.name, {})
            return [f"CONTACT SOFTENING: auto: Young's modulus {d['particles']['young_GPa']:g} GPa x "
                    f"{ch.get('softening', float('nan')):.3g} = {model.young_used_Pa / 1e9:.4g} GPa, the softest whose "
                    f"Hertz overlap under the largest load ({ch.get('load_N', float('nan')):.3g} N) stays within "
                    f"numerics.contact_overlap_max {d['numerics']['contact_overlap_max']:g} x the smallest radius "
                    f"= {ch.get('overlap_bound_m', float('nan')) * 1e9:.3g} nm (overlap "
                    f"{ch.get('overlap_m', float('nan')) * 1e9:.3g} nm; bound by the {ch.get('bound_by', '?')})"]
        return [f"CONTACT SOFTENING: Young's modulus {d['particles']['young_GPa']:g} GPa x {sft:g} = "
                f"{model.young_used_Pa / 1e9:.4g} GPa" + (" (true stiffness)" if sft == 1 else "")]

    def _auto_softening(self, model, cases) -> None:
        """Resolve ``contact_softening: auto``: the softest modulus whose Hertz overlap under each case's load
        ((R*, load, what) of pair and wall) stays within contact_overlap_max x the smallest radius."""
        d, num = model.data, model.data["numerics"]
        young, nu = d["particles"]["young_GPa"] * 1e9, d["particles"]["poisson"]
        amin = min(c.radius_m for c in model.classes)
        bound = num["contact_overlap_max"] * amin
        need = {what: float(contact.softening_for_overlap(ld, R, bound, young, nu)) for R, ld, what in cases}
        by = max(need, key=lambda k: need[k])
        # within the scene key's range: at most the true stiffness, at least its smallest allowed softening
        s = min(1.0, max(need[by], 1e-12))
        model.young_used_Pa = young * s
        model.model_choices[self.name] = {"softening": s, "softening_rule": "auto", "overlap_bound_m": bound,
                                          "overlap_bound_of_radius": num["contact_overlap_max"], "bound_by": by,
                                          "load_N": dict((w, ld) for _, ld, w in cases)[by]}

    def dt_limits(self, model, loads) -> dict[str, float]:
        """Hertz limits at the overlap where the contact balances the largest load; refuses contacts softer than
        the tables reach (LAMMPS would stop mid-run with "Pair distance < table inner cutoff")."""
        d, num = model.data, model.data["numerics"]
        T = d["suspension"]["temperature_K"]
        amin = min(c.radius_m for c in model.classes)
        gmin = min(c.gamma for c in model.classes)
        thermal = K_B * T / (amin * 1e-2)
        load = loads.push_N + (loads.pair_attraction_N if loads.pair_reachable else 0.0) + thermal
        load_w = loads.push_N + (loads.wall_attraction_N if loads.wall_reachable else 0.0) + thermal
        cases = [(amin / 2.0, load, "pair contact")] + ([(amin, load_w, "electrode contact")] if _has_cathode(model)
                                                        else [])
        if num["contact_softening"] == "auto":
            self._auto_softening(model, cases)
        e_star = float(contact.effective_modulus(model.young_used_Pa, d["particles"]["poisson"]))
        k_c = 0.0
        overlap = 0.0
        for R, ld, _ in cases:
            delta = float(contact.hertz_overlap_for_force(ld, e_star, R))
            overlap = max(overlap, delta)
            k_c = max(k_c, float(contact.hertz_stiffness(delta, e_star, R)))
            if R == amin / 2.0:
                model.contact_overlap_frac = delta / (2.0 * amin)
            else:
                model.wall_overlap_frac = delta / amin
        sft_used = model.young_used_Pa / (d["particles"]["young_GPa"] * 1e9)
        ch = model.model_choices.setdefault(self.name, {"softening": sft_used, "softening_rule": "explicit"})
        ch.update(overlap_m=overlap, overlap_of_radius=overlap / amin, largest_pair_load_N=load,
                  largest_wall_load_N=load_w if _has_cathode(model) else None)
        if model.wall_dlvo:
            model.dt_notes.append(f"electrode: load {load_w:.3e} N"
                                  f"{' (+ sphere-plate attraction)' if loads.wall_reachable else ''}, Hertz overlap "
                                  f"{100 * model.wall_overlap_frac:.3g} % of the radius")
        model.dt_notes.append(
            f"Hertz stiffness {k_c:.3e} N/m at the load {load:.3e} N (push {loads.push_N:.3e} N"
            f"{', + DLVO attraction' if loads.pair_reachable else ', primary minimum behind a barrier'}); overlap "
            f"{100 * model.contact_overlap_frac:.3g} % of the contact distance")
        inner = num["table_inner_overlap"]
        if model.has_tables and OVERLAP_MARGIN * model.contact_overlap_frac > inner:
            need = sft_used * (OVERLAP_MARGIN * model.contact_overlap_frac / inner) ** 1.5
            raise InputError("numerics.contact_softening", num["contact_softening"],
                             f">= {_up(need):.2g}: the Hertz overlap under the largest load ({load:.3g} N"
                             f"{', DLVO attraction in the primary minimum' if loads.pair_reachable else ''}) is "
                             f"{100 * model.contact_overlap_frac:.3g} % of the contact distance, deeper than "
                             f"numerics.table_inner_overlap/{OVERLAP_MARGIN:g} = {100 * inner / OVERLAP_MARGIN:.3g} %"
                             f"; {_deeper_tables_or_stiffer(OVERLAP_MARGIN * model.contact_overlap_frac)}")
        if model.wall_dlvo and OVERLAP_MARGIN * model.wall_overlap_frac > 2.0 * inner:
            need = sft_used * (OVERLAP_MARGIN * model.wall_overlap_frac / (2.0 * inner)) ** 1.5
            raise InputError("numerics.contact_softening", num["contact_softening"],
                             f">= {_up(need):.2g}: the Hertz overlap with the cathode under the largest load ({load_w:.3g} N"
                             f"{', sphere-plate DLVO attraction' if loads.wall_reachable else ''}) is "
                             f"{100 * model.wall_overlap_frac:.3g} % of the radius, deeper than the electrode tables "
                             f"reach (2 x numerics.table_inner_overlap/{OVERLAP_MARGIN:g} = "
                             f"{200 * inner / OVERLAP_MARGIN:.3g} %); "
                             f"{_deeper_tables_or_stiffer(OVERLAP_MARGIN * model.wall_overlap_frac / 2)}")
        bonded = loads.pair_reachable or loads.wall_reachable
        if model.overdamped and bonded:
            # clusters in the primary minimum: every contact carries the DLVO attraction held at h_min, so the
            # stiffest mode is the close-packed cluster's, not the pair's (measured: 100 particles at 8 mM blow up
            # at 0.95 x gamma/k within 3 ms; tests/test_contact_network.py)
            dim = d["domain"]["dimension"]
            name = f"overdamped contact cluster 2 gamma/({contact.LATTICE_STIFFNESS_EIGENVALUE[dim]:g} k_Hertz)"
            lim = float(contact.overdamped_lattice_dt_limit(gmin, k_c, dim))
        elif model.overdamped:
            name, lim = "overdamped contact gamma/k_Hertz", float(contact.overdamped_dt_limit(gmin, k_c))
            model.dt_limit_caps[name] = (SOFT_CONTACT_SAFETY_MAX, "beyond it contacts in a deposit under a strong field "
                                         "blew up in the accuracy study (1.8x: 4 of 4 flocculated runs stopped; 1.38x: 54 of 56 ran)")
        else:
            # velocity Verlet with the drag in post_force: half its stability edge for the stiffest mode, the
            # close-packed cluster's where contacts are bonded (a bonded pair at 1.1x its edge rattles out of
            # contact, at 0.8x stays: tests/test_inertial_stability.py)
            small = model.lightest_class
            lam = contact.LATTICE_STIFFNESS_EIGENVALUE[d["domain"]["dimension"]] if bonded else 2.0
            name = f"inertial contact {'cluster' if bonded else 'pair'} mode {lam:g} k_Hertz, with drag"
            lim = float(contact.inertial_dt_limit(small.mass, k_c, small.gamma, lam))
        if bonded:
            # a contact loaded by a reachable DLVO attraction (held at h_min) rattles out of its primary minimum
            # above this limit: measured at 1.73x (tests/test_well_resolution.py), most pairs bounced 5-10 nm out
            model.dt_limit_caps[name] = (1.0, "a contact loaded by a reachable DLVO attraction rattles out of its "
                                         "primary minimum above it")
        return {name: lim}
