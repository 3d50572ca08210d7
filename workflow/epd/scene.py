"""Scenes: what is simulated, as a strictly validated YAML file.

(Over 400 lines on purpose: SCHEMA, the one source of truth for scene keys, is ~100 lines of declarations,
and the loader, the strict YAML reader, the Markdown and JSON-schema exports all read it; they stay beside it.)

A scene file is read with ``yaml.safe_load`` and checked against :data:`SCHEMA` (declared here in
code, the single source of truth; docs/scenes.md is generated from it by
:func:`scene_reference_markdown` and kept in sync by a test). Every problem raises one
:class:`epd.errors.InputError` whose one-line message names the key path (``numerics.dt_s``),
the value and the allowed range. Unknown keys, wrong types and out-of-range values are refused;
missing keys take their default (the paper's Table I where it has one). Only typed, validated
values reach a deck: strings that end up in LAMMPS commands are names matched against
``[A-Za-z0-9_-]`` or fixed choices, so no command can be injected through a scene.

Sections (units are in the key names; see docs/scenes.md for every key):

- ``particles``: count, radius (one size, or ``size_classes``: a few radii with number fractions),
  density, Hamaker constant, Young's modulus, Poisson ratio, zeta(pH) curve CSV, optional explicit
  initial positions.
- ``suspension``: initial pH, Mg(OH)2 concentration, temperature, viscosity, permittivity, fluid density.
- ``process``: current density and duration (the simulated time).
- ``domain``: dimension (2 or 3), box size, the initial suspension region (lower edge and area or
  volume fraction; its height follows from the particle count), boundaries. The cathode is the
  plane y = 0; x (and z in 3D) are periodic; the top y = Ly is a reflecting wall.
- ``effects``: list of effect names (see :mod:`epd.effects`), each either a name or a one-key
  mapping ``{name: {parameter: value}}``.
- ``integrator``: ``brownian`` (overdamped) or ``dem`` (inertial Newton + drag, paper Eqs. 1-3).
- ``numerics``: time step (or ``auto``), table tolerance, h_min, cutoffs, contact softening, number
  of state bins, callback interval, seed.
- ``outputs``: dump, restart and thermo intervals (seconds of simulated time).

Example::

    scene = load_scene("workflow/epd/scenes/default.yaml")
    scene.name, scene.sha256, scene.to_dict()["numerics"]["dt_s"]
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from . import constants as C
from .errors import InputError, one_line, short
from .fields import NAME_RE, TEXT_RE, F, Field

SCENES_DIR = Path(__file__).resolve().parent / "scenes"


DEFAULT_EFFECTS = ["van_der_waals", "double_layer", "contact", "drag", "brownian", "drift", "electrolysis",
                   "electrode"]

#: The scene schema: section -> key -> Field. ``particles.size_classes``, ``particles.positions_um``,
#: ``domain.suspension``, ``domain.boundaries`` and ``effects`` are structured and validated below.
SCHEMA: dict[str, dict[str, Field]] = {
    "particles": {
        "count": F("int", 300, "number of particles", "", 1, 200000),
        "radius_nm": F("float", C.ZRO2_RADIUS * 1e9, "particle radius (one size; ignored when size_classes is set)",
                       "nm", 10, 1e5),
        "density_kg_m3": F("float", C.ZRO2_DENSITY, "particle density", "kg/m^3", 100, 30000),
        "hamaker_J": F("float", C.ZRO2_HAMAKER, "Hamaker constant particle/water/particle (attractive)", "J",
                       0, 1e-18),
        "young_GPa": F("float", C.ZRO2_YOUNG * 1e-9, "Young's modulus (before numerics.contact_softening)",
                       "GPa", 1e-3, 2000),
        "poisson": F("float", C.ZRO2_POISSON, "Poisson ratio", "", 0, 0.49),
        "zeta_csv": F("path_or_default", "default",
                      "zeta(pH) curve: 'default' (potentials/zeta_ZrO2_paper_fig1.csv) or a CSV path "
                      "(relative to the scene file)"),
    },
    "suspension": {
        "ph0": F("float", 4.0, "initial (bulk) pH", "", 1.0, 13.0),
        "mg_mM": F("float", 0.02, "dissolved Mg(OH)2 (mmol/l = mol/m^3)", "mM", 0, 1000),
        "temperature_K": F("float", C.TEMPERATURE, "temperature", "K", 250, 400),
        "viscosity_Pa_s": F("float", C.WATER_VISCOSITY, "solvent viscosity", "Pa s", 1e-5, 10),
        "eps_r": F("float", C.WATER_EPS_R, "solvent relative permittivity", "", 1, 200),
        "fluid_density_kg_m3": F("float", 997.0, "solvent density (buoyancy)", "kg/m^3", 100, 30000),
        "closure": F("choice", "paper", "ion inventory closure (bulk kappa and the pH model): the paper's printed "
                     "one or water equilibrium (epd.physics.electrochem)", choices=("paper", "equilibrium")),
    },
    "process": {
        "current_density_mA_cm2": F("float", 0.2, "galvanostatic current density at the cathode", "mA/cm^2",
                                    0, 20),
        "duration_s": F("float", 2.0, "simulated time (the time of current)", "s", 0, 1e4, lo_open=True),
        "stop": F("choice", "duration", "when the run ends: 'duration' runs duration_s; 'decided' may end it earlier, "
                  "once the state can no longer change (the decided-stop rule, docs/analysis.md; run.json `stopped`)",
                  choices=("duration", "decided")),
    },
    "domain": {
        "dimension": F("int", 2, "2 (particles in the plane z = 0) or 3", "", 2, 3),
        "size_um": F("vector", [40.0, 60.0], "box size [Lx, Ly] (2D) or [Lx, Ly, Lz] (3D); y is the distance "
                     "from the cathode", "um", 0.5, 1e4, length=(2, 3)),
    },
    "integrator": {
        "style": F("choice", "brownian", "brownian: overdamped (fix brownian); dem: inertial Newton with drag "
                   "(fix nve/sphere + viscous/langevin), paper Eqs. 1-3", choices=("brownian", "dem")),
    },
    "numerics": {
        "dt_s": F("float_or_auto", "auto", "time step; 'auto' picks dt_safety x the smallest limit", "s",
                  1e-15, 1e-2),
        "allow_unstable_dt": F("bool", False, "accept a dt_s above the stability limit (for tests of failures: the "
                               "deck header and run.json warn, the run stops with a clear error if it blows up)"),
        "dt_safety": F("float", 0.5, "multiple of the smallest time-step limit that 'auto' uses; above 1 dt exceeds "
                       "the accuracy (oscillation-free) limit and the deck warns; at most 1.8, below explicit Euler's "
                       "linear stability bound 2", "", 0.01, 1.8),
        "table_tolerance": F("float", 1e-3, "relative force tolerance of the DLVO tables (where |F| > floor)",
                             "", 1e-7, 0.1),
        "table_max_points": F("int", 20000, "largest number of points per table", "", 100, 200000),
        "table_inner_overlap": F("float", 0.02, "tables start at r = (a_i + a_j)(1 - this): the deepest overlap allowed "
                                 "before LAMMPS stops; must be >= 3 x the Hertz overlap under the largest load",
                                 "", 0.001, 0.5),
        "h_min_nm": F("float", C.H_MIN_DEFAULT * 1e9, "minimum surface separation: vdW (and EDL) force held below "
                      "it", "nm", 0.01, 100),
        "cutoff_tolerance_kT": F("float", 0.05, "pair and wall tables end at the smallest gap beyond which the work "
                                 "of the omitted forces (and so |V|) stays below this", "kT", 1e-6, 10.0),
        "max_cutoff_nm": F("float", 1000.0, "cap on the table range beyond contact (the deck warns with the energy "
                           "lost when it prevents the cutoff rule)", "nm", 1, 1e5),
        "contact_softening": F("float_or_auto", 1.0, "Young's modulus used = young_GPa x this (explicit, reported in "
                               "the deck header); 'auto': the softest whose Hertz overlap under the scene's largest "
                               "load stays within numerics.contact_overlap_max", "", 1e-12, 1.0),
        "contact_overlap_max": F("float", 0.01, "the bound of contact_softening 'auto': the largest Hertz overlap "
                                 "under the largest load (the DLVO attraction held at h_min, the drift, the "
                                 "electrode), as a fraction of the smallest radius", "", 1e-4, 0.05),
        "state_bins": F("int", 8, "K: pH bins of the per-particle state (electrolysis); atom types = K x size "
                        "classes", "", 1, 64),
        "state_merge_tolerance_kT": F("float", 1.0, "neighbouring state bins merge into one while, for every pair of "
                                      "states, the felt pair (and wall) potential of the merged bin differs from the "
                                      "unmerged one by at most this at every gap (0: no merging; a flat pH range "
                                      "gives one bin)", "kT", 0.0, 100.0),
        "callback_interval": F("int", 100, "steps between electrolysis callbacks", "steps", 1, 1000000),
        "well_resolution_debye": F("float", 0.1, "the noise step resolves the DLVO well: sqrt(2 D dt) <= this / "
                                   "kappa, where a felt landscape has a barrier or a secondary well (the limit grows "
                                   "as its square)", "1/kappa", 0.01, 1.0),
        "seed": F("int", 12345, "random seed (placement, noise)", "", 1, 2**31 - 1),
        "min_gap_nm": F("float", 5.0, "smallest surface gap between initially placed particles", "nm", 0, 1e4),
        "neighbor_skin_nm": F("float", 50.0, "neighbor-list skin", "nm", 1, 1e5),
        "preset": F("choice", None, "numerics preset (epd.presets): defaults for the numerics keys this scene "
                    "does not set; absent = the defaults above", choices=("fast", "balanced", "accurate"),
                    nullable=True),
    },
    "outputs": {
        "dump_interval_s": F("float", 0.02, "simulated time between dump frames", "s", 0, 1e4, lo_open=True),
        "restart_interval_s": F("float", 0.2, "simulated time between restart files (the driver writes them)", "s",
                                0, 1e4, lo_open=True),
        "thermo_interval_s": F("float", 0.02, "simulated time between thermo lines", "s", 0, 1e4, lo_open=True),
    },
}

TOP_LEVEL = {
    "name": F("name", None, "scene name (used for folders and run.json)"),
    "description": F("text", "", "one-line description"),
}

SIZE_CLASS = {
    "radius_nm": F("float", None, "radius of this size class", "nm", 10, 1e5),
    "fraction": F("float", None, "number fraction of this class (fractions sum to 1)", "", 0, 1, lo_open=True),
}
SIZE_DISTRIBUTION = {
    "median_nm": F("float", None, "median radius of the log-normal number distribution", "nm", 10, 1e5),
    "geometric_sd": F("float", None, "geometric standard deviation exp(sigma) of the radius (> 1; at 1.2, 68 % "
                      "of the radii lie within median / 1.2 .. median x 1.2)", "", 1.0, 3.0, lo_open=True),
    "classes": F("int", 4, "number of equal-probability size classes it is discretised into (atom types = "
                 "state bins x classes)", "", 2, 8),
}
SUSPENSION_REGION = {
    "y_min_um": F("float", 1.0, "lower edge of the initial suspension (distance from the cathode)", "um", 0, 1e4),
    "fraction": F("float", 0.1, "area (2D) or volume (3D) fraction of the initial suspension; its height follows "
                  "from the count", "", 0, 0.5, lo_open=True),
}
BOUNDARIES = {
    "x": F("choice", "periodic", "x boundary", choices=("periodic",)),
    "z": F("choice", "periodic", "z boundary (3D)", choices=("periodic",)),
    "top": F("choice", "reflect", "the wall at y = Ly", choices=("reflect",)),
}
MAX_SIZE_CLASSES = 8


def _unknown(path: str, data: dict, known) -> None:
    for k in data:
        if k not in known:
            raise InputError(f"{path}.{k}" if path else str(k), data[k],
                             f"unknown key; allowed keys: {', '.join(sorted(known))}")


def _mapping(path, value) -> dict:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise InputError(path, value, "a mapping of keys to values")
    for k in value:
        if not isinstance(k, str):
            raise InputError(path, k, "string keys")
    return value


def _section(path, data, spec: dict[str, Field]) -> dict:
    data = _mapping(path, data)
    _unknown(path, data, spec)
    out = {}
    for key, fld in spec.items():
        p = f"{path}.{key}" if path else key
        if key in data:
            out[key] = fld.check(p, data[key])
        else:
            out[key] = copy.deepcopy(fld.default)
    return out


def _validate_effects(value, integrator: str) -> list[dict]:
    from .effects import REGISTRY

    if value is None:
        value = list(DEFAULT_EFFECTS)
    if not isinstance(value, list):
        raise InputError("effects", value, "a list of effect names: " + ", ".join(REGISTRY))
    out, seen = [], set()
    for i, item in enumerate(value):
        path = f"effects[{i}]"
        params: Any
        if isinstance(item, str):
            name, params = item, {}
        elif isinstance(item, dict) and len(item) == 1:
            name, params = next(iter(item.items()))
            params = _mapping(f"effects.{name}", params)
        else:
            raise InputError(path, item, "an effect name or a one-key mapping {name: {parameter: value}}")
        if name not in REGISTRY:
            raise InputError(path, name, "one of " + ", ".join(REGISTRY))
        if name in seen:
            raise InputError(path, name, "each effect at most once")
        seen.add(name)
        cls = REGISTRY[name]
        out.append({name: _section(f"effects.{name}", params, cls.parameters)})
    names = [next(iter(e)) for e in out]
    for n in names:
        REGISTRY[n].check_requirements(names, integrator)
    params = {next(iter(e)): next(iter(e.values())) for e in out}
    for n in names:
        REGISTRY[n].check_with(params)
    return out


def _validate(raw: dict, base_dir: Path | None) -> dict:
    raw = _mapping("", raw)
    known = set(TOP_LEVEL) | set(SCHEMA) | {"effects"}
    _unknown("", raw, known)
    if "name" not in raw:
        raise InputError("name", None, TOP_LEVEL["name"].allowed() + " (required)")
    doc = {"name": TOP_LEVEL["name"].check("name", raw["name"]),
           "description": TOP_LEVEL["description"].check("description", raw.get("description", ""))}

    # particles: plain keys plus size_classes / positions_um
    praw = dict(_mapping("particles", raw.get("particles")))
    size_classes = praw.pop("size_classes", None)
    positions = praw.pop("positions_um", None)
    _unknown("particles", praw, set(SCHEMA["particles"]) | {"size_classes", "size_distribution", "positions_um"})
    distribution = praw.pop("size_distribution", None)
    particles = _section("particles", praw, SCHEMA["particles"])
    if distribution is not None:
        sd = _mapping("particles.size_distribution", distribution)
        _unknown("particles.size_distribution", sd, SIZE_DISTRIBUTION)
        for key in ("median_nm", "geometric_sd"):
            if key not in sd:
                raise InputError(f"particles.size_distribution.{key}", None,
                                 SIZE_DISTRIBUTION[key].allowed() + " (required)")
        sd = _section("particles.size_distribution", sd, SIZE_DISTRIBUTION)
        classes = lognormal_size_classes(sd["median_nm"], sd["geometric_sd"], sd["classes"])
        lo_nm, hi_nm = SIZE_CLASS["radius_nm"].lo, SIZE_CLASS["radius_nm"].hi
        if not (lo_nm <= classes[0]["radius_nm"] and classes[-1]["radius_nm"] <= hi_nm):
            raise InputError("particles.size_distribution.geometric_sd", sd["geometric_sd"],
                             f"a width whose class radii stay in {lo_nm:g}..{hi_nm:g} nm (at median_nm "
                             f"{sd['median_nm']:g} they span {classes[0]['radius_nm']:g}..{classes[-1]['radius_nm']:g})")
        # a validated scene holds both (size_classes derived); given by hand, both are refused
        if size_classes is not None and size_classes != classes:
            raise InputError("particles.size_distribution", "given", "either size_distribution or size_classes, "
                             "not both")
        particles["size_distribution"] = sd  # (absent for single-size and size_classes scenes: their sha256 stays)
        size_classes = classes
    if size_classes is None:
        particles["size_classes"] = [{"radius_nm": particles["radius_nm"], "fraction": 1.0}]
    else:
        if not isinstance(size_classes, list) or not 1 <= len(size_classes) <= MAX_SIZE_CLASSES:
            raise InputError("particles.size_classes", size_classes,
                             f"a list of 1..{MAX_SIZE_CLASSES} mappings {{radius_nm, fraction}}")
        classes = []
        for i, sc in enumerate(size_classes):
            p = f"particles.size_classes[{i}]"
            sc = _mapping(p, sc)
            _unknown(p, sc, SIZE_CLASS)
            for key in SIZE_CLASS:
                if key not in sc:
                    raise InputError(f"{p}.{key}", None, SIZE_CLASS[key].allowed() + " (required)")
            classes.append({k: SIZE_CLASS[k].check(f"{p}.{k}", sc[k]) for k in SIZE_CLASS})
        total = sum(c["fraction"] for c in classes)
        if abs(total - 1.0) > 1e-6:
            raise InputError("particles.size_classes", [c["fraction"] for c in classes],
                             "fractions that sum to 1 (within 1e-6)")
        radii = [c["radius_nm"] for c in classes]
        if len(set(radii)) != len(radii):
            raise InputError("particles.size_classes", radii, "distinct radii")
        particles["size_classes"] = classes
    doc["particles"] = particles

    doc["suspension"] = _section("suspension", raw.get("suspension"), SCHEMA["suspension"])
    doc["process"] = _section("process", raw.get("process"), SCHEMA["process"])

    draw = dict(_mapping("domain", raw.get("domain")))
    region = draw.pop("suspension", None)
    bounds = draw.pop("boundaries", None)
    _unknown("domain", draw, set(SCHEMA["domain"]) | {"suspension", "boundaries"})
    domain = _section("domain", draw, SCHEMA["domain"])
    domain["suspension"] = _section("domain.suspension", region, SUSPENSION_REGION)
    domain["boundaries"] = _section("domain.boundaries", bounds, BOUNDARIES)
    dim = domain["dimension"]
    if "size_um" not in draw:
        domain["size_um"] = [40.0, 60.0] if dim == 2 else [20.0, 40.0, 20.0]
    if len(domain["size_um"]) != dim:
        raise InputError("domain.size_um", domain["size_um"], f"{dim} numbers for dimension {dim}")
    if dim == 3 and domain["suspension"]["fraction"] > 0.35:
        raise InputError("domain.suspension.fraction", domain["suspension"]["fraction"],
                         "in 0 < x <= 0.35 in 3D (random sequential placement)")
    doc["domain"] = domain

    irow = raw.get("integrator", "brownian")
    if isinstance(irow, str):
        irow = {"style": irow}
    doc["integrator"] = _section("integrator", irow, SCHEMA["integrator"])["style"]
    doc["numerics"] = _section("numerics", raw.get("numerics"), SCHEMA["numerics"])
    from .presets import apply_preset

    doc["numerics"] = apply_preset(_mapping("numerics", raw.get("numerics")), doc["numerics"], SCHEMA["numerics"])
    doc["outputs"] = _section("outputs", raw.get("outputs"), SCHEMA["outputs"])
    doc["effects"] = _validate_effects(raw.get("effects"), doc["integrator"])

    # explicit positions
    if positions is not None:  # (null = random placement)
        n = particles["count"]
        if not isinstance(positions, list) or len(positions) != n:
            raise InputError("particles.positions_um", positions, f"a list of particles.count = {n} points [x, y(, z)]")
        vec = Field("vector", None, "", "um", -1e6, 1e6, length=(dim,))
        particles["positions_um"] = [vec.check(f"particles.positions_um[{i}]", p) for i, p in enumerate(positions)]
        if len(particles["size_classes"]) != 1:
            raise InputError("particles.positions_um", "given", "only with a single particle size")
    else:
        particles["positions_um"] = None

    # zeta curve path: resolved relative to the scene file and stored absolute (to_dict() reloads)
    if particles["zeta_csv"] != "default":
        csv_path = Path(particles["zeta_csv"])
        if not csv_path.is_absolute() and base_dir is not None:
            csv_path = base_dir / csv_path
        if not csv_path.is_file():
            raise InputError("particles.zeta_csv", particles["zeta_csv"], "'default' or an existing CSV file")
        _check_zeta_csv(csv_path, particles["zeta_csv"])
        particles["zeta_csv"] = str(csv_path.resolve())
    _check_geometry(doc)
    return doc


def lognormal_size_classes(median_nm: float, geometric_sd: float, classes: int) -> list[dict]:
    """Discretise a log-normal number distribution of radii into ``classes`` equal-probability classes.

    ln a ~ N(mu, sigma^2), mu = ln(median_nm), sigma = ln(geometric_sd). Class k holds the quantile
    range (k/K, (k+1)/K] of the distribution, so every class has number fraction 1/K (equal counts:
    each class is as well sampled as the others at any particle count, which Gauss-Hermite nodes,
    with outer weights of 1e-4 at K = 8, are not). Its radius is the class's volume-mean radius
    (E[a^3 | class])^(1/3), so the mean particle volume, hence the suspension's volume (area)
    fraction and the solid volume of the deposit, equal the continuous distribution's exactly:
    E[a^3 ; a in (q_lo, q_hi)] = exp(3 mu + 9 sigma^2/2) [Phi(z_hi - 3 sigma) - Phi(z_lo - 3 sigma)].
    (In 2D the area is the second moment; the classes keep the third, the physical particle volume.)
    Returns [{radius_nm, fraction}], radii increasing.
    """
    from statistics import NormalDist

    nd = NormalDist()
    mu, sigma = math.log(median_nm), math.log(geometric_sd)
    out = []
    for k in range(classes):
        z_lo = nd.inv_cdf(k / classes) if k > 0 else -math.inf
        z_hi = nd.inv_cdf((k + 1) / classes) if k < classes - 1 else math.inf
        m3 = math.exp(3 * mu + 4.5 * sigma**2) * (nd.cdf(z_hi - 3 * sigma) - nd.cdf(z_lo - 3 * sigma)) * classes
        out.append({"radius_nm": round(m3 ** (1.0 / 3.0), 3), "fraction": 1.0 / classes})
    return out


def _check_geometry(doc: dict) -> None:
    dom, part = doc["domain"], doc["particles"]
    size = dom["size_um"]
    a_max = max(c["radius_nm"] for c in part["size_classes"]) * 1e-3
    if min(size) < 4 * a_max:
        raise InputError("domain.size_um", size, f"every side >= 4 x the largest radius = {4 * a_max:g} um")
    if part["positions_um"] is not None:
        for i, p in enumerate(part["positions_um"]):
            for d, (x, L) in enumerate(zip(p, size, strict=True)):
                lo = a_max if d == 1 else 0.0
                if not (lo <= x <= L - (a_max if d == 1 else 0.0)):
                    raise InputError(f"particles.positions_um[{i}][{d}]", x,
                                     f"in {lo:g} <= x <= {L - (a_max if d == 1 else 0.0):g} um (inside the box)")
        return
    y0 = dom["suspension"]["y_min_um"]
    if y0 < a_max:
        raise InputError("domain.suspension.y_min_um", y0, f">= the largest radius {a_max:g} um (particles start "
                         "above the cathode)")
    h = region_height_um(doc)
    if y0 + h > size[1] - a_max:
        raise InputError("domain.suspension.fraction", dom["suspension"]["fraction"],
                         f"a region that fits: {part['count']} particles at this fraction need y from {y0:g} to "
                         f"{y0 + h:.4g} um, the box allows {a_max:g}..{size[1] - a_max:g} um (raise the fraction, "
                         "lower the count or enlarge domain.size_um)")


def particle_area_or_volume_um(doc: dict) -> float:
    """Mean area (2D, pi a^2) or volume (3D) of one particle in um^2 / um^3."""
    dim = doc["domain"]["dimension"]
    tot = 0.0
    for c in doc["particles"]["size_classes"]:
        a = c["radius_nm"] * 1e-3
        tot += c["fraction"] * (math.pi * a * a if dim == 2 else 4.0 / 3.0 * math.pi * a**3)
    return tot


def region_height_um(doc: dict) -> float:
    """Height of the initial suspension region (um): count x particle size / (fraction x cross-section)."""
    dom = doc["domain"]
    size = dom["size_um"]
    cross = size[0] if dom["dimension"] == 2 else size[0] * size[2]
    return doc["particles"]["count"] * particle_area_or_volume_um(doc) / (dom["suspension"]["fraction"] * cross)


@dataclass(frozen=True)
class Scene:
    """A validated scene. ``data`` is the canonical dict (every key present, defaults filled)."""

    data: dict = field(repr=False)
    source: str = "inline"

    @property
    def name(self) -> str:
        return self.data["name"]

    @property
    def sha256(self) -> str:
        """SHA-256 of the canonical JSON of the validated scene (sorted keys)."""
        return hashlib.sha256(canonical_json(self.data).encode()).hexdigest()

    def to_dict(self) -> dict:
        return copy.deepcopy(self.data)

    @property
    def effect_names(self) -> list[str]:
        return [next(iter(e)) for e in self.data["effects"]]

    def effect_parameters(self, name: str) -> dict:
        for e in self.data["effects"]:
            if name in e:
                return dict(e[name])
        raise KeyError(name)

    def __repr__(self):
        return f"Scene(name={self.name!r}, sha256={self.sha256[:12]}..., source={self.source!r})"


def canonical_json(d: dict) -> str:
    return json.dumps(_canonical(d), sort_keys=True, separators=(",", ":"))


def _canonical(d):
    if isinstance(d, dict):
        return {k: _canonical(v) for k, v in d.items()}
    if isinstance(d, list):
        return [_canonical(v) for v in d]
    return d


def _check_zeta_csv(p: Path, given) -> None:
    """A zeta CSV that cannot be read (binary, empty, not pH,zeta_mV) is refused here, naming the key."""
    from .physics.zeta import ZetaCurve

    try:
        ZetaCurve.from_csv(p)
    except InputError as exc:
        raise InputError("particles.zeta_csv", given, f"a readable pH,zeta_mV CSV ({exc.field}: {exc.allowed})") from None
    except UnicodeDecodeError:
        raise InputError("particles.zeta_csv", given, "a text CSV with columns pH,zeta_mV (this one is binary)") from None
    except (ValueError, IndexError) as exc:
        raise InputError("particles.zeta_csv", given, f"a CSV with a header pH,zeta_mV and at least two rows "
                         f"({one_line(str(exc) or type(exc).__name__, 80)})") from None


def scene_from_dict(raw: dict, base_dir: str | Path | None = None, source: str = "inline") -> Scene:
    """Validate a scene given as a dict (the parsed YAML) and return a :class:`Scene`."""
    return Scene(_validate(copy.deepcopy(raw), Path(base_dir) if base_dir is not None else None), source)


def load_scene(path_or_name) -> Scene:
    """Load and validate a scene from a YAML file path, or a shipped scene by name (``default``)."""
    p = Path(path_or_name)
    if not p.exists() and NAME_RE.match(str(path_or_name)) and (SCENES_DIR / f"{path_or_name}.yaml").is_file():
        p = SCENES_DIR / f"{path_or_name}.yaml"
    if not p.is_file():
        shipped = ", ".join(sorted(q.stem for q in SCENES_DIR.glob("*.yaml")))
        raise InputError("scene", str(path_or_name), f"an existing YAML file or a shipped scene name ({shipped})")
    if p.stat().st_size > MAX_SCENE_BYTES:
        raise InputError("scene", str(p), f"a scene file of at most {MAX_SCENE_BYTES // 1000} kB")
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise InputError("scene", str(p), "a UTF-8 text YAML file (this one is binary)") from None
    if "\0" in text:
        raise InputError("scene", str(p), "a UTF-8 text YAML file (this one holds NUL bytes)")
    raw = load_yaml(text, str(p))
    return scene_from_dict(raw, base_dir=p.parent, source=str(p))


MAX_SCENE_BYTES = 1_000_000
MAX_YAML_NODES = 100_000  # nodes of the document with every alias expanded (a billion-laughs bomb is refused)
MAX_YAML_DEPTH = 64  # nesting of mappings and lists (the composer recurses: 10,000 levels overflow the stack)


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate keys (YAML allows them; the second would silently win)."""

    def construct_mapping(self, node, deep=False):
        seen: dict[Any, Any] = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue  # `<<: *anchor` merges defaults that the mapping's own keys may override
            key = self.construct_object(key_node, deep=True)
            try:
                hash(key)
            except TypeError:
                continue  # the base class reports unhashable keys
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {short(key)} (first at line {seen[key] + 1}); "
                    "each key may appear once", key_node.start_mark)
            seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)

    def compose_node(self, parent, index):
        self._depth = getattr(self, "_depth", 0) + 1
        try:
            if self._depth > MAX_YAML_DEPTH:
                raise yaml.composer.ComposerError(None, None, f"nested deeper than {MAX_YAML_DEPTH} levels",
                                                  self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


def _expanded_nodes(node, memo: dict) -> int:
    """Number of nodes of ``node`` with aliases expanded (memoised on shared nodes, so O(distinct nodes))."""
    key = id(node)
    if key in memo:
        return memo[key]
    memo[key] = MAX_YAML_NODES + 1  # a recursive alias counts as too large
    if isinstance(node, yaml.MappingNode):
        n = 1 + sum(_expanded_nodes(k, memo) + _expanded_nodes(v, memo) for k, v in node.value)
    elif isinstance(node, yaml.SequenceNode):
        n = 1 + sum(_expanded_nodes(v, memo) for v in node.value)
    else:
        n = 1
    memo[key] = min(n, 10 * MAX_YAML_NODES)
    return memo[key]


def load_yaml(text: str, source: str = "scene", field: str = "scene"):
    """Parse YAML text safely: duplicate keys refused, nesting and alias expansion bounded; errors as one
    InputError naming ``field`` (the option or key that gave the file) and ``source``."""
    try:
        loader = _StrictLoader(text)
        try:
            node = loader.get_single_node()
            if node is not None and _expanded_nodes(node, {}) > MAX_YAML_NODES:
                raise InputError(field, source, f"a YAML document of at most {MAX_YAML_NODES} values with its "
                                 "aliases expanded (anchors/aliases expand to too much)")
            return loader.construct_document(node) if node is not None else None
        finally:
            loader.dispose()
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise InputError(field, source, f"valid YAML{where}: {one_line(problem, 200)}") from None


def shipped_scenes() -> list[str]:
    return sorted(q.stem for q in SCENES_DIR.glob("*.yaml"))


def scene_reference_markdown() -> str:
    """docs/scenes.md: every scene key with unit, default and allowed range."""
    from .effects import REGISTRY

    def rows(prefix, spec):
        out = []
        for k, f in spec.items():
            d = "(required)" if f.default is None and f.kind == "name" else json.dumps(f.default)
            out.append(f"| `{prefix}{k}` | {f.unit or '-'} | {d} | {f.allowed()} | {f.doc} |")
        return out

    head = ["| key | unit | default | allowed | meaning |", "|---|---|---|---|---|"]
    lines = ["# Scene reference", "",
             "Generated from `epd.scene.SCHEMA` by `epd.scene.scene_reference_markdown()` "
             "(tests/test_scene.py keeps this file in sync). A scene is YAML; unknown keys, wrong types and "
             "out-of-range values are refused with the key path, the value and the allowed range.", "",
             "Shipped scenes: " + ", ".join(f"`{s}`" for s in shipped_scenes()) + " (workflow/epd/scenes/).", "",
             "## Top level", ""] + head + rows("", TOP_LEVEL)
    for sec, spec in SCHEMA.items():
        lines += ["", f"## {sec}", ""]
        if sec == "integrator":
            lines += ["`integrator: brownian` or `integrator: {style: dem}`.", ""]
        lines += head + rows(f"{sec}.", spec)
        if sec == "particles":
            lines += rows("particles.size_classes[i].", SIZE_CLASS)
            lines += ["| `particles.size_distribution` | - | null | a mapping {median_nm, geometric_sd, classes}; not "
                      "with size_classes | a log-normal number distribution of radii, discretised into equal-"
                      "probability classes whose radii keep the mean particle volume "
                      "(`epd.scene.lognormal_size_classes`) |"]
            lines += rows("particles.size_distribution.", SIZE_DISTRIBUTION)
            lines += ["| `particles.positions_um` | um | null | a list of `count` points [x, y(, z)] inside the box, "
                      "no overlaps (overlaps are refused) | explicit initial positions (single size only); "
                      "otherwise random sequential placement, no overlaps, from numerics.seed |"]
        if sec == "domain":
            lines += rows("domain.suspension.", SUSPENSION_REGION) + rows("domain.boundaries.", BOUNDARIES)
    lines += ["", "## effects", "",
              "A list; each item is a name or `{name: {parameter: value}}`. Default: "
              + ", ".join(f"`{e}`" for e in DEFAULT_EFFECTS) + ".", ""]
    for name, cls in REGISTRY.items():
        summary = (cls.__doc__ or "").strip().splitlines()[0]
        lines += [f"### `{name}`", "", summary, ""]
        if cls.requires or cls.requires_any:
            req = ", ".join(cls.requires) + (" one of " + "/".join(cls.requires_any) if cls.requires_any else "")
            lines += [f"Requires: {req}.", ""]
        if cls.parameters:
            lines += head + rows(f"effects.{name}.", cls.parameters)
            lines += [""]
    return "\n".join(lines).rstrip() + "\n"


def _field_json_schema(f: Field) -> dict:
    """The JSON Schema of one :class:`Field` (what :meth:`Field.check` accepts, as far as JSON Schema says it)."""

    def rng(s: dict) -> dict:
        if f.lo is not None:
            s["exclusiveMinimum" if f.lo_open else "minimum"] = f.lo
        if f.hi is not None:
            s["maximum"] = f.hi
        return s

    k = f.kind
    if k == "bool":
        s = {"type": "boolean"}
    elif k == "choice":
        s = {"enum": list(f.choices)}
    elif k == "name":
        s = {"type": "string", "pattern": NAME_RE.pattern}
    elif k == "text":
        s = {"type": "string", "pattern": TEXT_RE.pattern}
    elif k == "path_or_default":
        s = {"type": "string", "minLength": 1}
    elif k == "float_or_auto":
        s = {"oneOf": [{"const": "auto"}, rng({"type": "number"})]}
    elif k == "vector":
        s = {"type": "array", "items": rng({"type": "number"}), "minItems": min(f.length), "maxItems": max(f.length)}
    else:
        s = rng({"type": "integer" if k == "int" else "number"})
    if f.nullable:
        s = {"oneOf": [{"type": "null"}, s]}
    desc = f.doc + (f" [{f.unit}]" if f.unit else "")
    out = {"description": desc, **s}
    if f.default is not None:
        out["default"] = f.default
    return out


def _object_json_schema(spec: dict[str, Field], extra: dict | None = None, required=()) -> dict:
    props = {k: _field_json_schema(f) for k, f in spec.items()}
    props.update(extra or {})
    out = {"type": "object", "properties": props, "additionalProperties": False}
    if required:
        out["required"] = list(required)
    return out


def json_schema() -> dict:
    """The scene schema as JSON Schema (draft 2020-12), generated from :data:`SCHEMA`.

    For editors and for other schemas (the campaign config's axes name scene keys). It says what
    JSON Schema can say: types, ranges, choices, unknown keys; the cross-key rules (fractions that
    sum to 1, regions that fit the box, effect requirements) stay in :func:`scene_from_dict`.
    The committed copy is ``epd/schema/scene.schema.json`` (kept in sync by tests/test_campaign.py).
    """
    from .effects import REGISTRY

    effect_items = [{"enum": list(REGISTRY)}]
    for name, cls in REGISTRY.items():
        effect_items.append({"type": "object", "properties": {name: _object_json_schema(cls.parameters)},
                             "required": [name], "additionalProperties": False})
    vec = {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 3}
    props = {k: _field_json_schema(f) for k, f in TOP_LEVEL.items()}
    for sec, spec in SCHEMA.items():
        if sec == "particles":
            props[sec] = _object_json_schema(spec, {
                "size_classes": {"type": "array", "minItems": 1, "maxItems": MAX_SIZE_CLASSES,
                                 "items": _object_json_schema(SIZE_CLASS, required=tuple(SIZE_CLASS))},
                "size_distribution": {"oneOf": [{"type": "null"}, _object_json_schema(
                    SIZE_DISTRIBUTION, required=("median_nm", "geometric_sd"))],
                    "description": "log-normal number distribution of radii, discretised into equal-probability "
                                   "size classes (not with size_classes)"},
                "positions_um": {"oneOf": [{"type": "null"}, {"type": "array", "items": vec}],
                                 "description": "explicit initial positions [x, y(, z)] in um (single size only)"},
            })
        elif sec == "domain":
            props[sec] = _object_json_schema(spec, {"suspension": _object_json_schema(SUSPENSION_REGION),
                                                    "boundaries": _object_json_schema(BOUNDARIES)})
        elif sec == "integrator":
            style = _field_json_schema(spec["style"])
            props[sec] = {"oneOf": [{k: v for k, v in style.items() if k != "default"},
                                    _object_json_schema(spec)], "description": style["description"]}
        else:
            props[sec] = _object_json_schema(spec)
    props["effects"] = {"type": "array", "items": {"oneOf": effect_items}, "default": list(DEFAULT_EFFECTS),
                        "description": "effects to simulate: names or one-key mappings {name: {parameter: value}}"}
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "$id": "epd-scene.schema.json",
            "title": "epd scene", "type": "object", "properties": props, "required": ["name"],
            "additionalProperties": False}
