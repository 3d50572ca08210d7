"""LAMMPS decks from scenes (deck side of docs/deck_run_interface.md).

``build_deck(scene) -> Deck`` turns a validated :class:`epd.scene.Scene` into a readable LAMMPS input
(``units micro``) plus its files (particles.data, DLVO tables) and, when the scene has
``electrolysis``, a :class:`CallbackSpec` whose handlers the run driver calls every N steps.

Deck layout (fixed order): header (what it does, effects, time step and its limits, contact softening,
tables and their measured errors), variables (every number is a named ``variable``), settings,
particles, force model (one section per effect, registry order), fixes (integrator, domain walls,
enforce2d), output, run.

Per-particle state: state bins
------------------------------
A particle's DLVO interaction depends on its local pH (zeta) and ionic strength (kappa). The pH range
the run can reach (``epd.physics.electrochem.ph_range`` over the box height and the duration, plus
the bulk pH0) is split into K = ``numerics.state_bins`` equal pH bins; each bin carries
(pH centre, zeta(pH centre), kappa at that pH along the model's own history). One LAMMPS atom type
per (bin, size class), one ``pair_style table`` section per type pair built from both particles'
(zeta, kappa) (kappa of a mixed pair: the mean), and the callback reassigns types. Why this design:
the pair force then costs what a plain tabulated pair costs (no per-pair Python, no per-step
re-tabulation), the per-pair interaction uses *both* particles' states, and K is an explicit accuracy
knob (the zeta/kappa error is at most half a bin width in pH). The drift charge is not binned: the
callback sets each particle's q from its exact local mobility and field. Without electrolysis K = 1
(the bulk state).

Time step
---------
At build time dt is checked against the limits of the stiffest interaction (reported in the header):
overdamped contact gamma/k_Hertz and DLVO restoring stiffness gamma/k (only a *restoring* slope,
-dF/dh > 0, limits the stability of explicit steps; the attractive vdW slope only accelerates a fall
into contact, where the Hertz limit applies); inertial sqrt(m/k) and 2 m/gamma; with thermal noise
and DLVO, the well resolution sqrt(2 D dt) <= 1/(10 kappa_max). The Hertz stiffness is taken at the
overlap where the Hertz force balances the largest compressive load: the drift/gravity push plus,
when the primary minimum is reachable (no barrier above 15 kT that the push cannot overcome), the
deepest DLVO attraction. ``dt_s: auto`` takes ``dt_safety`` x the smallest limit. A larger ``dt_s`` is refused
with the limit and a suggested step, unless ``numerics.allow_unstable_dt`` (then Deck.warnings, the header and
run.json say so). The Hertz overlap under that load must stay within numerics.table_inner_overlap / 3 of the
contact distance (the tables' reach; for the electrode tables 2 x that of the radius): a contact softened below
the DLVO attraction is refused at build (naming the softening that works) instead of stopping LAMMPS mid-run
with "Pair distance < table inner cutoff" the first time two particles coagulate.

Cutoffs (epd.pair_potential): every pair table ends at one gap h_cut, the smallest beyond which the work of the
omitted forces stays below numerics.cutoff_tolerance_kT (default 0.05 kT) for every pair of states; the wall tables
likewise from the sphere-plate terms. When numerics.max_cutoff_nm prevents it (pure water: 1/kappa ~ 1 um) the
deck warns (header, Deck.warnings, run.json) with the energy lost and the cap that would remove it; the cap itself
is kept (raising it is a cost decision). The header and ``table_report["felt_landscapes"]`` give, per pair of
state bins, the landscape the particles feel (the tabulated force integrated inward from the cutoff).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import __version__
from . import lammps_units as U
from .constants import K_B
from .contract import (CALLBACK_FIX, DATA_FILE, DECK_FILE, DUMP_COLUMNS, DUMP_FILE, DUMP_ID, STATE_COLUMNS,
                       TABLE_FILE, TABLE_FILE_FAR, WALL_TABLE_FILE, WALL_TABLE_FILE_FAR)
from .effects import REGISTRY, Effect, make_effect
from .pair_potential import (Cutoff, FeltLandscape, Medium, ParticleState, WallState, cutoff_gap, felt_landscape,
                             pair_potential, sum_pair_terms, sum_wall_terms, wall_potential)
from .errors import InputError
from .physics import contact, dlvo, electrochem, mobility
from .physics.zeta import ZetaCurve
from .scene import Scene, region_height_um
from .tables import PairSpec, tabulate_pairs, table_file_text

MAX_GROUPS = 32  # LAMMPS' limit on groups (all, size classes, electrode groups)
WELL_RESOLUTION = 0.1  # sqrt(2 D dt) <= this / kappa
BARRIER_KT = 15.0
PLACEMENT_TRIES = 20000  # random sequential placement gives up after this many misses for one particle
OVERLAP_MARGIN = 3.0  # the tables reach this many times the Hertz overlap under the largest load


@dataclass(frozen=True)
class CallbackSpec:
    """The Python part of the time loop: ``fix <fix_id> external pf/callback <every> 1`` and its handlers."""

    fix_id: str
    every: int
    handlers: tuple[Callable, ...]


@dataclass(frozen=True)
class SizeClass:
    index: int  # 1-based
    radius_m: float
    fraction: float
    gamma: float  # kg/s
    mass: float  # kg
    D: float  # noqa: N815 - m^2/s

    @property
    def group(self) -> str:
        return f"size_{self.index}"


@dataclass(frozen=True)
class StateBin:
    index: int  # 0-based
    ph_lo: float
    ph_hi: float
    ph: float
    zeta_V: float  # noqa: N815
    kappa_per_m: float


@dataclass(frozen=True)
class Deck:
    """A generated deck. ``setup`` is every command before the first ``run``; see docs/deck_run_interface.md."""

    scene: Scene
    setup: str
    files: Mapping[str, str]
    n_steps: int
    dt_s: float
    dump_every: int
    restart_every: int
    thermo_every: int
    callback: CallbackSpec | None
    seed: int = 0
    dt_limit_s: float = math.inf
    dt_limits: Mapping[str, float] = field(default_factory=dict)
    interaction: Mapping[str, float] = field(default_factory=dict)
    table_report: Mapping[str, object] = field(default_factory=dict)
    warnings: tuple = ()  # one-line warnings (also in the deck header and run.json)
    wall_report: Mapping[str, object] = field(default_factory=dict)  # electrode sphere-plate tables
    _model: object = field(default=None, repr=False, compare=False)

    def text(self) -> str:
        """in.lammps: setup + the run section."""
        return self.setup + _banner("run") + "\n".join(
            ["# the run driver (epd run) runs the same steps in chunks, writing restart/restart.<step>.bin",
             "run ${n_steps}", ""])

    def resume_setup(self, restart_file: str) -> str:
        """Commands that continue from ``restart_file`` (read_restart + everything a restart does not store)."""
        m = re.search(r"(\d+)", Path(restart_file).name)
        return _render(self._model, resume=restart_file, resume_step=int(m.group(1)) if m else 1)[0]

    def write(self, folder) -> Path:
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        for name, text in self.files.items():
            (folder / name).write_text(text)
        p = folder / DECK_FILE
        p.write_text(self.text())
        return p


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
    field_ref_V_m: float  # noqa: N815
    young_used_Pa: float  # noqa: N815
    tables: list = field(default_factory=list)
    table_n: list = field(default_factory=list)
    table_pairs: list = field(default_factory=list)  # (i, j, keyword, r_cut_um, r_split_um)
    table_report: dict = field(default_factory=dict)
    positions_um: np.ndarray | None = None
    particle_class: np.ndarray | None = None
    dt_s: float = 0.0
    dt_limits: dict = field(default_factory=dict)
    dt_notes: list = field(default_factory=list)
    contact_overlap_frac: float = 0.0  # Hertz overlap under the largest load / contact distance (pairs)
    wall_overlap_frac: float = 0.0  # Hertz overlap under the largest wall load / radius
    wall_tables: list = field(default_factory=list)  # per type: {"type", "class", "segments": [(kw, r, e, f)], ...}
    wall_n: list = field(default_factory=list)
    wall_report: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)
    n_steps: int = 0
    every: dict = field(default_factory=dict)
    pair_effects: list = field(default_factory=list)  # effects with pair (and wall) terms, registry order
    medium: Medium | None = None
    pair_cutoff: Cutoff | None = None
    wall_cutoff: Cutoff | None = None

    @property
    def wall_dlvo(self) -> bool:
        return "electrode" in self.names and bool(self.scene.effect_parameters("electrode")["dlvo"])

    @property
    def has_tables(self) -> bool:
        return bool(self.pair_effects)

    def particle_state(self, t: int) -> ParticleState:
        """State (radius, zeta, kappa) of atom type t."""
        b, c = divmod(t - 1, len(self.classes))
        return ParticleState(self.classes[c].radius_m, self.bins[b].zeta_V, self.bins[b].kappa_per_m)

    def pair_terms(self, ti: int, tj: int):
        return sum_pair_terms(self.pair_effects, self.particle_state(ti), self.particle_state(tj), self.medium)

    def wall_state(self) -> WallState:
        zw, H = _wall_params(self)
        return WallState(zw, H)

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

    def bulk_drift_charge(self, c: SizeClass) -> float:
        zeta = self.bins[self.bulk_bin].zeta_V
        s = self.data["suspension"]
        mu = float(mobility.electrophoretic_mobility(zeta, self.bulk_kappa, c.radius_m, s["viscosity_Pa_s"],
                                                     s["eps_r"]))
        if self.field_ref_V_m == 0:
            return 0.0
        return float(U.efield_charge_to_lammps(c.gamma * mu * self.field_ref_V_m, self.field_ref_lammps))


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
    profile = scene.effect_parameters("electrolysis")["profile"] if "electrolysis" in names else "linear"
    cond = _wrap_conditions(data, profile)
    bulk = electrochem.local_state(cond, 0.0, 0.0)
    bulk_kappa = float(bulk.kappa_per_m)
    ph0 = s["ph0"]
    duration = data["process"]["duration_s"]
    height_m = data["domain"]["size_um"][1] * 1e-6
    if "electrolysis" in names:
        lo, hi = electrochem.ph_range(cond, duration, x_max_m=height_m)
        lo, hi = min(lo, ph0), max(hi, ph0)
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
    else:
        edges = np.array([ph0 - 0.5, ph0 + 0.5])
        centres, kap_c = np.array([ph0]), np.array([bulk_kappa])
    bins = [StateBin(i, float(edges[i]), float(edges[i + 1]), float(centres[i]), float(zeta_curve(centres[i])),
                     float(kap_c[i])) for i in range(len(centres))]
    bulk_bin = int(np.clip(np.searchsorted(edges, ph0, side="right") - 1, 0, len(bins) - 1))
    # reference field: |E| = j/sigma of the bulk, or the drift effect's field
    field_ref = float(bulk.field_V_m)
    if "drift" in names:
        fpar = scene.effect_parameters("drift")["field_V_m"]
        if fpar != "auto":
            field_ref = float(fpar)
        elif not field_ref > 0:
            raise InputError("process.current_density_mA_cm2", data["process"]["current_density_mA_cm2"],
                             "> 0 for effect drift with field_V_m: auto (or give effects.drift.field_V_m)")
    if not math.isfinite(field_ref):
        field_ref = 0.0
    young = data["particles"]["young_GPa"] * 1e9 * num["contact_softening"]
    model = Model(scene, data, names, data["integrator"], data["domain"]["dimension"], classes, bins, edges,
                  bulk_bin, bulk_kappa, cond, zeta_curve, field_ref, young)
    model.pair_effects = [e for e in (make_effect(n, scene.effect_parameters(n)) for n in REGISTRY if n in names)
                          if type(e).pair_terms is not Effect.pair_terms]
    model.medium = Medium(data["particles"]["hamaker_J"], s["eps_r"], T, num["h_min_nm"] * 1e-9)
    if model.wall_dlvo:
        _check_wall_dlvo(model)
    _cutoffs(model)
    _time_step(model)
    _build_tables(model)
    if model.wall_dlvo:
        _build_wall_tables(model)
    _place(model)
    return model


# ---------------------------------------------------------------------------------------------
# DLVO tables


def _pair_state(model, ti, tj):
    S = len(model.classes)
    bi, ci = divmod(ti - 1, S)
    bj, cj = divmod(tj - 1, S)
    return model.bins[bi], model.classes[ci], model.bins[bj], model.classes[cj]


def _pair_functions(model, ti, tj):
    """Force (1e-9 N) and energy (1e-15 J) of type pair (ti, tj) as functions of r (um): the sum of the pair terms.

    The terms hold the force below h_min (energy continued linearly): one kink, at contact + h_min.
    """
    a_sum = model.classes[(ti - 1) % len(model.classes)].radius_m + model.classes[(tj - 1) % len(model.classes)].radius_m
    pot = pair_potential(model.pair_effects, model.particle_state(ti), model.particle_state(tj), model.medium, None)

    def force(r_um):
        return U.force_to_lammps(pot.ideal_force(np.asarray(r_um, dtype=float) * 1e-6 - a_sum))

    def energy(r_um):
        return U.energy_to_lammps(pot.ideal_energy(np.asarray(r_um, dtype=float) * 1e-6 - a_sum))

    return force, energy


def _cutoffs(model: Model) -> None:
    """Table cutoffs from the cutoff rule (epd.pair_potential.cutoff_gap) over every type pair (and wall type)."""
    if not model.pair_effects:
        return
    num = model.data["numerics"]
    kT = model.medium.kT
    tol, cap, hmin = num["cutoff_tolerance_kT"] * kT, num["max_cutoff_nm"] * 1e-9, model.medium.h_min_m
    types = range(1, model.n_types + 1)
    model.pair_cutoff = cutoff_gap([model.pair_terms(ti, tj) for ti in types for tj in types if tj >= ti], hmin,
                                   tol, cap)
    if model.wall_dlvo:
        model.wall_cutoff = cutoff_gap([model.wall_terms(t) for t in types], hmin, tol, cap)
    for what, c in (("pair", model.pair_cutoff), ("electrode wall", model.wall_cutoff)):
        if c is not None and c.capped:
            model.warnings.append(
                f"{what.upper()} TABLES TRUNCATED: numerics.max_cutoff_nm = {num['max_cutoff_nm']:g} nm caps the "
                f"{what} tables where the omitted forces still carry {c.omitted_J / kT:.3g} kT (> "
                f"numerics.cutoff_tolerance_kT = {num['cutoff_tolerance_kT']:g} kT); the particles feel a potential "
                f"shifted by up to that much; max_cutoff_nm >= {c.h_wanted_m * 1e9:.5g} nm removes the truncation")


def table_range_um(model, ci, cj):
    """(r_inner, r_cut, r_split or None, r_kink) in um for size classes ci, cj (1-based)."""
    num = model.data["numerics"]
    a1, a2 = model.classes[ci - 1].radius_m, model.classes[cj - 1].radius_m
    contact_um = (a1 + a2) * 1e6
    h_cut = model.pair_cutoff.h_used_m
    r_cut = round(contact_um + h_cut * 1e6, 6)
    r_inner = round(contact_um * (1.0 - num["table_inner_overlap"]), 6)
    hmin_um = num["h_min_nm"] * 1e-3
    kink = contact_um + hmin_um
    # near segment: the steep 1/h^2 region of vdW (and a short-ranged EDL) from the deepest overlap to
    # 20 h_min; far segment: everything beyond (smooth on the scale of h and 1/kappa)
    h_split = 20.0 * hmin_um
    r_split = round(contact_um + h_split, 6)
    if r_split > contact_um + 0.5 * (r_cut - contact_um):
        r_split = None
    return r_inner, r_cut, r_split, kink


def force_floor_lammps(model, fmax_lammps: float = 0.0) -> float:
    """|F| floor of the relative table error (LAMMPS force units).

    max(1e-3 x the largest |F| of any table at h >= h_min, 0.01 kT kappa_max): near the barrier the
    total force crosses zero between a vdW and an EDL force that are each orders of magnitude larger,
    so a relative error of the total is meaningless there; below the floor errors count as absolute
    (tolerance x floor, e.g. 1e-4 x 1.6e-11 N = 1.6e-15 N for the paper's particles, far below kT kappa).
    """
    T = model.data["suspension"]["temperature_K"]
    kmax = max(b.kappa_per_m for b in model.bins)
    return float(max(1e-3 * fmax_lammps, U.force_to_lammps(0.01 * K_B * T * kmax)))


def _build_tables(model: Model) -> None:
    if not model.has_tables:
        return
    num = model.data["numerics"]
    S = len(model.classes)
    hmin_um = num["h_min_nm"] * 1e-3
    fmax = 0.0
    for ti in range(1, model.n_types + 1):
        for tj in range(ti, model.n_types + 1):
            ci, cj = (ti - 1) % S + 1, (tj - 1) % S + 1
            r_in, r_cut, _, _ = table_range_um(model, ci, cj)
            a_sum = (model.classes[ci - 1].radius_m + model.classes[cj - 1].radius_m) * 1e6
            r = a_sum + hmin_um + np.geomspace(1e-7, r_cut - a_sum - hmin_um, 2000) - 1e-7
            fmax = max(fmax, float(np.max(np.abs(_pair_functions(model, ti, tj)[0](r)))))
    floor = force_floor_lammps(model, fmax)
    specs, pairs = [], []
    split_any = []
    for ti in range(1, model.n_types + 1):
        for tj in range(ti, model.n_types + 1):
            ci, cj = (ti - 1) % S + 1, (tj - 1) % S + 1
            split_any.append(table_range_um(model, ci, cj)[2] is not None)
    use_split = all(split_any)
    for ti in range(1, model.n_types + 1):
        for tj in range(ti, model.n_types + 1):
            ci, cj = (ti - 1) % S + 1, (tj - 1) % S + 1
            r_in, r_cut, r_split, kink = table_range_um(model, ci, cj)
            f, e = _pair_functions(model, ti, tj)
            kw = f"DLVO_{ti}_{tj}"
            specs.append(PairSpec(kw, f, e, r_in, r_cut, r_split=r_split if use_split else None, force_floor=floor,
                                  r_kink=kink))
            pairs.append((ti, tj, kw, r_cut, r_split if use_split else None))
    tables, n_levels = tabulate_pairs(specs, rel_tol=num["table_tolerance"], n_max=num["table_max_points"])
    model.tables, model.table_n, model.table_pairs = tables, n_levels, pairs
    worst = max(t.max_rel_force_error for t in tables)
    for t in tables:
        for s in t.segments:
            if not (np.all(np.isfinite(s.energy)) and np.all(np.isfinite(s.force))):
                raise InputError("numerics", t.keyword, "finite table values (check h_min_nm and the cutoffs)")
    model.table_report = {"n_tables": len(tables), "points": list(n_levels), "split": use_split,
                          "max_rel_force_error": worst, "force_floor_N": float(U.force_from_lammps(floor)),
                          "tolerance": num["table_tolerance"]}
    model.table_report["bytes"] = sum(len(t.encode()) for t in _table_files(model).values())
    _felt_report(model)


def _felt_report(model: Model) -> None:
    """Cutoff and felt landscape of every pair of state bins (and size classes) into table_report."""
    num, kT = model.data["numerics"], model.medium.kT
    c = model.pair_cutoff
    lands = []
    S = len(model.classes)
    for ti in range(1, model.n_types + 1):
        for tj in range(ti, model.n_types + 1):
            land = felt_landscape(model.felt_pair(ti, tj), kT)
            (bi, ci), (bj, cj) = divmod(ti - 1, S), divmod(tj - 1, S)
            lands.append({"types": [ti, tj], "bins": [bi, bj], "size_classes": [ci + 1, cj + 1], **land.to_dict(),
                          "summary": land.summary()})
    model.table_report.update({
        "cutoff_h_nm": c.h_used_m * 1e9, "cutoff_wanted_h_nm": c.h_wanted_m * 1e9,
        "cutoff_tolerance_kT": num["cutoff_tolerance_kT"], "omitted_kT": c.omitted_J / kT,
        "truncated": c.capped, "felt_landscapes": lands,
        "cutoff_note": (f"cutoff rule: tables end {c.h_used_m * 1e9:.4g} nm beyond contact, where the omitted work "
                        f"is {c.omitted_J / kT:.3g} kT (tolerance numerics.cutoff_tolerance_kT = "
                        f"{num['cutoff_tolerance_kT']:g} kT" + (f"; CAPPED, the rule wants {c.h_wanted_m * 1e9:.5g} nm"
                                                                if c.capped else "") + ")")})


def felt_landscapes(model: Model) -> list[FeltLandscape]:
    """Felt landscapes of every type pair (ti <= tj), in table order."""
    return [felt_landscape(model.felt_pair(ti, tj), model.medium.kT)
            for ti in range(1, model.n_types + 1) for tj in range(ti, model.n_types + 1)]


def _table_files(model) -> dict[str, str]:
    if not model.tables:
        return {}
    hdr = (f"DLVO pair tables of scene {model.scene.name} (epd {__version__}); units micro: r um, E 1e-15 J, "
           f"F 1e-9 N\nworst relative force error {model.table_report['max_rel_force_error']:.3e} "
           f"(floor {model.table_report['force_floor_N']:.3e} N)")
    files = {TABLE_FILE: table_file_text(model.tables, 0, hdr)}
    if model.table_report["split"]:
        files[TABLE_FILE_FAR] = table_file_text(model.tables, 1, hdr + "\nfar segments (hybrid/overlay)")
    return files


# ---------------------------------------------------------------------------------------------
# electrode: sphere-plate DLVO as fix wall/table
#
# Why this design: the wall force depends on the particle's state (zeta, kappa) and radius, which change per
# particle as the callback reassigns types. LAMMPS' wall fixes act on a group with one table, so the deck writes
# one table per atom type (state bin x size class, exactly the states the pair tables use) and one group per
# type. With electrolysis the groups are dynamic, ``group wall_tN dynamic all property i_wall_N``: the callback
# sets the integer flags i_wall_N = (type == N) together with the type, and LAMMPS refreshes the membership at
# the start of every step from the flags (a loop over local atoms: no formula is parsed per step, unlike
# ``dynamic ... var`` or ``fix addforce`` with an atom-style variable, which cost ~35 us/step for 60 atoms, 4x the
# whole step). The new state acts on the wall from the next step, as on the pairs; the flags are fix
# property/atom values, so the driver's rewind at chunk boundaries and restarts restore them with the types.
# Tables are uniform in r (fix wall/table splines the file onto N points evenly spaced between its first and
# last distance; written with that N and spacing the spline returns the file values at the knots, and LAMMPS
# interpolates linearly between them), split into near and far tables (two fixes per type, summed) like the
# pairs, with the kinks (contact + h_min, the split) on knots; N grows until the worst relative force error
# between knots meets numerics.table_tolerance (|F| floored like the pairs).


def _wall_params(model) -> tuple[float, float]:
    """(zeta of the cathode in V, Hamaker constant in J)."""
    p = model.scene.effect_parameters("electrode")
    H = model.data["particles"]["hamaker_J"] if p["hamaker_J"] == "auto" else float(p["hamaker_J"])
    return p["zeta_mV"] * 1e-3, H


def _check_wall_dlvo(model) -> None:
    names = model.names
    if "contact" not in names:
        raise InputError("effects.electrode.dlvo", True, "false, or add effect contact: the Hertz wall contact "
                         "holds particles against the sphere-plate attraction (without it they sink into the cathode)")
    if not model.pair_effects:
        raise InputError("effects.electrode.dlvo", True, "false, or add effect van_der_waals and/or double_layer "
                         "(the sphere-plate terms follow the pair terms the scene has)")
    n_groups = 1 + len(model.classes) + model.n_types
    if n_groups > MAX_GROUPS:
        raise InputError("numerics.state_bins", model.data["numerics"]["state_bins"],
                         f"<= {(MAX_GROUPS - 1 - len(model.classes)) // len(model.classes)} with effects.electrode.dlvo "
                         f"and {len(model.classes)} size classes: one LAMMPS group per atom type, LAMMPS allows "
                         f"{MAX_GROUPS} groups")


def _wall_functions(model, t):
    """Force (1e-9 N, + = away from the cathode) and energy (1e-15 J) of atom type t vs centre distance y (um).

    The sum of the effects' sphere-plate terms, held below h_min like the pairs.
    """
    a = model.classes[(t - 1) % len(model.classes)].radius_m
    pot = wall_potential(model.pair_effects, model.particle_state(t), model.wall_state(), model.medium, None)
    force_N, energy_J = pot.ideal_force, pot.ideal_energy  # noqa: N806

    def force(y_um):
        return U.force_to_lammps(force_N(np.asarray(y_um, dtype=float) * 1e-6 - a))

    def energy(y_um):
        return U.energy_to_lammps(energy_J(np.asarray(y_um, dtype=float) * 1e-6 - a))

    return force, energy, force_N, energy_J


def wall_range_um(model, c) -> tuple[float, float, float | None, float]:
    """(y_inner, y_cut, y_split or None, y_kink) in um for size class c (1-based): centre distance from y = 0."""
    num = model.data["numerics"]
    a_um = model.classes[c - 1].radius_m * 1e6
    h_cut = model.wall_cutoff.h_used_m * 1e6  # the cutoff rule on the sphere-plate terms
    y_cut = round(a_um + h_cut, 6)
    y_in = round(a_um * (1.0 - 2.0 * num["table_inner_overlap"]), 6)
    hmin_um = num["h_min_nm"] * 1e-3
    y_split = round(a_um + 20.0 * hmin_um, 6)
    if y_split > a_um + 0.5 * h_cut:
        y_split = None
    return y_in, y_cut, y_split, a_um + hmin_um


def _wall_stiffness(model, push) -> tuple[float, float, bool]:
    """(max restoring stiffness N/m, max attraction N, primary minimum at the wall reachable) over all types."""
    T = model.data["suspension"]["temperature_K"]
    hmin = model.data["numerics"]["h_min_nm"] * 1e-9
    kmax = fatt = 0.0
    reachable = False
    for t in range(1, model.n_types + 1):
        c = (t - 1) % len(model.classes) + 1
        a = model.classes[c - 1].radius_m
        y_cut = wall_range_um(model, c)[1]
        h = hmin + np.geomspace(1e-12, y_cut * 1e-6 - a - hmin, 6000) - 1e-12
        _, _, force_N, energy_J = _wall_functions(model, t)
        f = force_N(h)
        kmax = max(kmax, float(np.max(-np.gradient(f, h))))
        fatt = max(fatt, float(np.max(-f)))
        barrier = float(np.max(energy_J(h))) / (K_B * T)
        if barrier <= BARRIER_KT or float(np.max(f)) <= push:
            reachable = True
    return max(kmax, 0.0), fatt, reachable


def _aligned_knots(lo0: float, hi: float, n: int, kink: float | None) -> np.ndarray:
    """n knots evenly spaced, ending at hi, starting at or below lo0, with ``kink`` on a knot."""
    if kink is None or not lo0 < kink < hi:
        return np.linspace(lo0, hi, n)
    k = min(max(int(math.ceil((n - 1) * (kink - lo0) / (hi - lo0))), 1), n - 2)
    dr = (hi - kink) / (n - 1 - k)
    r = kink + dr * (np.arange(n) - k)
    r[-1] = hi
    return r


def _wall_segments(model, t):
    """[(suffix, lo, hi, kink, force_fn, energy_fn)] of type t: near + far (split) or one segment."""
    c = (t - 1) % len(model.classes) + 1
    lo, hi, rs, kink = wall_range_um(model, c)
    F, E, _, _ = _wall_functions(model, t)
    if rs is None:
        return [("", lo, hi, kink, F, E)]
    f_s, e_s = float(F(np.array([rs]))[0]), float(E(np.array([rs]))[0])

    def far_f(r):
        return F(np.maximum(r, rs))

    def far_e(r):
        r = np.asarray(r, dtype=float)
        return np.where(r >= rs, E(np.maximum(r, rs)), e_s + f_s * (rs - r))

    def near_f(r):
        return np.where(np.asarray(r) < rs, F(np.minimum(r, rs)) - f_s, 0.0)

    def near_e(r):
        return np.where(np.asarray(r) < rs, E(np.minimum(r, rs)) - far_e(r), 0.0)

    return [("NEAR", lo, rs, kink, near_f, near_e), ("FAR", lo, hi, rs, far_f, far_e)]


def _wall_error(lo, hi, n, kink, fn, f_total, floor) -> float:
    r = _aligned_knots(lo, hi, n, kink)
    fk = fn(r)
    frac = np.array([0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875])
    p = (r[:-1, None] + (r[1:] - r[:-1])[:, None] * frac[None, :]).ravel()
    approx = np.interp(p, r, fk)
    return float(np.max(np.abs(approx - fn(p)) / np.maximum(np.abs(f_total(p)), floor)))


def _build_wall_tables(model: Model) -> None:
    num = model.data["numerics"]
    tol, n_max = num["table_tolerance"], num["table_max_points"]
    segs = {t: _wall_segments(model, t) for t in range(1, model.n_types + 1)}
    totals = {t: _wall_functions(model, t)[0] for t in segs}
    fmax = 0.0
    for t in segs:
        c = (t - 1) % len(model.classes) + 1
        lo, hi, _, kink = wall_range_um(model, c)
        fmax = max(fmax, float(np.max(np.abs(totals[t](np.linspace(kink, hi, 2000))))))
    floor = force_floor_lammps(model, fmax)
    levels = len(next(iter(segs.values())))
    n_level = []
    for lev in range(levels):
        def worst(n, lev=lev):
            return max(_wall_error(s[lev][1], s[lev][2], n, s[lev][3], s[lev][4], totals[t], floor)
                       for t, s in segs.items())
        n_lo, n = None, 101
        while worst(n) > tol / levels:
            if n >= n_max:
                raise InputError("numerics.table_tolerance", tol, f"needs more than {n_max} electrode table points "
                                 "(raise numerics.table_max_points or loosen the tolerance)")
            n_lo, n = n, min(n_max, int(n * 1.5) | 1)
        while n_lo is not None and n - n_lo > max(2, n // 33):
            mid = (n_lo + n) // 2
            if worst(mid) <= tol / levels:
                n = mid
            else:
                n_lo = mid
        n_level.append(n)
    tables, err = [], 0.0
    for t, s in segs.items():
        out = []
        for (suffix, lo, hi, kink, fn, en), n in zip(s, n_level, strict=True):
            r = _aligned_knots(lo, hi, n, kink)
            out.append((f"WALL_{t}" + (f"_{suffix}" if suffix else ""), r, en(r), fn(r), hi))
        # the summed segments against the total force
        c = (t - 1) % len(model.classes) + 1
        lo, hi, _, _ = wall_range_um(model, c)
        p = np.linspace(max(seg[1][0] for seg in out), hi, 20001)[:-1]
        approx = sum(np.interp(p, seg[1], seg[3], right=0.0) * (p < seg[4]) for seg in out)
        err = max(err, float(np.max(np.abs(approx - totals[t](p)) / np.maximum(np.abs(totals[t](p)), floor))))
        tables.append({"type": t, "class": c, "segments": out})
    model.wall_tables, model.wall_n = tables, n_level
    zw, H = _wall_params(model)
    model.wall_report = {"n_tables": len(tables), "points": list(n_level), "split": levels == 2,
                         "max_rel_force_error": err, "force_floor_N": float(U.force_from_lammps(floor)),
                         "tolerance": tol, "zeta_wall_V": zw, "hamaker_J": H}
    model.wall_report["bytes"] = sum(len(v.encode()) for v in _wall_table_files(model).values())
    c, kT, S = model.wall_cutoff, model.medium.kT, len(model.classes)
    lands = []
    for t in range(1, model.n_types + 1):
        land = felt_landscape(model.felt_wall(t), kT)
        lands.append({"type": t, "bin": (t - 1) // S, "size_class": (t - 1) % S + 1, **land.to_dict(),
                      "summary": land.summary()})
    model.wall_report.update({
        "cutoff_h_nm": c.h_used_m * 1e9, "cutoff_wanted_h_nm": c.h_wanted_m * 1e9, "omitted_kT": c.omitted_J / kT,
        "truncated": c.capped, "felt_landscapes": lands,
        "cutoff_note": (f"electrode tables end {c.h_used_m * 1e9:.4g} nm from the cathode (omitted work "
                        f"{c.omitted_J / kT:.3g} kT); felt sphere-plate landscapes per atom type:")})


def _wall_table_files(model) -> dict[str, str]:
    if not model.wall_tables:
        return {}
    files = {}
    for lev, name in enumerate([WALL_TABLE_FILE, WALL_TABLE_FILE_FAR][:len(model.wall_n)]):
        out = [f"# sphere-plate DLVO tables (fix wall/table) of scene {model.scene.name} (epd {__version__}); units "
               "micro: centre distance from the cathode y um, E 1e-15 J, F 1e-9 N (+ = away from the cathode)",
               f"# worst relative force error {model.wall_report.get('max_rel_force_error', 0.0):.3e}", ""]
        for tab in model.wall_tables:
            kw, r, e, f, _ = tab["segments"][lev]
            out += [kw, f"N {len(r)}", ""]
            out += [f"{i + 1} {ri:.16g} {ei:.16g} {fi:.16g}" for i, (ri, ei, fi) in enumerate(zip(r, e, f, strict=True))]
            out.append("")
        files[name] = "\n".join(out) + "\n"
    return files


# ---------------------------------------------------------------------------------------------
# time step


def _max_restoring_stiffness(model) -> tuple[float, float, float]:
    """(max restoring DLVO stiffness N/m, max attraction N, max repulsion N) over h >= h_min, all pairs."""
    kmax, fatt, frep = 0.0, 0.0, 0.0
    hmin = model.data["numerics"]["h_min_nm"] * 1e-9
    S = len(model.classes)
    for ti in range(1, model.n_types + 1):
        for tj in range(ti, model.n_types + 1):
            ci, cj = (ti - 1) % S + 1, (tj - 1) % S + 1
            r_in, r_cut, _, _ = table_range_um(model, ci, cj)
            a_sum = (model.classes[ci - 1].radius_m + model.classes[cj - 1].radius_m) * 1e6
            h = hmin * 1e6 + np.geomspace(1e-6, r_cut - a_sum - hmin * 1e6, 6000) - 1e-6
            r = a_sum + h
            f = U.force_from_lammps(_pair_functions(model, ti, tj)[0](r))
            dfdh = np.gradient(f, h * 1e-6)
            kmax = max(kmax, float(np.max(-dfdh)))
            fatt = max(fatt, float(np.max(-f)))
            frep = max(frep, float(np.max(f)))
    return max(kmax, 0.0), max(fatt, 0.0), frep



def _round_down_2_digits(x: float) -> float:
    """x rounded *down* to two significant digits (a step never rounds above its limit)."""
    e = math.floor(math.log10(x)) - 1
    return math.floor(x / 10.0**e * (1 + 1e-12)) * 10.0**e

def _time_step(model: Model) -> None:
    d, names = model.data, model.names
    num = d["numerics"]
    T = d["suspension"]["temperature_K"]
    gmin = min(c.gamma for c in model.classes)
    mmin = min(c.mass for c in model.classes)
    amin = min(c.radius_m for c in model.classes)
    limits, notes = {}, []
    push = 0.0
    if "drift" in names:
        zmax = max(abs(b.zeta_V) for b in model.bins)
        kmax_b = max(b.kappa_per_m for b in model.bins)
        field_max = model.field_ref_V_m
        if "electrolysis" in names:
            t = d["process"]["duration_s"] * np.linspace(0, 1, 201) ** 2
            field_max = max(field_max, float(np.max(electrochem.local_state(model.conditions, 0.0, t).field_V_m)))
        amax = max(c.radius_m for c in model.classes)
        push += float(mobility.drift_force(zmax, kmax_b, amax, field_max, d["suspension"]["viscosity_Pa_s"],
                                           d["suspension"]["eps_r"]))
    if "gravity" in names:
        g = model.scene.effect_parameters("gravity")["g_m_s2"]
        drho = abs(d["particles"]["density_kg_m3"] - d["suspension"]["fluid_density_kg_m3"])
        push += max(drho * 4 / 3 * math.pi * c.radius_m**3 * g for c in model.classes)
    k_w, f_att_w, wall_reachable = 0.0, 0.0, False
    if model.wall_dlvo:
        k_w, f_att_w, wall_reachable = _wall_stiffness(model, push)
        if k_w > 0:
            if model.integrator == "brownian":
                limits["overdamped electrode DLVO stiffness gamma/k"] = float(contact.overdamped_dt_limit(gmin, k_w))
            else:
                limits["inertial electrode DLVO sqrt(m/k)"] = float(np.sqrt(mmin / k_w))
    k_dlvo, f_att, f_rep = (0.0, 0.0, 0.0)
    if model.has_tables:
        k_dlvo, f_att, f_rep = _max_restoring_stiffness(model)
        if k_dlvo > 0:
            if model.integrator == "brownian":
                limits["overdamped DLVO restoring stiffness gamma/k"] = float(contact.overdamped_dt_limit(gmin, k_dlvo))
            else:
                limits["inertial DLVO sqrt(m/k)"] = float(np.sqrt(mmin / k_dlvo))
    if "contact" in names:
        reachable = True
        if model.has_tables and f_rep > push:
            reachable = False  # reachable if any state bin has no barrier above BARRIER_KT
            c_min = min(model.classes, key=lambda c: c.radius_m).index
            for bb in model.bins:
                t = model.type_id(bb.index, c_min)
                land = felt_landscape(model.felt_pair(t, t), K_B * T)
                if land.barrier_kT is None or land.barrier_kT <= BARRIER_KT:
                    reachable = True
        load = push + (f_att if reachable else 0.0) + K_B * T / (amin * 1e-2)
        e_star_w = float(contact.effective_modulus(model.young_used_Pa, d["particles"]["poisson"]))
        k_c = 0.0
        load_w = push + (f_att_w if wall_reachable else 0.0) + K_B * T / (amin * 1e-2)
        for R, ld in ([(amin / 2.0, load)] + ([(amin, load_w)] if "electrode" in names else [])):
            delta = float(contact.hertz_overlap_for_force(ld, e_star_w, R))
            k_c = max(k_c, float(contact.hertz_stiffness(delta, e_star_w, R)))
            if R == amin / 2.0:
                model.contact_overlap_frac = delta / (2.0 * amin)
            else:
                model.wall_overlap_frac = delta / amin
        if model.wall_dlvo:
            notes.append(f"electrode: load {load_w:.3e} N"
                         f"{' (+ sphere-plate attraction)' if wall_reachable else ''}, Hertz overlap "
                         f"{100 * model.wall_overlap_frac:.3g} % of the radius")
        notes.append(f"Hertz stiffness {k_c:.3e} N/m at the load {load:.3e} N (push {push:.3e} N"
                     f"{', + DLVO attraction' if reachable else ', primary minimum behind a barrier'}); overlap "
                     f"{100 * model.contact_overlap_frac:.3g} % of the contact distance")
        inner = num["table_inner_overlap"]
        if model.has_tables and OVERLAP_MARGIN * model.contact_overlap_frac > inner:
            # a contact softened below the DLVO attraction sinks deeper than the tables reach: LAMMPS would stop
            # mid-run ("Pair distance < table inner cutoff") the first time two particles coagulate
            need = num["contact_softening"] * (OVERLAP_MARGIN * model.contact_overlap_frac / inner) ** 1.5
            raise InputError("numerics.contact_softening", num["contact_softening"],
                             f">= {need:.2g}: the Hertz overlap under the largest load ({load:.3g} N"
                             f"{', DLVO attraction in the primary minimum' if reachable else ''}) is "
                             f"{100 * model.contact_overlap_frac:.3g} % of the contact distance, deeper than "
                             f"numerics.table_inner_overlap/{OVERLAP_MARGIN:g} = {100 * inner / OVERLAP_MARGIN:.3g} %"
                             f"; stiffen the contact or raise table_inner_overlap to "
                             f">= {OVERLAP_MARGIN * model.contact_overlap_frac:.2g} (more table points)")
        if model.wall_dlvo and OVERLAP_MARGIN * model.wall_overlap_frac > 2.0 * inner:
            need = num["contact_softening"] * (OVERLAP_MARGIN * model.wall_overlap_frac / (2.0 * inner)) ** 1.5
            raise InputError("numerics.contact_softening", num["contact_softening"],
                             f">= {need:.2g}: the Hertz overlap with the cathode under the largest load ({load_w:.3g} N"
                             f"{', sphere-plate DLVO attraction' if wall_reachable else ''}) is "
                             f"{100 * model.wall_overlap_frac:.3g} % of the radius, deeper than the electrode tables "
                             f"reach (2 x numerics.table_inner_overlap/{OVERLAP_MARGIN:g} = "
                             f"{200 * inner / OVERLAP_MARGIN:.3g} %); stiffen the contact or raise table_inner_overlap "
                             f"to >= {OVERLAP_MARGIN * model.wall_overlap_frac / 2:.2g}")
        if model.integrator == "brownian":
            limits["overdamped contact gamma/k_Hertz"] = float(contact.overdamped_dt_limit(gmin, k_c))
        else:
            limits["inertial contact sqrt(m/k_Hertz)"] = float(np.sqrt(mmin / k_c))
    if model.integrator == "dem" and ("drag" in names):
        limits["inertial drag 2m/gamma"] = 2.0 * mmin / max(c.gamma for c in model.classes)
    if "brownian" in names and model.has_tables:
        kmax = max(b.kappa_per_m for b in model.bins)
        dmax = max(c.D for c in model.classes)
        limits["DLVO well resolution sqrt(2 D dt) <= 0.1/kappa"] = (WELL_RESOLUTION / kmax) ** 2 / (2.0 * dmax)
    limit = min(limits.values()) if limits else math.inf
    dt = num["dt_s"]
    if dt == "auto":
        if not math.isfinite(limit):
            dt = 1e-6
            notes.append("no stiff interaction: auto dt = 1e-6 s")
        else:
            dt = _round_down_2_digits(num["dt_safety"] * limit)
    elif dt > limit:
        which = min(limits, key=limits.get)
        suggest = _round_down_2_digits(num["dt_safety"] * limit)
        if not num["allow_unstable_dt"]:
            raise InputError("numerics.dt_s", dt, f"<= {limit:.3g} s ({which}); try dt_s: {suggest:g} or 'auto' "
                             "(or soften contacts with numerics.contact_softening)")
        model.warnings.append(f"UNSTABLE TIME STEP (numerics.allow_unstable_dt): dt = {dt:.3g} s is {dt / limit:.3g} x "
                              f"the limit {limit:.3g} s ({which}); expect the run to stop; stable: dt_s {suggest:g}")
    model.dt_s, model.dt_limits, model.dt_notes = float(dt), limits, notes
    duration = d["process"]["duration_s"]
    model.n_steps = max(1, int(math.ceil(duration / dt - 1e-9)))
    out = d["outputs"]

    def every(key):
        return max(1, min(model.n_steps, int(round(out[key] / dt))))

    model.every = {"dump": every("dump_interval_s"), "restart": every("restart_interval_s"),
                   "thermo": every("thermo_interval_s")}


# ---------------------------------------------------------------------------------------------
# initial positions


def _gap_beyond_barrier_um(model: Model) -> float:
    """Smallest surface gap (um) that keeps randomly placed pairs outside the bulk DLVO barrier.

    A pair placed inside the barrier falls straight into the primary minimum; the time step of a
    scene whose primary minimum is behind a barrier (``_time_step``) is not made for that contact
    (the run would stop on its first step). Placement therefore starts pairs 25 % beyond the barrier
    position when the bulk state has a barrier above BARRIER_KT, and the deck header says so.
    """
    if not model.has_tables or model.data["particles"]["positions_um"] is not None:
        return 0.0
    d = model.data
    t = model.type_id(model.bulk_bin, min(model.classes, key=lambda c: c.radius_m).index)
    land = felt_landscape(model.felt_pair(t, t), model.medium.kT)
    if land.barrier_kT is None or land.barrier_kT <= BARRIER_KT:
        return 0.0
    gap_um = 1.25 * land.barrier_h_m * 1e6
    if gap_um > d["numerics"]["min_gap_nm"] * 1e-3:
        model.dt_notes.append(f"placement: smallest initial gap {gap_um * 1e3:.3g} nm = 1.25 x the bulk barrier position "
                              f"(numerics.min_gap_nm {d['numerics']['min_gap_nm']:g} nm would start pairs inside it)")
    return gap_um


def _place(model: Model) -> None:
    d = model.data
    dim = model.dim
    size = d["domain"]["size_um"]
    radii_um = np.array([c.radius_m * 1e6 for c in model.classes])
    n = d["particles"]["count"]
    gap = d["numerics"]["min_gap_nm"] * 1e-3
    gap = max(gap, _gap_beyond_barrier_um(model))
    rng = np.random.default_rng(d["numerics"]["seed"])
    if d["particles"]["positions_um"] is not None:
        pos = np.array(d["particles"]["positions_um"], dtype=float)
        if dim == 2:
            pos = np.column_stack([pos, np.zeros(len(pos))])
        cls = np.zeros(n, dtype=int)
        a = radii_um[0]
        for i in range(n):
            dv = pos[:i] - pos[i]
            dv[:, 0] -= size[0] * np.round(dv[:, 0] / size[0])
            if dim == 3:
                dv[:, 2] -= size[2] * np.round(dv[:, 2] / size[2])
            dist = np.sqrt((dv**2).sum(axis=1))
            if np.any(dist < 2 * a):
                j = int(np.argmin(dist))
                raise InputError(f"particles.positions_um[{i}]", pos[i, :dim].tolist(),
                                 f"no overlap: centre distance to particle {j} is {dist[j]:.6g} um, must be >= "
                                 f"{2 * a:.6g} um (overlapping initial particles are refused)")
        model.positions_um, model.particle_class = pos, cls
        return
    fr = np.array([c.fraction for c in model.classes])
    counts = np.floor(fr * n).astype(int)
    counts[np.argmax(fr)] += n - counts.sum()
    cls = np.repeat(np.arange(len(model.classes)), counts)
    order = np.argsort(-radii_um[cls], kind="stable")  # big first
    cls = cls[order]
    y0 = d["domain"]["suspension"]["y_min_um"]
    h = region_height_um(d)
    pos = np.zeros((n, 3))
    # cell list on a grid of the largest contact distance
    cell = 2 * radii_um.max() + gap
    nx = max(1, int(size[0] // cell))
    ny = max(1, int(math.ceil(h / cell)) + 1)
    nz = max(1, int(size[2] // cell)) if dim == 3 else 1
    grid: dict = {}
    attempts_max = 2000 * n + 100000
    attempts = 0
    for i in range(n):
        a = radii_um[cls[i]]
        tries = 0
        while True:
            attempts += 1
            tries += 1
            if attempts > attempts_max or tries > PLACEMENT_TRIES:
                raise InputError("domain.suspension.fraction", d["domain"]["suspension"]["fraction"],
                                 f"a fraction random sequential placement reaches: placed {i} of {n} particles "
                                 f"(min gap {gap * 1e3:g} nm); lower the fraction or numerics.min_gap_nm")
            p = np.array([rng.uniform(0, size[0]), rng.uniform(y0 + a, y0 + h - a) if h > 2 * a else y0 + a,
                          rng.uniform(0, size[2]) if dim == 3 else 0.0])
            cx, cy = int(p[0] // cell) % nx, int((p[1] - y0) // cell)
            cz = int(p[2] // cell) % nz if dim == 3 else 0
            ok = True
            for ix in (cx - 1, cx, cx + 1):
                for iy in (cy - 1, cy, cy + 1):
                    for iz in ((cz - 1, cz, cz + 1) if dim == 3 else (0,)):
                        for j in grid.get((ix % nx, iy, iz % nz), ()):
                            dv = pos[j] - p
                            dv[0] -= size[0] * round(dv[0] / size[0])
                            if dim == 3:
                                dv[2] -= size[2] * round(dv[2] / size[2])
                            if dv @ dv < (a + radii_um[cls[j]] + gap) ** 2:
                                ok = False
                                break
                        if not ok:
                            break
                    if not ok:
                        break
                if not ok:
                    break
            if ok:
                pos[i] = p
                grid.setdefault((cx, cy, cz), []).append(i)
                break
    model.positions_um, model.particle_class = pos, cls


def _data_file(model) -> str:
    d = model.data
    size = d["domain"]["size_um"]
    dim = model.dim
    rho = U.density_to_lammps(d["particles"]["density_kg_m3"])
    zlo, zhi = (0.0, size[2]) if dim == 3 else (-1.0, 1.0)
    lines = [f"LAMMPS data file: initial particles of scene {model.scene.name} (epd {__version__}, "
             f"seed {d['numerics']['seed']}); units micro", "",
             f"{len(model.positions_um)} atoms", f"{model.n_types} atom types", "",
             f"0.0 {size[0]:.10g} xlo xhi", f"0.0 {size[1]:.10g} ylo yhi", f"{zlo:.10g} {zhi:.10g} zlo zhi", "",
             "Atoms # hybrid", ""]  # columns: id type x y z diameter density q
    for i, (p, c) in enumerate(zip(model.positions_um, model.particle_class, strict=True)):
        cl = model.classes[c]
        t = model.type_id(model.bulk_bin, cl.index)
        q = model.bulk_drift_charge(cl) if "drift" in model.names else 0.0
        lines.append(f"{i + 1} {t} {p[0]:.12g} {p[1]:.12g} {p[2]:.12g} {2 * cl.radius_m * 1e6:.12g} {rho:.12g} {q:.12g}")
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------------------------
# rendering


def _fmt(v) -> str:
    if isinstance(v, (bool, np.bool_)):
        return str(int(v))
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return f"{float(v):.15g}"


def _banner(title: str) -> str:
    return "\n" + "#" * 80 + f"\n# {title}\n" + "#" * 80 + "\n"


class DeckContext:
    """What effects see while rendering: the model plus a variable registry and collected commands."""

    def __init__(self, model: Model, resume_step: int = 0):
        self.model = model
        self.resume_step = resume_step
        self.resume = resume_step > 0
        self.variables: list[tuple[str, str, str]] = []
        self._var_names: set = set()
        self.initial: list[str] = []
        self.properties: list[str] = []
        self.lmp = U

    def __getattr__(self, item):  # delegate to the model (data, names, classes, bins, ...)
        return getattr(self.model, item)

    @property
    def pair_hybrid(self) -> bool:
        return bool(self.model.tables) and ("contact" in self.model.names or self.model.table_report.get("split"))

    def var(self, name: str, value, comment: str = "") -> str:
        if not re.match(r"^[A-Za-z0-9_]+$", name):
            raise ValueError(name)
        if name not in self._var_names:
            self._var_names.add(name)
            self.variables.append((name, _fmt(value), comment))
        return "${" + name + "}"

    def seed(self, k: int) -> int:
        base = self.model.data["numerics"]["seed"]
        return int((base * 1000003 + k * 7919 + self.resume_step * 104729) % 899999999 + 1)  # Marsaglia: <= 9e8

    def add_initial(self, lines):
        self.initial += list(lines)

    def add_property(self, lines):
        self.properties += list(lines)

    def dlvo_pair_coeff_lines(self, owner: str) -> list[str]:
        m = self.model
        if not m.pair_effects or owner != m.pair_effects[0].name:  # the first pair effect writes the tables
            return []
        rep = m.table_report
        lines = [f"# {rep['n_tables']} tables ({TABLE_FILE}" + (f" near, {TABLE_FILE_FAR} far" if rep["split"] else "")
                 + f"), N = {rep['points']}, worst relative force error {rep['max_rel_force_error']:.3e} "
                 f"(tolerance {rep['tolerance']:g}, |F| floor {rep['force_floor_N']:.3e} N)",
                 "# pair_coeff type_i type_j " + ("table <instance> " if rep["split"] else
                                                  ("table " if self.pair_hybrid else ""))
                 + "<file> <keyword> <cutoff um>"]
        for ti, tj, kw, rc, rs in m.table_pairs:
            ci, cj = (ti - 1) % len(m.classes) + 1, (tj - 1) % len(m.classes) + 1
            rcv = self.var(f"table_rc_s{min(ci, cj)}_s{max(ci, cj)}", rc, "table cutoff (um)")
            if rep["split"]:
                rsv = self.var(f"table_rsplit_s{min(ci, cj)}_s{max(ci, cj)}", rs, "near/far table split (um)")
                lines.append(f"pair_coeff {ti} {tj} table 1 {TABLE_FILE} {kw} {rsv}")
                lines.append(f"pair_coeff {ti} {tj} table 2 {TABLE_FILE_FAR} {kw} {rcv}")
            else:
                sub = "table " if self.pair_hybrid else ""
                lines.append(f"pair_coeff {ti} {tj} {sub}{TABLE_FILE} {kw} {rcv}")
        return lines

    def wall_table_lines(self, params) -> list[str]:
        """Groups (one per atom type) and fix wall/table commands of the electrode's sphere-plate DLVO."""
        m = self.model
        rep = m.wall_report
        dynamic = "electrolysis" in m.names
        split = rep["split"]
        lines = [f"# sphere-plate DLVO: cathode zeta {rep['zeta_wall_V'] * 1e3:g} mV, Hamaker {rep['hamaker_J']:.4g} J; "
                 f"{rep['n_tables']} tables ({WALL_TABLE_FILE}" + (f" near, {WALL_TABLE_FILE_FAR} far" if split else "")
                 + f"), N = {rep['points']}, worst relative force error {rep['max_rel_force_error']:.3e}",
                 "# one group per atom type (state bin x size class) and its table"
                 + ("; dynamic groups follow the flags i_wall_N = (type == N) that the callback sets" if dynamic else "")]
        n_near = self.var("wall_n_near" if split else "wall_n", m.wall_n[0], "points of the electrode tables"
                          + (" (near)" if split else ""))
        n_far = self.var("wall_n_far", m.wall_n[1], "points of the electrode tables (far)") if split else None
        if dynamic:
            flags = " ".join(f"i_wall_{t}" for t in range(1, m.n_types + 1))
            self.add_property([f"fix epd_wall_flags all property/atom {flags} ghost no"])
            self.add_initial([f"set type {t} i_wall_{t} 1" for t in range(1, m.n_types + 1)])
        for tab in m.wall_tables:
            t, c = tab["type"], tab["class"]
            g = f"wall_t{t}"
            if dynamic:
                lines.append(f"group {g} dynamic all property wall_{t}  # the flag i_wall_{t}")
            elif not self.resume:
                lines.append(f"group {g} type {t}")
            lo, hi, rs, _ = wall_range_um(m, c)
            rc = self.var(f"wall_rc_s{c}", hi, "electrode table cutoff (um from y = 0)")
            if split:
                rsv = self.var(f"wall_rsplit_s{c}", rs, "electrode near/far split (um from y = 0)")
                lines.append(f"fix electrode_dlvo_t{t} {g} wall/table linear {n_near} ylo EDGE {WALL_TABLE_FILE} "
                             f"WALL_{t}_NEAR {rsv}")
                lines.append(f"fix electrode_dlvo_far_t{t} {g} wall/table linear {n_far} ylo EDGE {WALL_TABLE_FILE_FAR} "
                             f"WALL_{t}_FAR {rc}")
            else:
                lines.append(f"fix electrode_dlvo_t{t} {g} wall/table linear {n_near} ylo EDGE {WALL_TABLE_FILE} "
                             f"WALL_{t} {rc}")
        return lines


def _pair_style(ctx) -> list[str]:
    m = ctx.model
    styles = []
    if m.tables:
        n = m.table_n
        styles += [f"table linear {ctx.var('table_n_near', n[0], 'points of the near tables')}",
                   f"table linear {ctx.var('table_n_far', n[1], 'points of the far tables')}"] if len(n) == 2 else \
            [f"table linear {ctx.var('table_n', n[0], 'points per table')}"]
    if "contact" in m.names:
        styles.append("granular")
    if not styles:
        return ["# no pair interaction in this scene"]
    if len(styles) == 1:
        return [f"pair_style {styles[0]}"]
    return [f"pair_style hybrid/overlay {' '.join(styles)}"]


def _render(model: Model, resume: str | None = None, resume_step: int = 0) -> tuple[str, DeckContext]:
    ctx = DeckContext(model, resume_step)
    d, names = model.data, model.names
    dim = model.dim
    effects = [make_effect(n, model.scene.effect_parameters(n)) for n in REGISTRY if n in names]
    v = ctx.var
    # settings
    dt = v("dt", U.time_to_lammps(model.dt_s), f"time step (us) = {model.dt_s:.6g} s")
    n_steps = v("n_steps", model.n_steps, "steps of the whole run")
    skin = v("neighbor_skin", d["numerics"]["neighbor_skin_nm"] * 1e-3, "neighbor skin (um)")
    settings = []
    if resume is None:
        settings += ["units micro", f"dimension {dim}", "atom_style hybrid sphere charge",
                     "boundary p f p", "atom_modify map yes"]
    else:
        settings += [f"read_restart {resume}"]
    settings += [f"neighbor {skin} bin", "neigh_modify delay 0 every 1 check yes"]
    if "contact" in names:
        settings.append("comm_modify vel yes  # granular contact needs ghost velocities")
    settings.append(f"timestep {dt}")
    body = [_banner("settings") + "\n".join(settings)]
    # force model (effects render first: they register variables and initial commands)
    force = [_banner("force model (one section per effect)"), "\n".join(_pair_style(ctx))]
    force += [e.to_lammps(ctx) for e in effects]
    # particles
    part = []
    if resume is None:
        part.append(f"read_data {DATA_FILE}")
        for c in model.classes:
            types = " ".join(str(model.type_id(b.index, c.index)) for b in model.bins)
            part.append(f"group {c.group} type {types}  # size class {c.index}: radius {c.radius_m * 1e9:g} nm")
    part += ctx.properties
    if resume is None:
        part += ctx.initial
    body.append(_banner("particles") + "\n".join(part))
    body += force
    # fixes
    fx = []
    T = v("temperature", d["suspension"]["temperature_K"], "K")
    if model.integrator == "brownian":
        rng = "gaussian" if "brownian" in names else "none"
        fx.append(f"# overdamped Stokes dynamics, noise {'on' if rng == 'gaussian' else 'off (rng none: deterministic)'}")
        for c in model.classes:
            g = v(f"gamma_s{c.index}", U.drag_to_lammps(c.gamma), "")
            sd = v(f"seed_s{c.index}", ctx.seed(c.index), "")
            fx.append(f"fix integrate_s{c.index} {c.group} brownian {T} {sd} rng {rng} gamma_t {g}")
    else:
        fx.append("# inertial DEM (paper Eqs. 1-3): velocity Verlet for translation and rotation")
        fx.append("fix integrate all nve/sphere")
    fx.append("# domain: x" + (" and z" if dim == 3 else "") + " periodic, reflecting wall at the top y = Ly"
              + ("" if "electrode" in names else " and at y = 0 (no electrode effect)"))
    fx.append("fix domain_walls all wall/reflect yhi EDGE" + ("" if "electrode" in names else " ylo EDGE"))
    if dim == 2:
        fx.append("fix planar all enforce2d")
    body.append(_banner("fixes: integrator and domain") + "\n".join(fx))
    # output
    cols = " ".join(DUMP_COLUMNS + (STATE_COLUMNS if "electrolysis" in names else ()))
    out = [f"compute_modify thermo_temp extra/dof {dim}  # the default; read_restart would keep 3 in 2D",
           f"thermo {v('thermo_every', model.every['thermo'], 'steps')}",
           "thermo_style custom step time atoms pe ke",
           "thermo_modify norm no lost error flush yes",
           f"dump {DUMP_ID} all custom {v('dump_every', model.every['dump'], 'steps')} {DUMP_FILE} {cols}",
           f"dump_modify {DUMP_ID} sort id format float %.10g" + (" append yes" if resume else "")]
    body.append(_banner("output") + "\n".join(out))
    header = _header(model, resume)
    varlines = [_banner("variables (every number of the deck)")]
    for name, val, com in ctx.variables:
        varlines.append(f"variable {name:<22s} equal {val:<24s}" + (f" # {com}" if com else ""))
    return header + "\n".join(varlines) + "\n" + "\n".join(body) + "\n", ctx


def _header(model: Model, resume) -> str:
    d = model.data
    lines = [f"LAMMPS deck for scene '{model.scene.name}' (epd {__version__}), generated by epd deck; do not edit",
             f"scene sha256 {model.scene.sha256}",
             f"{d['description']}" if d["description"] else "",
             f"{'Continues from restart ' + resume if resume else 'Simulates'} {d['particles']['count']} particles "
             f"({model.dim}D, {model.integrator} integrator) for {d['process']['duration_s']:g} s at "
             f"{d['process']['current_density_mA_cm2']:g} mA/cm^2, pH0 {d['suspension']['ph0']:g}, "
             f"Mg(OH)2 {d['suspension']['mg_mM']:g} mM; cathode at y = 0",
             f"effects: {', '.join(model.names) or 'none'}",
             f"time step {model.dt_s:.4g} s, {model.n_steps} steps; limits:"]
    lines += [f"  {k}: {val:.3e} s" for k, val in model.dt_limits.items()] or ["  (none)"]
    lines += [f"  {n}" for n in model.dt_notes]
    if "contact" in model.names:
        s = d["numerics"]["contact_softening"]
        lines.append(f"CONTACT SOFTENING: Young's modulus {d['particles']['young_GPa']:g} GPa x {s:g} = "
                     f"{model.young_used_Pa / 1e9:.4g} GPa" + (" (true stiffness)" if s == 1 else ""))
    if model.tables:
        r = model.table_report
        lines.append(f"DLVO tables: {r['n_tables']} type pairs x N = {r['points']}, worst relative force error "
                     f"{r['max_rel_force_error']:.2e}; state bins K = {len(model.bins)}, size classes "
                     f"{len(model.classes)}, atom types {model.n_types}")
    if model.wall_tables:
        r = model.wall_report
        lines.append(f"ELECTRODE DLVO: {r['n_tables']} wall tables x N = {r['points']}, worst relative force error "
                     f"{r['max_rel_force_error']:.2e}; cathode zeta {r['zeta_wall_V'] * 1e3:g} mV")
    if model.table_report.get("cutoff_note"):
        lines.append(model.table_report["cutoff_note"])
        lines.append("felt pair landscapes (the tabulated force integrated inward from the cutoff), per pair of state "
                     "bins (size classes):")
        for ls in model.table_report["felt_landscapes"]:
            b, c = ls["bins"], ls["size_classes"]
            lines.append(f"  bins {b[0]}-{b[1]} (s{c[0]}-s{c[1]}): {ls['summary']}")
    if model.wall_report.get("cutoff_note"):
        lines.append(model.wall_report["cutoff_note"])
        for ls in model.wall_report["felt_landscapes"]:
            lines.append(f"  electrode, type {ls['type']} (bin {ls['bin']}, s{ls['size_class']}): {ls['summary']}")
    lines += [f"WARNING: {w}" for w in model.warnings]
    lines.append("units micro: um, picogram, us, K, picocoulomb; see epd/lammps_units.py")
    return "\n".join("# " + ln if ln else "#" for ln in lines) + "\n"


def build_deck(scene: Scene) -> Deck:
    """Validate the physics of ``scene`` (time step, tables, placement) and generate its deck."""
    model = build_model(scene)
    setup, ctx = _render(model)
    handlers = []
    for n in REGISTRY:
        if n in model.names:
            h = make_effect(n, scene.effect_parameters(n)).callback(ctx)
            if h is not None:
                handlers.append(h)
    cb = CallbackSpec(CALLBACK_FIX, model.data["numerics"]["callback_interval"], tuple(handlers)) if handlers else None
    files = {DATA_FILE: _data_file(model), **_table_files(model), **_wall_table_files(model)}
    bb = model.bins[model.bulk_bin]
    d = model.data
    inter = {"radius_m": model.classes[0].radius_m, "hamaker_J": d["particles"]["hamaker_J"],
             "eps_r": d["suspension"]["eps_r"], "temperature_K": d["suspension"]["temperature_K"],
             "h_min_m": d["numerics"]["h_min_nm"] * 1e-9, "zeta_V": bb.zeta_V, "kappa_per_m": model.bulk_kappa,
             # what the analysis needs to judge bonds with the potential the dynamics felt (epd.pair_potential)
             "pair_effects": {e.name: dict(e.params) for e in model.pair_effects},
             "cutoff_h_m": model.pair_cutoff.h_used_m if model.pair_cutoff else None,
             "state_bins": [[b.zeta_V, b.kappa_per_m] for b in model.bins], "n_size_classes": len(model.classes)}
    return Deck(scene=scene, setup=setup, files=files, n_steps=model.n_steps, dt_s=model.dt_s,
                dump_every=model.every["dump"], restart_every=model.every["restart"],
                thermo_every=model.every["thermo"], callback=cb, seed=d["numerics"]["seed"],
                dt_limit_s=min(model.dt_limits.values()) if model.dt_limits else math.inf,
                dt_limits=dict(model.dt_limits), interaction=inter, table_report=dict(model.table_report),
                warnings=tuple(model.warnings), wall_report=dict(model.wall_report), _model=model)


# ---------------------------------------------------------------------------------------------
# shipped decks (lammps_inputs/, potentials/), kept in sync by tests/test_shipped_decks.py

SHIP_TABLE_BYTES = 1_000_000


def shipped_files(scene_name: str) -> dict[str, str]:
    """Repository files of a shipped scene: path (relative to the repo) -> text.

    ``lammps_inputs/<scene>/in.lammps`` and ``particles.data``; its tables as
    ``potentials/<scene>/<file>`` when they total at most 1 MB, otherwise a manifest
    ``potentials/<scene>.tables.json`` with the parameters and SHA-256 of each table file
    (``epd deck <scene> -o DIR`` regenerates them; the run driver writes them into the run folder).
    """
    import hashlib  # noqa: PLC0415
    import json  # noqa: PLC0415

    from .scene import load_scene  # noqa: PLC0415

    deck = build_deck(load_scene(scene_name))
    out = {f"lammps_inputs/{scene_name}/in.lammps": deck.text(),
           f"lammps_inputs/{scene_name}/{DATA_FILE}": deck.files[DATA_FILE]}
    tables = {k: v for k, v in deck.files.items() if k.endswith(".table")}
    if tables and sum(len(v) for v in tables.values()) <= SHIP_TABLE_BYTES:
        out.update({f"potentials/{scene_name}/{k}": v for k, v in tables.items()})
    elif tables:
        man = {"scene": scene_name, "scene_sha256": deck.scene.sha256, "epd_version": __version__,
               "regenerate": f"epd deck {scene_name} -o DIR", "table_report": dict(deck.table_report),
               "state_bins": [{"ph_lo": b.ph_lo, "ph_hi": b.ph_hi, "ph": b.ph, "zeta_V": b.zeta_V,
                               "kappa_per_m": b.kappa_per_m} for b in deck._model.bins],
               "files": {k: {"bytes": len(v.encode()), "sha256": hashlib.sha256(v.encode()).hexdigest()}
                         for k, v in sorted(tables.items())}}
        out[f"potentials/{scene_name}.tables.json"] = json.dumps(man, indent=2, sort_keys=True) + "\n"
    return out


def write_shipped(repo_root, names=None) -> list[Path]:
    """Regenerate the shipped decks into the repository (``python -m epd.deck``)."""
    from .scene import shipped_scenes  # noqa: PLC0415

    written = []
    for name in names or shipped_scenes():
        for rel, text in shipped_files(name).items():
            p = Path(repo_root) / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_text(text)
            written.append(p)
    return written


if __name__ == "__main__":  # pragma: no cover
    for p in write_shipped(Path(__file__).resolve().parents[2]):
        print(p)
