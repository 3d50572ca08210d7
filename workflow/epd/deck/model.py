"""The physical model of a scene, computed once: size classes, state bins, conditions, effects with pair terms."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import lammps_units as U
from ..constants import K_B
from ..contract import OVERDAMPED
from ..effects import REGISTRY, Effect, make_effect
from ..errors import InputError
from ..pair_potential import (
    Cutoff,
    Medium,
    ParticleState,
    WallState,
    pair_potential,
    sum_pair_terms,
    sum_wall_terms,
    wall_potential,
)
from ..physics import electrochem, mobility
from ..physics.zeta import ZetaCurve
from ..scene import Scene
from ..tables import TableCache
from .limits import _time_step
from .pair_tables import _build_tables, _cutoff_rule, _cutoffs
from .placement import _place
from .state_bins import MergeReport, StateBin, merge_state_bins
from .wall_tables import _build_wall_tables, _check_wall_dlvo


@dataclass(frozen=True)
class SizeClass:
    index: int  # 1-based
    radius_m: float
    fraction: float
    gamma: float  # kg/s
    mass: float  # kg
    D: float

    @property
    def group(self) -> str:
        return f"size_{self.index}"


# ---------------------------------------------------------------------------------------------
# the physical model of a scene (everything computed once)


@dataclass
class Model:
    scene: Scene
    data: dict
    names: list
    integrator: str
    dim: int
    classes: list
    bins: list
    bin_edges: np.ndarray
    bulk_bin: int
    bulk_kappa: float
    conditions: object
    zeta_curve: ZetaCurve
    field_ref_V_m: float
    young_used_Pa: float
    medium: Medium  # what every pair shares (Hamaker, eps_r, T, h_min)
    tables: list = field(default_factory=list)
    table_n: list = field(default_factory=list)
    table_pairs: list = field(default_factory=list)  # (i, j, keyword, r_cut_um, r_split_um)
    table_report: dict = field(default_factory=dict)
    positions_um: np.ndarray | None = None
    particle_class: np.ndarray | None = None
    dt_s: float = 0.0
    dt_limits: dict = field(default_factory=dict)
    dt_notes: list = field(default_factory=list)
    # limit name -> (the largest multiple of it numerics.dt_safety or dt_s may take, why): measured margins below
    # limits.DT_SAFETY_MAX (1 for a limit that must not be exceeded at all)
    dt_limit_caps: dict = field(default_factory=dict)
    contact_overlap_frac: float = 0.0  # Hertz overlap under the largest load / contact distance (pairs)
    wall_overlap_frac: float = 0.0  # Hertz overlap under the largest wall load / radius
    # model choices the effects resolved at build (e.g. an 'auto' setting): recorded in run.json model_choices
    model_choices: dict = field(default_factory=dict)
    wall_tables: list = field(default_factory=list)  # per type: {"type", "class", "table": PairTable, "y_cut"}
    wall_n: list = field(default_factory=list)
    wall_report: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)
    n_steps: int = 0
    every: dict = field(default_factory=dict)
    effects: list = field(default_factory=list)  # the scene's effects (objects), registry order
    pair_effects: list = field(default_factory=list)  # those with pair (and wall) terms
    wall: WallState | None = None  # the cathode as a sphere-plate partner, when an effect asks for wall tables
    field_max_V_m: float = 0.0
    pair_cutoff: Cutoff | None = None
    wall_cutoff: Cutoff | None = None
    table_cache: TableCache | None = None  # where tables are looked up by content (epd.tables.TableCache)
    bin_merge: MergeReport | None = None  # how the equal state bins were merged (epd.deck.state_bins)

    @property
    def wall_dlvo(self) -> bool:
        return self.wall is not None

    @property
    def overdamped(self) -> bool:
        return self.integrator == OVERDAMPED

    @property
    def has_tables(self) -> bool:
        return bool(self.pair_effects)

    @property
    def lightest_class(self):
        """The size class of smallest mass: the largest K/m and gamma/m, so the strictest inertial step limit."""
        return min(self.classes, key=lambda c: c.mass)

    def particle_state(self, t: int) -> ParticleState:
        """State (radius, zeta, kappa) of atom type t."""
        b, c = divmod(t - 1, len(self.classes))
        return ParticleState(self.classes[c].radius_m, self.bins[b].zeta_V, self.bins[b].kappa_per_m)

    @property
    def pair_cut(self) -> Cutoff:
        """The pair tables' cutoff (after the cutoff rule ran)."""
        if self.pair_cutoff is None:
            raise ValueError("no pair tables in this model")
        return self.pair_cutoff

    @property
    def wall_cut(self) -> Cutoff:
        if self.wall_cutoff is None:
            raise ValueError("no wall tables in this model")
        return self.wall_cutoff

    def pair_terms(self, ti: int, tj: int):
        return sum_pair_terms(self.pair_effects, self.particle_state(ti), self.particle_state(tj), self.medium)

    def wall_state(self) -> WallState:
        if self.wall is None:
            raise ValueError("no effect asks for wall tables")
        return self.wall

    def wall_terms(self, t: int):
        return sum_wall_terms(self.pair_effects, self.particle_state(t), self.wall_state(), self.medium)

    def felt_pair(self, ti: int, tj: int):
        """The pair potential of types ti, tj as LAMMPS applies it (cut at the table cutoff)."""
        return pair_potential(self.pair_effects, self.particle_state(ti), self.particle_state(tj), self.medium,
                              self.pair_cutoff.h_used_m if self.pair_cutoff else None)

    def felt_wall(self, t: int):
        return wall_potential(self.pair_effects, self.particle_state(t), self.wall_state(), self.medium,
                              self.wall_cutoff.h_used_m if self.wall_cutoff else None)

    @property
    def n_types(self) -> int:
        return len(self.bins) * len(self.classes)

    def type_id(self, b: int, c: int) -> int:
        """Atom type of state bin b (0-based) and size class c (1-based)."""
        return b * len(self.classes) + c

    @property
    def field_ref_lammps(self) -> float:
        return float(U.field_to_lammps(self.field_ref_V_m))



def _conditions(data, profile="linear"):
    s, p = data["suspension"], data["process"]
    return electrochem.CathodeConditions.from_lab_units(
        s["ph0"], mg_mM=s["mg_mM"], current_density_mA_cm2=p["current_density_mA_cm2"],
        temperature_K=s["temperature_K"], closure=s["closure"], profile=profile, eps_r=s["eps_r"])


def _wrap_conditions(data, profile):
    try:
        return _conditions(data, profile)
    except InputError as exc:  # name the scene key
        key = {"ph0": "suspension.ph0", "mg_mol_m3": "suspension.mg_mM"}.get(exc.field, f"suspension.{exc.field}")
        raise InputError(key, exc.value, exc.allowed) from None


def build_model(scene: Scene) -> Model:
    """The scene's model: state bins, cutoffs, time step, DLVO tables and the placed particles."""
    model = _model_with_time_step(scene)
    _build_tables(model)
    if model.wall_dlvo:
        _build_wall_tables(model)
    _place(model)
    return model


def time_step_plan(scene: Scene) -> tuple[float, int]:
    """``(dt_s, n_steps)`` of the deck ``scene`` builds, without building its tables or placing particles
    (about 0.1 s for a paper scene, against 0.4-0.7 s for the whole model here): what a scheduler needs to
    start the longest runs first, and ``epd plan`` to say what a campaign costs."""
    dt_s, n_steps, _ = time_step_and_regime(scene)
    return dt_s, n_steps


def time_step_and_regime(scene: Scene) -> tuple[float, int, str | None]:
    """:func:`time_step_plan` and the ``regime`` of the felt pair landscape of the bulk state (the smallest size
    class with itself; None without pair tables): whether the decided-stop rule can fire in the bulk."""
    model = _model_with_time_step(scene)
    regime = None
    if model.has_tables:
        from ..pair_potential import felt_landscape

        c_min = min(model.classes, key=lambda c: c.radius_m).index
        t = model.type_id(model.bulk_bin, c_min)
        regime = felt_landscape(model.felt_pair(t, t), K_B * model.data["suspension"]["temperature_K"]).regime
    return model.dt_s, model.n_steps, regime


def _model_with_time_step(scene: Scene) -> Model:
    """The model up to its time step (bins, cutoffs, limits); tables and placement are the caller's."""
    data = scene.to_dict()
    names = scene.effect_names
    s, num = data["suspension"], data["numerics"]
    T, eta = s["temperature_K"], s["viscosity_Pa_s"]
    rho = data["particles"]["density_kg_m3"]
    classes = []
    for i, sc in enumerate(data["particles"]["size_classes"]):
        a = sc["radius_nm"] * 1e-9
        g = float(mobility.stokes_drag(a, eta))
        classes.append(SizeClass(i + 1, a, sc["fraction"], g, rho * 4.0 / 3.0 * math.pi * a**3, K_B * T / g))
    zc = data["particles"]["zeta_csv"]
    zeta_curve = ZetaCurve.default() if zc == "default" else ZetaCurve.from_csv(zc)
    effects = [make_effect(n, scene.effect_parameters(n)) for n in REGISTRY if n in names]
    profile = next((p for e in effects if (p := e.cathode_profile()) is not None), "linear")
    cond = _wrap_conditions(data, profile)
    bulk = electrochem.local_state(cond, 0.0, 0.0)
    bulk_kappa = float(bulk.kappa_per_m)
    ph0 = s["ph0"]
    duration = data["process"]["duration_s"]
    height_m = U.length_from_lammps(data["domain"]["size_um"][1])  # the domain is given in um
    ranges = [r for e in effects if (r := e.ph_range(cond, duration, height_m)) is not None]
    make_bin = None
    if ranges:
        lo, hi = min([ph0] + [r[0] for r in ranges]), max([ph0] + [r[1] for r in ranges])
        k = num["state_bins"] if hi - lo > 1e-9 else 1
        edges = np.linspace(lo, hi, k + 1) if k > 1 else np.array([lo - 0.5, hi + 0.5])
        # kappa as a function of pH along the model's own history at the surface (pH grows with the
        # base excess in both closures, so kappa(pH) is single valued)
        t = duration * np.linspace(0.0, 1.0, 4001) ** 2
        st = electrochem.local_state(cond, 0.0, t)
        ph_s, kap_s = np.asarray(st.pH), np.asarray(st.kappa_per_m)
        order = np.argsort(ph_s)
        ph_s, kap_s = ph_s[order], kap_s[order]
        centres = 0.5 * (edges[:-1] + edges[1:]) if k > 1 else np.array([ph0])
        kap_c = np.interp(centres, ph_s, kap_s) if ph_s[-1] > ph_s[0] else np.full(k, bulk_kappa)

        def make_bin(ph_lo: float, ph_hi: float) -> StateBin:
            """The bin spanning [ph_lo, ph_hi] (a merged bin): the state at its centre, as the equal bins."""
            c = 0.5 * (ph_lo + ph_hi)
            kap = float(np.interp(c, ph_s, kap_s)) if ph_s[-1] > ph_s[0] else bulk_kappa
            return StateBin(-1, float(ph_lo), float(ph_hi), float(c), float(zeta_curve(c)), kap)
    else:
        edges = np.array([ph0 - 0.5, ph0 + 0.5])
        centres, kap_c = np.array([ph0]), np.array([bulk_kappa])
    bins = [StateBin(i, float(edges[i]), float(edges[i + 1]), float(centres[i]), float(zeta_curve(centres[i])),
                     float(kap_c[i])) for i in range(len(centres))]
    bulk_bin = _bulk_bin(edges, ph0)
    # reference field: |E| = j/sigma of the bulk, or the field an effect imposes
    field_ref = float(bulk.field_V_m)
    for e in effects:
        try:
            f = e.field_V_m(field_ref)
        except InputError as exc:
            raise InputError(exc.field, data["process"]["current_density_mA_cm2"], exc.allowed) from None
        field_ref = f if f is not None else field_ref
    if not math.isfinite(field_ref):
        field_ref = 0.0
    # 'auto' starts from the true modulus: an effect resolves it with the loads (Model.young_used_Pa)
    young = data["particles"]["young_GPa"] * 1e9 * (1.0 if num["contact_softening"] == "auto"
                                                     else num["contact_softening"])
    model = Model(scene, data, names, data["integrator"], data["domain"]["dimension"], classes, bins, edges,
                  bulk_bin, bulk_kappa, cond, zeta_curve, field_ref, young,
                  Medium(data["particles"]["hamaker_J"], s["eps_r"], T, num["h_min_nm"] * 1e-9))
    model.effects = effects
    model.pair_effects = [e for e in effects if type(e).pair_terms is not Effect.pair_terms]
    model.wall = next((w for e in effects if (w := e.wall_state(model)) is not None), None)
    model.field_max_V_m = max([field_ref] + [f for e in effects if (f := e.max_field_V_m(model)) is not None])
    if make_bin is not None:
        _merge_bins(model, make_bin)
    if model.wall_dlvo:
        _check_wall_dlvo(model)  # one LAMMPS group per atom type: checked on the merged bins
    _cutoffs(model)
    _time_step(model)
    return model


# ---------------------------------------------------------------------------------------------
# DLVO tables


def _pair_state(model, ti, tj):
    S = len(model.classes)
    bi, ci = divmod(ti - 1, S)
    bj, cj = divmod(tj - 1, S)
    return model.bins[bi], model.classes[ci], model.bins[bj], model.classes[cj]


# ---------------------------------------------------------------------------------------------
# state bins


def _bulk_bin(edges, ph0) -> int:
    return int(np.clip(np.searchsorted(edges, ph0, side="right") - 1, 0, len(edges) - 2))


def _merge_bins(model: Model, make_bin) -> None:
    """Merge neighbouring equal bins whose felt potentials agree (epd.deck.state_bins); the callback's edges follow."""
    tol = model.data["numerics"]["state_merge_tolerance_kT"]
    pair_cut, wall_cut = _cutoff_rule(model) if model.pair_effects else (None, None)
    bins, report = merge_state_bins(model.bins, make_bin, [c.radius_m for c in model.classes], model.pair_effects,
                                    model.medium, tol, pair_cut.h_used_m if pair_cut else None, model.wall,
                                    wall_cut.h_used_m if wall_cut else None)
    model.bin_merge = report
    if len(bins) == len(model.bins):
        return
    model.bins = bins
    # the callback (epd.effects.electrolysis.StateHandler) types particles by these edges
    model.bin_edges = np.array([b.ph_lo for b in bins] + [bins[-1].ph_hi])
    model.bulk_bin = _bulk_bin(model.bin_edges, model.data["suspension"]["ph0"])
