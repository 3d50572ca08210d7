"""Rendering: the deck context effects see, the pair style, the header and the deck text."""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

import numpy as np

from .. import __version__
from .. import lammps_units as U
from ..contract import (
    DATA_FILE,
    DUMP_COLUMNS,
    DUMP_FILE,
    DUMP_ID,
    TABLE_FILE,
    TABLE_FILE_FAR,
    WALL_TABLE_FILE,
    WALL_TABLE_FILE_FAR,
)
from .wall_tables import wall_range_um

CHARGE_FIX = "epd_charge"  # fix property/atom q: the charge of atom_style sphere
NO_PAIRS = "# no pair interaction in this scene"

if TYPE_CHECKING:
    from .model import Model


# ---------------------------------------------------------------------------------------------
# rendering


def _fmt(v) -> str:
    if isinstance(v, (bool, np.bool_)):
        return str(int(v))
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return f"{float(v):.15g}"


def _section(title: str, lines: list[str]) -> str:
    """A deck section the deck itself writes (not an effect's)."""
    return "\n".join(["", "#" + "-" * 78, f"# {title}", "#" + "-" * 78] + lines)


def _banner(title: str) -> str:
    return "\n" + "#" * 80 + f"\n# {title}\n" + "#" * 80 + "\n"


class DeckContext:
    """What effects see while rendering: the model plus a variable registry and collected commands."""

    def __init__(self, model: Model, resume_step: int = 0):
        self.model = model
        self.resume_step = resume_step
        self.resume = resume_step > 0
        self.variables: list[tuple[str, str, str]] = []
        self._var_values: dict[str, str] = {}
        self.initial: list[str] = []
        self.properties: list[str] = []
        self.lmp = U

    @property
    def pair_hybrid(self) -> bool:
        """The tables share pair_style hybrid/overlay (with other pair styles, or near and far tables)."""
        other = any(e.pair_styles(self) for e in self.model.effects)
        return bool(self.model.tables) and (other or bool(self.model.table_report.get("split")))

    def var(self, name: str, value, comment: str = "") -> str:
        """``${name}`` of a deck variable; a name registered twice must have the same value (else ValueError)."""
        if not re.match(r"^[A-Za-z0-9_]+$", name):
            raise ValueError(f"deck variable name {name!r}: letters, digits and _ only")
        text = _fmt(value)
        if name in self._var_values:
            if self._var_values[name] != text:
                raise ValueError(f"deck variable {name} registered twice with different values "
                                 f"({self._var_values[name]} and {text})")
        else:
            self._var_values[name] = text
            self.variables.append((name, text, comment))
        return "${" + name + "}"

    def seed(self, k: int) -> int:
        base = self.model.data["numerics"]["seed"]
        return int((base * 1000003 + k * 7919 + self.resume_step * 104729) % 899999999 + 1)  # Marsaglia: <= 9e8

    def add_initial(self, lines):
        self.initial += list(lines)

    def add_property(self, lines):
        self.properties += list(lines)

    def pair_table_lines(self) -> list[str]:
        """The pair tables: the sum of every pair term, one table per type pair (pair_coeff lines)."""
        m = self.model
        rep = m.table_report
        lines = [f"# sum of the pair terms of: {', '.join(e.name for e in m.pair_effects)}",
                 "# state bins (type = bin x size classes + class): pH range, zeta, kappa"]
        lines += [f"#   bin {b.index}: pH {b.ph_lo:.4f}..{b.ph_hi:.4f} (centre {b.ph:.4f}) zeta = "
                  f"{b.zeta_V * 1e3:.4f} mV, 1/kappa = {1e9 / b.kappa_per_m:.4f} nm" for b in m.bins]
        lines += [f"# {rep['n_tables']} tables ({TABLE_FILE}" + (f" near, {TABLE_FILE_FAR} far" if rep["split"] else "")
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

    def wall_table_lines(self) -> list[str]:
        """Groups (one per atom type) and fix wall/table commands of the sphere-plate terms at the cathode."""
        m = self.model
        rep = m.wall_report
        dynamic = any(e.retypes_particles for e in m.effects)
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


# LAMMPS pair styles whose forces read the per-atom charge (coul*, born/coul*, */tip4p*, dipole, thole, ...)
_CHARGE_STYLES = re.compile(r"coul|tip4p|dipole|thole|drude|ewald|pppm|msm|gauss/cut|born/gauss")


def pair_reads_charge(setup: str) -> bool:
    """Whether a pair or kspace style of the deck ``setup`` reads ``q``, so ghosts must carry current charges."""
    for raw in setup.splitlines():
        words = raw.split("#", 1)[0].split()
        if words and words[0] == "kspace_style" and words[1:2] != ["none"]:
            return True
        if words and words[0] == "pair_style" and any(_CHARGE_STYLES.search(w) for w in words[1:]):
            return True
    return False


def _pair_style(ctx) -> list[str]:
    m = ctx.model
    styles = []
    if m.tables:
        n = m.table_n
        styles += [f"table linear {ctx.var('table_n_near', n[0], 'points of the near tables')}",
                   f"table linear {ctx.var('table_n_far', n[1], 'points of the far tables')}"] if len(n) == 2 else \
            [f"table linear {ctx.var('table_n', n[0], 'points per table')}"]
    for e in m.effects:
        styles += e.pair_styles(ctx)
    if not styles:
        return [NO_PAIRS]
    if len(styles) == 1:
        return [f"pair_style {styles[0]}"]
    return [f"pair_style hybrid/overlay {' '.join(styles)}"]


# The processor grid and the load balance (the same for every number of ranks; one rank ignores both).
# Drift and gravity gather the particles at the cathode y = 0, first as a dense lower region, then as a
# thin deposit: a cut along y would leave the ranks above it idle (measured: 2 ranks 0.89x of one), so
# the grid cuts across the field only, and `fix balance` shifts the cuts along x (and z) as the deposit
# gathers laterally. rcb (comm_style tiled) is not used: LAMMPS refuses it with the granular contact's
# history ("Reverse comm fix variable not yet supported by CommTiled"), and its cuts would go along y.
BALANCE_EVERY = 1000  # steps between imbalance checks (one reduction; a shift only when over the threshold)
BALANCE_THRESHOLD = 1.1  # max/mean particles per rank that triggers a rebalance
BALANCE_ITERATIONS = 10  # shift iterations per rebalance
BALANCE_STOP = 1.05  # the shift stops at this max/mean


def _decomposition(ctx) -> tuple[str, list[str]]:
    """The ``processors`` command (before the box) and the load-balance section (after it)."""
    dim = ctx.model.dim
    grid, dims = ("* 1 1", "x") if dim == 2 else ("* 1 *", "xz")
    v = ctx.var
    every = v("balance_every", BALANCE_EVERY, "steps between load-balance checks")
    thresh = v("balance_threshold", BALANCE_THRESHOLD, "max/mean particles per rank that triggers a shift")
    iters = v("balance_iterations", BALANCE_ITERATIONS, "shift iterations per rebalance")
    stop = v("balance_stop", BALANCE_STOP, "the shift stops at this max/mean")
    lines = [f"# ranks cut across the field only (grid {grid}: no cut along y, the drift direction); the cuts",
             f"# shift along {' and '.join(dims)} to equal particle counts at each run's setup (also after read_restart)",
             f"# and every {BALANCE_EVERY} steps when max/mean > {BALANCE_THRESHOLD:g}; on one rank no cut moves, yet the",
             "# trajectory is another than without this fix (another realisation of the noise, not of the physics)",
             f"fix epd_balance all balance {every} {thresh} shift {dims} {iters} {stop}"]
    return f"processors {grid}", lines


def _render(model: Model, resume: str | None = None, resume_step: int = 0) -> tuple[str, DeckContext]:
    ctx = DeckContext(model, resume_step)
    d = model.data
    dim = model.dim
    effects = model.effects
    v = ctx.var
    # settings
    dt = v("dt", U.time_to_lammps(model.dt_s), f"time step (us) = {model.dt_s:.6g} s")
    v("n_steps", model.n_steps, "steps of the whole run")  # used by the run section (Deck.text)
    skin = v("neighbor_skin", U.length_to_lammps(d["numerics"]["neighbor_skin_nm"] * 1e-9), "neighbor skin (um)")
    processors, balance = _decomposition(ctx)
    settings = []
    if resume is None:
        # sphere (per-atom mass from diameter and density) with the charge from fix property/atom:
        # "hybrid sphere charge" would warn that it also defines per-type masses, which it never uses
        settings += ["units micro", f"dimension {dim}", "atom_style sphere", "boundary p f p", "atom_modify map yes",
                     processors]
    else:
        settings += [processors, f"read_restart {resume}"]
    settings += [f"neighbor {skin} bin", "neigh_modify delay 0 every 1 check yes"]
    if any(e.needs_ghost_velocities for e in effects):
        settings.append("comm_modify vel yes  # a pair style needs ghost velocities")
    settings.append(f"timestep {dt}")
    pair_style = _pair_style(ctx)
    if pair_style == [NO_PAIRS]:
        # what LAMMPS would otherwise warn about: with no pair style it cannot sort atoms by neighbour bins
        # and gives ghosts no cutoff; neither matters without pairs, so say so explicitly
        settings += ["atom_modify sort 0 0.0  # no pair style: no sorting by neighbour bins",
                     f"comm_modify cutoff {skin}  # no pair style: ghosts within the skin only"]
    body = [_banner("settings") + "\n".join(settings)]
    # force model (effects render first: they register variables and initial commands)
    force = [_banner("force model (one section per effect)"), "\n".join(pair_style)]
    if model.tables:
        force.append(_section("pair tables", ctx.pair_table_lines()))
    if model.wall_tables:
        force.append(_section("electrode tables (sphere-plate terms)", ctx.wall_table_lines()))
    force += [e.to_lammps(ctx) for e in effects]
    # particles
    # per-atom charge q (restored from a restart by redefining the fix after read_restart)
    part = [f"fix {CHARGE_FIX} all property/atom q ghost yes"]
    if resume is None:
        part.append(f"read_data {DATA_FILE} fix {CHARGE_FIX} NULL Charges")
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
    if model.overdamped:
        rng = "gaussian" if any(e.thermal_noise for e in effects) else "none"
        fx.append(f"# overdamped Stokes dynamics, noise {'on' if rng == 'gaussian' else 'off (rng none: deterministic)'}")
        for c in model.classes:
            g = v(f"gamma_s{c.index}", U.drag_to_lammps(c.gamma), "")
            sd = v(f"seed_s{c.index}", ctx.seed(c.index), "")
            fx.append(f"fix integrate_s{c.index} {c.group} brownian {T} {sd} rng {rng} gamma_t {g}")
    else:
        fx.append("# inertial DEM (paper Eqs. 1-3): velocity Verlet for translation and rotation")
        fx.append("fix integrate all nve/sphere")
    closed = any(e.closes_cathode for e in effects)
    fx.append("# domain: x" + (" and z" if dim == 3 else "") + " periodic, reflecting wall at the top y = Ly"
              + ("" if closed else " and at y = 0 (no effect provides the cathode)"))
    fx.append("fix domain_walls all wall/reflect yhi EDGE" + ("" if closed else " ylo EDGE"))
    if dim == 2:
        fx.append("fix planar all enforce2d")
    body.append(_banner("fixes: integrator and domain") + "\n".join(fx))
    body.append(_banner("parallel decomposition and load balance") + "\n".join(balance))
    # output
    cols = " ".join(DUMP_COLUMNS + tuple(c for e in effects for c in e.dump_columns))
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
    for e in model.effects:
        lines += e.header_lines(model)
    if model.tables:
        r = model.table_report
        lines.append(f"DLVO tables: {r['n_tables']} type pairs x N = {r['points']}, worst relative force error "
                     f"{r['max_rel_force_error']:.2e}; state bins K = {len(model.bins)}, size classes "
                     f"{len(model.classes)}, atom types {model.n_types}")
    if model.bin_merge is not None and model.bin_merge.requested > 1:
        lines.append(model.bin_merge.summary())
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
    grid, dims = ("* 1 1", "x") if model.dim == 2 else ("* 1 *", "x and z")
    lines.append(f"MPI decomposition: processors {grid}, cuts across the field only (the particles gather at the "
                 f"cathode, a cut along y would idle ranks); fix balance shifts the cuts along {dims} to equal "
                 f"particle counts (rcb is refused by the granular contact history); no scene key changes this")
    lines += [f"WARNING: {w}" for w in model.warnings]
    lines.append("units micro: um, picogram, us, K, picocoulomb; see epd/lammps_units.py")
    return "\n".join("# " + ln if ln else "#" for ln in lines) + "\n"
