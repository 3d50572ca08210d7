"""A campaign: a base scene swept over axes of scene keys, with replica seeds, into run points.

A campaign is one mapping in the workflow config (``config["campaigns"][name]``; schema:
``workflow/schemas/config.schema.yaml``)::

    fig4a:
      base_scene: paper_stable            # shipped scene name, or a YAML path (relative to the work dir)
      set: {numerics.state_bins: 4}       # fixed overrides of scene keys (optional)
      axes:                               # the diagram's axes, in order (x, then y): any scene keys
        suspension.mg_mM: {start: 0.01, stop: 10, num: 7, scale: log}
        domain.suspension.fraction: [0.1, 0.2, 0.3]
      seeds: [1, 2]                       # replicas: numerics.seed of each run
      preset: fast                        # optional: written as numerics.preset; it replaces the base
                                          # scene's values of the preset's keys (set/axes/points still win)
      stop: decided                       # optional: written as process.stop (runs may end once their
                                          # state is decided, docs/analysis.md); default duration
      tasks: 1                            # MPI tasks per run (optional; default 1)
      mpi_points: [{suspension.mg_mM: 0.5}]   # points run on mpi_tasks tasks (optional)
      max_runs: 1000                      # points x seeds allowed, checked before expanding (optional;
                                          # epd.campaign.config.MAX_RUNS when absent)

Instead of ``axes``, a campaign may list its points explicitly (``points:``), for scenes that differ
in several keys at once (the paper's Fig. 3 triplet)::

    fig3:
      base_scene: paper_stable
      points:                             # each a mapping of overrides (scene key -> value)
        - {label: stable}                 # optional label (the table's and figure's name of the point)
        - {label: flocculated, suspension.mg_mM: 0.5, suspension.ph0: 3.0}
        - {label: coagulated, suspension.mg_mM: 8.0}
      seeds: [1, 2, 3]

The keys of all points are the campaign's columns (a point that does not set a key leaves the base
scene's value; its column is empty). Labels are distinct; a point without one is labelled by its
position (``1``, ``2``, ...). ``mpi_points`` then names points by override keys or by ``label``.

A point is one combination of axis values (or one entry of ``points``); its id is ``p`` + 12 hex digits of the SHA-256 of
the canonical JSON of its scene (the base scene's YAML content with the overrides applied, without
name, description and seed) and of the content of every file the scene reads (a zeta CSV: its bytes,
not its path). Editing the base scene, an override or a file it reads changes every id (all points
rerun); editing one axis value adds new ids for the new values only. Comments in the base scene
change nothing.

Each point scene is validated here (with the scene schema, :func:`epd.scene.scene_from_dict`)
when the campaign is loaded, so a bad axis key or value fails before any job starts, with one
line naming the campaign, the point and the key. ``numerics.preset`` is left to the run (it is
validated when the point scene is written and run).
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from ..errors import InputError
from ..scene import NAME_RE, SCENES_DIR, canonical_json, scene_from_dict
from .config import check_campaign_size

#: keys a campaign never sets through axes/set: they are the campaign's own
RESERVED_KEYS = ("name", "description", "numerics.seed", "numerics.preset", "process.stop")
#: the campaign's ``stop`` values (epd.analysis.decided.STOP_RULES); ``decided`` enters every point scene
STOP_RULES = ("duration", "decided")


@dataclass(frozen=True)
class Point:
    """One point of a campaign: its id, axis values and the scene dict it runs (without seed)."""

    id: str
    axes: dict
    scene: dict = field(repr=False)
    tasks: int = 1
    label: str | None = None
    seeds: tuple[int, ...] | None = None  # this point's replicas, when it has fewer than the campaign's

    def run_scene(self, seed: int) -> dict:
        """The scene of the run of this point with ``seed`` (numerics.seed set)."""
        d = copy.deepcopy(self.scene)
        d.setdefault("numerics", {})["seed"] = int(seed)
        return d


@dataclass(frozen=True)
class Run:
    """One run: a point and a seed; ``key`` is its folder name below ``runs/<point id>/``."""

    point: Point
    seed: int

    @property
    def key(self) -> str:
        return f"seed{self.seed}_np{self.point.tasks}"


@dataclass(frozen=True)
class Campaign:
    """A loaded campaign: its points (the grid of the axes, the last axis varying fastest) and seeds."""

    name: str
    spec: dict = field(repr=False)
    base_path: Path
    points: tuple[Point, ...]
    seeds: tuple[int, ...]

    @property
    def axes(self) -> list[str]:
        """The columns of the campaign: its axis keys, or for ``points:`` the keys the points set."""
        if "axes" in self.spec:
            return list(self.spec["axes"])
        keys: list[str] = []
        for p in self.points:
            keys += [k for k in p.axes if k not in keys]
        return keys

    @property
    def explicit_points(self) -> bool:
        """True for a campaign of ``points:`` (labelled points) rather than a grid of ``axes:``."""
        return "points" in self.spec

    @property
    def runs(self) -> list[Run]:
        return [Run(p, s) for p in self.points for s in self.point_seeds(p)]

    def point_seeds(self, p: Point) -> tuple[int, ...]:
        """The seeds of point ``p``: its own ``seeds:`` (explicit points only) or the campaign's."""
        return p.seeds if p.seeds is not None else self.seeds

    def point(self, pid: str) -> Point:
        for p in self.points:
            if p.id == pid:
                return p
        raise KeyError(f"campaign {self.name!r} has no point {pid!r}")

    def run_plan(self, pid: str) -> RunPlan | None:
        """What one run of point ``pid`` costs before it runs: its time step, steps and particles
        (:func:`epd.deck.time_step_plan`, without tables; the campaign's ``steps`` when fewer), the same
        for every seed. None when the deck would be refused (:meth:`refusal` says why)."""
        plan = self._plan_or_refusal(pid)
        return plan if isinstance(plan, RunPlan) else None

    def refusal(self, pid: str) -> str | None:
        """Why point ``pid``'s deck would be refused at build (the line its run job would stop with), or None."""
        plan = self._plan_or_refusal(pid)
        return plan if isinstance(plan, str) else None

    def _plan_or_refusal(self, pid: str) -> RunPlan | str:
        key = (pid, self.spec.get("steps"))
        if key not in _PLANS:
            _PLANS[key] = _run_plan(self.point(pid), self.spec.get("steps"), self.base_path.parent)
        return _PLANS[key]

    def run_priority(self, pid: str) -> int:
        """The Snakemake priority of point ``pid``'s runs: 100 log10 of their atom-steps per MPI task
        (:meth:`run_plan`; one unit is 2.3 %), so that with more runs than cores the longest start first
        and the short ones fill in around them (a campaign's wall time is then close to its total CPU /
        cores). Logarithmic to keep the numbers small for the ILP scheduler's objective; 0 for a point
        whose deck would be refused.
        """
        plan = self.run_plan(pid)
        return 0 if plan is None else int(100 * math.log10(1 + plan.atom_steps / max(1, self.point(pid).tasks)))

    def manifest(self) -> dict:
        """What the aggregate table needs: axes, seeds and per point its axis values and tasks."""
        return {"campaign": self.name, "axes": self.axes, "seeds": list(self.seeds),
                "base_scene": str(self.base_path), "preset": self.spec.get("preset"),
                "figure": self.spec.get("figure", {}),
                "points": [{"id": p.id, "axes": p.axes, "tasks": p.tasks, "seeds": list(self.point_seeds(p)),
                            **({"label": p.label} if p.label else {})}
                           for p in self.points]}


#: the simulated time (s) at which ``epd plan`` expects a run whose scene asks for ``process.stop: decided`` and
#: whose bulk felt landscape has no barrier to stop (docs/analysis.md: twice the latest stop, 19 ms, of the validation runs)
PLANNED_STOP_S = 0.04


@dataclass(frozen=True)
class RunPlan:
    """One run's size before it runs: time step (s), steps and particles; ``full_steps`` of its whole duration
    when the decided-stop rule is expected to end it at ``stop_s`` (``steps`` then counts up to there)."""

    dt_s: float
    steps: int
    particles: int
    full_steps: int | None = None
    stop_s: float | None = None

    @property
    def atom_steps(self) -> int:
        return self.particles * self.steps


#: (point id, campaign steps) -> plan, or why its deck would be refused: a point id hashes its scene, so
#: either holds for every seed
_PLANS: dict[tuple[str, int | None], RunPlan | str] = {}


def _run_plan(point: Point, steps: int | None, base_dir: Path) -> RunPlan | str:
    from ..deck import time_step_and_regime
    from ..errors import UserError
    from ..scene import scene_from_dict

    try:
        scene = scene_from_dict(point.run_scene(1), base_dir=base_dir)  # dt does not depend on the seed
        dt_s, n_steps, regime = time_step_and_regime(scene)
    except (UserError, ValueError, OSError) as exc:  # InputError is a ValueError
        return " ".join(str(exc).split()) or type(exc).__name__
    data = scene.to_dict()
    n = min(n_steps, int(steps)) if steps else n_steps
    particles = int(data["particles"]["count"])
    if data["process"].get("stop") == "decided" and regime == "coagulated":
        # the rule's third condition holds in the bulk: the run is expected to stop at PLANNED_STOP_S
        stop = min(n, max(1, int(math.ceil(PLANNED_STOP_S / dt_s))))
        return RunPlan(dt_s, stop, particles, full_steps=n, stop_s=stop * dt_s)
    return RunPlan(dt_s, n, particles)


def axis_values(key: str, spec) -> list:
    """The values of one axis: a list, ``{values: [...]}`` or ``{start, stop, num, scale}``."""
    if isinstance(spec, list):
        vals = list(spec)
    elif isinstance(spec, dict) and "values" in spec:
        vals = list(spec["values"])
    elif isinstance(spec, dict):
        start, stop, num = float(spec["start"]), float(spec["stop"]), int(spec["num"])
        # the value quoted is start and stop only: Snakemake's validate adds the schema's defaults to the spec
        if not (math.isfinite(start) and math.isfinite(stop)):
            raise InputError(f"axes.{key}", {"start": start, "stop": stop}, "finite start and stop")
        if spec.get("scale", "linear") == "log":
            if start <= 0 or stop <= 0:
                raise InputError(f"axes.{key}", {"start": start, "stop": stop}, "start and stop > 0 for scale: log")
            vals = np.geomspace(start, stop, num)
        else:
            vals = np.linspace(start, stop, num)
        # 6 significant digits: names and tables stay readable, hashes stable across platforms
        vals = [float(f"{v:.6g}") for v in vals]
    else:
        raise InputError(f"axes.{key}", spec, "a list of values, {values: [...]} or {start, stop, num, scale}")
    if not vals:
        raise InputError(f"axes.{key}", spec, "at least one value")
    if len(set(map(json.dumps, vals))) != len(vals):
        raise InputError(f"axes.{key}", vals, "distinct values")
    return vals


def set_key(d: dict, dotted: str, value) -> None:
    """Set ``a.b.c`` in the nested dict ``d`` (creating mappings); the scene's integrator shorthand is kept."""
    parts = dotted.split(".")
    cur = d
    for i, p in enumerate(parts[:-1]):
        nxt = cur.get(p)
        if isinstance(nxt, str) and p == "integrator":  # `integrator: brownian` -> {style: brownian}
            nxt = {"style": nxt}
        if nxt is None:
            nxt = {}
        if not isinstance(nxt, dict):
            raise InputError(".".join(parts[: i + 1]), nxt, "a mapping (the key path goes below it)")
        cur[p] = nxt
        cur = nxt
    cur[parts[-1]] = copy.deepcopy(value)


def point_id(scene: dict) -> str:
    """``p`` + 12 hex digits of the SHA-256 of the canonical JSON of a point scene (name/description ignored),
    where a file the scene names (:func:`epd.content.input_files`) stands as the SHA-256 of its bytes, not its
    path: a changed zeta CSV is a new point, the same CSV elsewhere the same point (a scene that names no file
    keeps the id it had before files entered the id)."""
    from ..content import input_hashes

    body = {k: v for k, v in scene.items() if k not in ("name", "description")}
    files = input_hashes(scene)
    if files:
        body = copy.deepcopy(body)
        for key, v in files.items():
            set_key(body, key, {"sha256": v["sha256"]})
    return "p" + hashlib.sha256(canonical_json(body).encode()).hexdigest()[:12]


def resolve_base_scene(base: str, workdir: Path, also: tuple[Path, ...] = ()) -> Path:
    """A shipped scene name or a path (relative to ``workdir``, else to a folder in ``also``) -> the YAML file."""
    for d in (workdir, *also):
        p = Path(base) if Path(base).is_absolute() else d / base
        if p.is_file():
            return p.resolve()
    if NAME_RE.match(base) and (SCENES_DIR / f"{base}.yaml").is_file():
        return SCENES_DIR / f"{base}.yaml"
    raise InputError("base_scene", base, "a shipped scene name or an existing scene YAML file")


def _read_yaml(path: Path) -> dict:
    from ..scene import MAX_SCENE_BYTES, load_yaml

    if path.stat().st_size > MAX_SCENE_BYTES:
        raise InputError("base_scene", str(path), f"a scene file of at most {MAX_SCENE_BYTES} bytes")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise InputError("base_scene", str(path), "a UTF-8 text YAML file (this one is binary)") from None
    # the scene's own strict loader: a duplicate key, deep nesting or an alias bomb is refused, as in `epd run`
    data = load_yaml(text, str(path), field="base_scene")
    if not isinstance(data, dict):
        raise InputError("base_scene", str(path), "a scene mapping")
    return data


def _absolute_zeta(scene: dict, base_dir: Path) -> None:
    # the point scene lives elsewhere: a file it reads (a zeta CSV) relative to the base scene becomes absolute
    from ..content import input_files

    for key, p in input_files(scene).items():
        if not p.is_absolute():
            set_key(scene, key, str((base_dir / p).resolve()))


def _matches(point_axes: dict, where: dict) -> bool:
    return all(k in point_axes and _same(point_axes[k], v) for k, v in where.items())


def _same(a, b) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=0.0)
    return a == b


def _with_label(axes: dict, label) -> dict:
    return {**axes, "label": label} if label is not None else axes


def _combinations(spec: dict) -> tuple[list[dict], list, list]:
    """The points' overrides, labels and own seeds: the grid of ``axes`` (labels and seeds None) or the list
    ``points`` (each may give ``seeds:``, a list of the campaign's seeds, for a point too costly for all)."""
    if ("axes" in spec) == ("points" in spec):
        raise InputError("axes", None, "either axes (a grid) or points (a list of overrides), not both or neither")
    if "axes" in spec:
        keys = list(spec["axes"])
        grids = [axis_values(k, spec["axes"][k]) for k in keys]
        n = math.prod(map(len, grids))
        return [dict(zip(keys, c, strict=True)) for c in itertools.product(*grids)], [None] * n, [None] * n
    items = spec["points"]
    if not isinstance(items, list) or not items:
        raise InputError("points", items, "a non-empty list of mappings (scene key -> value, optional label)")
    combos, labels, own_seeds = [], [], []
    for i, item in enumerate(items):
        if not isinstance(item, dict):
            raise InputError(f"points[{i}]", item, "a mapping of scene keys to values (optional label)")
        item = dict(item)
        label = item.pop("label", None)
        label = str(i + 1) if label is None else label
        if not isinstance(label, str) or not NAME_RE.match(label) or len(label) > 40:
            raise InputError(f"points[{i}].label", label, "1-40 characters from [A-Za-z0-9_-]")
        if label in labels:
            raise InputError(f"points[{i}].label", label, "distinct labels")
        seeds = item.pop("seeds", None)
        if seeds is not None:
            allowed = [int(x) for x in spec.get("seeds", [])]
            if (not isinstance(seeds, list) or not seeds or len(set(seeds)) != len(seeds)
                    or any(not isinstance(x, int) or x not in allowed for x in seeds)):
                raise InputError(f"points[{i}].seeds", seeds, f"distinct seeds of the campaign's {allowed}")
            seeds = tuple(int(x) for x in seeds)
        combos.append(item)
        labels.append(label)
        own_seeds.append(seeds)
    return combos, labels, own_seeds


def load_campaign(name: str, spec: dict, workdir: str | Path = ".", validate_scenes: bool = True,
                  also: tuple = ()) -> Campaign:
    """Expand and check one campaign of the config. Raises :class:`InputError` naming the campaign.

    ``base_scene`` paths are relative to ``workdir``, else to the folders in ``also`` (the Snakefile's).
    """
    try:
        return _load(name, spec, Path(workdir), validate_scenes, tuple(Path(a) for a in also))
    except InputError as exc:
        raise InputError(f"campaign {name}: {exc.field}", exc.value, exc.allowed) from None


def _load(name: str, spec: dict, workdir: Path, validate_scenes: bool, also: tuple[Path, ...]) -> Campaign:
    if not NAME_RE.match(name) or len(name) > 40:
        raise InputError("name", name, "1-40 characters from [A-Za-z0-9_-]")
    if not isinstance(spec, dict):
        raise InputError("campaign", spec, "a mapping (base_scene, axes or points, seeds, ...)")
    check_campaign_size(name, spec)  # before anything is expanded: 10^6 points are refused, not built
    for key in ("base_scene", "seeds"):
        if key not in spec:
            raise InputError(key, None, f"a {key} key in the campaign")
    if not isinstance(spec["seeds"], list) or not spec["seeds"] or any(
            isinstance(s, bool) or not isinstance(s, int) or not 1 <= s <= 2**31 - 1 for s in spec["seeds"]):
        raise InputError("seeds", spec["seeds"], "a non-empty list of integers from 1 to 2147483647")
    base_path = resolve_base_scene(spec["base_scene"], workdir, also)
    base = _read_yaml(base_path)
    _absolute_zeta(base, base_path.parent)
    combos, labels, own_seeds = _combinations(spec)
    for where, key in [("set", k) for k in spec.get("set", {})] + [("axes", k) for c in combos for k in c]:
        if key in RESERVED_KEYS:
            raise InputError(f"{where}.{key}", key, "not a campaign key (seeds and preset have their own keys, as has stop)")
    _check_set_once(spec, combos)
    stop = spec.get("stop", "duration")
    if stop not in STOP_RULES:
        raise InputError("stop", stop, f"one of {', '.join(STOP_RULES)}")
    if spec.get("preset") is not None:
        _drop_preset_keys(base, spec["preset"])
    for key, value in spec.get("set", {}).items():
        set_key(base, key, value)
    keys = list(dict.fromkeys(k for c in combos for k in c))
    tasks = int(spec.get("tasks", 1))
    mpi_tasks = int(spec.get("mpi_tasks", 2))
    mpi_points = list(spec.get("mpi_points", []))
    for w in mpi_points:
        for k in w:
            if k not in keys and not (k == "label" and labels[0] is not None):
                raise InputError(f"mpi_points.{k}", w[k], "a key of axes" if "axes" in spec else "a key of points or label")
    points, seen = [], {}
    for axes, label, pseeds in zip(combos, labels, own_seeds, strict=True):
        scene = copy.deepcopy(base)
        for k, v in axes.items():
            set_key(scene, k, v)
        _absolute_zeta(scene, base_path.parent)  # a file named by set/axes: relative to the base scene too
        if spec.get("preset") is not None:
            set_key(scene, "numerics.preset", spec["preset"])
        if stop != "duration":  # written only when asked: the points of campaigns without it keep their ids
            set_key(scene, "process.stop", stop)
        pid = point_id(scene)
        scene["name"] = f"{name}_{pid}"
        # sorted keys: the order of the axes (which is x, which is y) reruns nothing
        values = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in sorted(axes.items()))
        scene["description"] = f"campaign {name} point " + (f"{label}: " if label else "") + values
        scene["description"] = "".join(c for c in scene["description"] if c.isalnum() or c in " _.,;:()+/=%-")[:200]
        if validate_scenes:
            check = copy.deepcopy(scene)
            check.get("numerics", {}).pop("preset", None)  # the preset key belongs to the run's epd
            try:
                scene_from_dict(check, base_dir=base_path.parent)
            except InputError as exc:
                where = ", ".join(f"{k}={v}" for k, v in sorted(_with_label(axes, label).items()))
                raise InputError(f"point ({where}): {exc.field}", exc.value, exc.allowed) from None
        if pid in seen:
            raise InputError("axes" if label is None else "points", axes,
                             f"points with distinct scenes (same scene as {seen[pid]})")
        seen[pid] = axes
        n = mpi_tasks if any(_matches(_with_label(axes, label), w) for w in mpi_points) else tasks
        points.append(Point(pid, axes, scene, n, label, pseeds))
    for w in mpi_points:
        if not any(_matches(_with_label(p.axes, p.label), w) for p in points):
            raise InputError("mpi_points", w, "axis values of a point of the grid")
    seeds = tuple(int(s) for s in spec["seeds"])
    if len(set(seeds)) != len(seeds):
        raise InputError("seeds", list(seeds), "distinct seeds")
    return Campaign(name, spec, base_path, tuple(points), seeds)


def _overlaps(a: str, b: str) -> bool:
    """True when scene keys ``a`` and ``b`` set the same value (equal, or one a mapping holding the other)."""
    return a == b or a.startswith(b + ".") or b.startswith(a + ".")


def _check_set_once(spec: dict, combos: list[dict]) -> None:
    """Refuse a ``set:`` value that no point runs with: a key an axis also gives (the axis wins silently at
    every point), or one that every explicit point overrides (a point's own value is how ``points:`` campaigns
    vary a key from a common default, which the points that do not name it keep). Refuse also a point or grid
    giving one key twice (a key and a mapping holding it)."""
    where = "axes" if "axes" in spec else "points"
    for f in spec.get("set") or {}:
        over = [next((k for k in c if _overlaps(k, f)), None) for c in combos]
        if combos and all(over):
            raise InputError(f"set.{f}", spec["set"][f], f"a key not also given by {where} ({where} set {over[0]}"
                             + (" at every point" if where == "points" else "") + ")")
    for c in combos[:1] if where == "axes" else combos:
        keys = list(c)
        for i, k in enumerate(keys):
            for other in keys[i + 1:]:
                if _overlaps(k, other):
                    raise InputError(f"{where}.{other}", c[other], f"a key not inside another key of {where} ({k})")


def _drop_preset_keys(base: dict, preset: str) -> None:
    """Remove from the base scene's ``numerics`` the keys that ``preset`` sets.

    A campaign's ``preset`` is its statement of the resolution it runs at, so it replaces the base
    scene's own values of the preset's keys (a shipped scene states ``dt_safety: 1`` for users who
    run it alone). The campaign's ``set``, ``axes`` and ``points`` are applied afterwards and win.
    """
    from ..presets import PRESETS

    if preset not in PRESETS:
        raise InputError("preset", preset, f"one of {', '.join(sorted(PRESETS))}")
    numerics = base.get("numerics")
    if isinstance(numerics, dict):
        for key in PRESETS[preset]:
            numerics.pop(key, None)


def write_point_scene(scene: dict, path: str | Path, base_dir: str | Path | None = None, comments=()) -> Path:
    """Write a run's scene as YAML after validating it with the installed epd (preset included).

    Raises :class:`InputError` (one line: key, value, allowed range) for what this epd cannot run.
    """
    scene_from_dict(scene, base_dir=base_dir)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    head = ["# written by epd.campaign; do not edit (edit the campaign or its base scene)", *comments]
    tmp = path.with_suffix(".yaml.tmp")
    tmp.write_text("\n".join(f"# {c}" if not c.startswith("#") else c for c in head) + "\n"
                   + yaml.safe_dump(scene, sort_keys=False))
    tmp.replace(path)
    return path


def write_scene_job(scene: dict, path, log, base_dir=None, comments=()) -> None:
    """The campaign_scene rule: write the scene, or the one-line error into ``log`` and fail."""
    try:
        write_point_scene(scene, path, base_dir, comments)
    except InputError as exc:
        Path(log).write_text(f"epd campaign: scene {path}: {exc}\n")
        # an Exception (not SystemExit, which hangs a snakemake run: job): snakemake reports it and goes on
        raise RuntimeError(f"epd campaign: scene {path}: {exc} (log {log})") from None
    Path(log).write_text(f"wrote {path}\n")


def write_json_job(data: dict, path, log) -> None:
    """The campaign_manifest rule: write ``data`` as JSON."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=2) + "\n")
    Path(log).write_text(f"wrote {path}\n")
