"""Reading LAMMPS text dumps frame by frame with MDAnalysis (format ``LAMMPSDUMP``).

(Over 400 lines on purpose: the structural scan that finds a corrupt frame, the frame reader and the
run.json metadata are one reader; MDAnalysis alone drops a truncated frame silently, so they must agree.)

:class:`DumpTrajectory` wraps an MDAnalysis ``Universe`` built from a ``dump custom`` file with
at least ``id``, ``type`` and coordinates (``x y z``, or scaled/unwrapped forms), and optionally
``radius`` (or ``diameter``) and the per-atom state columns of the run-output contract
(``d_pH d_zeta_V d_kappa_per_m``, SI). It yields :class:`Frame` objects in SI units, one at a
time: memory does not grow with the number of frames.

Units. Lengths in the dump are in ``length_unit`` (``um`` for our runs, LAMMPS ``units micro``;
also ``m``, ``nm``, ``A``). Time is ``step * dt_s``. Both come from the run's ``run.json`` when it
is found beside the dump (or given), else from the arguments. Without a ``radius`` column every
particle gets ``radius_m`` (default: run.json ``interaction.radius_m``, else the paper's 420 nm).

What MDAnalysis does not give and this module adds:

- the box's periodic flags and its lower corner: they are read from the ``ITEM: BOX BOUNDS``
  header (MDAnalysis translates positions so that the box starts at the origin; the lower corner
  is added back, so the cathode stays at y = 0);
- a structural scan of the whole file before reading: MDAnalysis silently drops a truncated last
  frame and misreads every frame after a frame with missing lines. The scan finds the first bad
  frame; frames before it are read normally and the problem is reported as
  :class:`DumpFrameError` ``<file>: frame <k> (step <s>): <reason>`` (k counts from 0).
  A value that cannot be parsed inside a frame is reported the same way when the frame is read.

Dimension: 2 when run.json says so, or (``dimension=None``) when every z coordinate of the
first frame is the same; 2D frames carry x, y only.
"""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .. import lammps_units as U
from ..constants import (
    H_MIN_DEFAULT,
    TEMPERATURE,
    WATER_EPS_R,
    ZRO2_HAMAKER,
    ZRO2_RADIUS,
)
from ..errors import InputError

# our runs' length unit is the deck's (epd.lammps_units: units micro, um); the others are for foreign dumps
LENGTH_UNITS_M = {"m": 1.0, "um": U.LENGTH, "nm": 1e-9, "A": 1e-10}
# LAMMPS unit styles -> length unit of their dumps (only those a run.json may name)
_LAMMPS_STYLE_LENGTH = {U.UNITS: "um", "si": "m", "nano": "nm", "real": "A", "metal": "A"}

#: per-atom state columns of the run-output contract (SI), read when present
STATE_COLUMNS = ("d_pH", "d_zeta_V", "d_kappa_per_m")
_COORD_SETS = (("x", "y", "z"), ("xs", "ys", "zs"), ("xu", "yu", "zu"), ("xsu", "ysu", "zsu"))

# Paper / shared/physics.md defaults used when neither run.json nor the caller gives a value
DEFAULT_ZETA_V = 0.035  # +35 mV at pH 4 (paper Fig. 1, Table I)
DEFAULT_KAPPA_PER_M = 1.0 / 10e-9  # 1/kappa = 10 nm, the middle of the paper's 38..2.7 nm range


class DumpFrameError(ValueError):
    """A dump frame that cannot be read: ``<file>: frame <k> (step <s>): <reason>``.

    ``frame`` counts from 0; ``good_frames`` is the number of frames before it that are readable.
    """

    def __init__(self, path, frame: int, reason: str, step: int | None = None, good_frames: int | None = None):
        self.path = str(path)
        self.frame = int(frame)
        self.step = step
        self.reason = str(reason)
        self.good_frames = int(frame if good_frames is None else good_frames)
        where = f"frame {self.frame}" + (f" (step {step})" if step is not None else "")
        super().__init__(f"{self.path}: {where}: {self.reason}")


@dataclass(frozen=True)
class Interaction:
    """Bulk pair-interaction parameters (SI), as in run.json ``interaction``.

    Per-atom ``d_zeta_V`` / ``d_kappa_per_m`` columns override ``zeta_V`` / ``kappa_per_m``.
    ``source`` says where the values came from ("run.json", "scene", "arguments", "defaults").
    """

    radius_m: float = ZRO2_RADIUS
    hamaker_J: float = ZRO2_HAMAKER
    eps_r: float = WATER_EPS_R
    temperature_K: float = TEMPERATURE
    h_min_m: float = H_MIN_DEFAULT
    zeta_V: float = DEFAULT_ZETA_V
    kappa_per_m: float = DEFAULT_KAPPA_PER_M
    source: str = "defaults"
    # the pair effects and table cutoff of the run (epd.pair_potential); None: not known (a foreign dump), the
    # analysis then uses van_der_waals + double_layer, not cut, and says so
    pair_effects: tuple | None = None  # ((name, ((param, value), ...)), ...)
    cutoff_h_m: float | None = None
    # (zeta_V, kappa_per_m) of each state bin and the number of size classes: atom type t is bin
    # (t - 1) // n_size_classes, the state the pair tables used; None: use the per-atom columns
    state_bins: tuple | None = None
    n_size_classes: int = 1

    def __post_init__(self):
        for name in ("radius_m", "hamaker_J", "eps_r", "temperature_K", "h_min_m", "kappa_per_m"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise InputError(f"interaction.{name}", v, "a finite number > 0 (SI)")
        if not (isinstance(self.zeta_V, (int, float)) and math.isfinite(self.zeta_V) and abs(self.zeta_V) < 1.0):
            raise InputError("interaction.zeta_V", self.zeta_V, "a finite potential |zeta| < 1 V")

    @classmethod
    def from_mapping(cls, d: dict, source: str) -> Interaction:
        keys = {k: d[k] for k in ("radius_m", "hamaker_J", "eps_r", "temperature_K", "h_min_m", "zeta_V", "kappa_per_m")
                if k in d and d[k] is not None}
        pe = d.get("pair_effects")
        pe = None if pe is None else tuple((n, tuple(sorted(dict(p or {}).items()))) for n, p in dict(pe).items())
        cut = d.get("cutoff_h_m")
        bins = d.get("state_bins")
        return cls(**{k: float(v) for k, v in keys.items()}, source=source, pair_effects=pe,
                   cutoff_h_m=None if cut is None else float(cut),
                   state_bins=None if bins is None else tuple((float(z), float(k)) for z, k in bins),
                   n_size_classes=int(d.get("n_size_classes") or 1))

    @property
    def known(self) -> bool:
        """True when the DLVO parameters were given (run.json, scene or arguments), not defaults."""
        return self.source != "defaults"

    def to_dict(self) -> dict:
        out = {k: getattr(self, k) for k in ("radius_m", "hamaker_J", "eps_r", "temperature_K", "h_min_m",
                                             "zeta_V", "kappa_per_m", "source")}
        out["pair_effects"] = None if self.pair_effects is None else {n: dict(p) for n, p in self.pair_effects}
        out["cutoff_h_m"] = self.cutoff_h_m
        out["state_bins"] = None if self.state_bins is None else [list(b) for b in self.state_bins]
        out["n_size_classes"] = self.n_size_classes
        from .bonds import potential_description

        out["potential"] = potential_description(self)
        return out


@dataclass
class Frame:
    """One configuration in SI units.

    positions_m (N, d) float64, d = ``dimension`` (2: x, y); radii_m (N,); ids, types (N,);
    box_lo_m, box_hi_m (d,); periodic (d,) bool; columns: extra per-atom arrays (N,) by dump
    column name (e.g. ``d_zeta_V``). ``time_s`` is None when dt is unknown. ``cache`` holds
    per-frame intermediate results shared by analyses (neighbours, cells, deposit, bonds).
    """

    positions_m: np.ndarray
    radii_m: np.ndarray
    box_lo_m: np.ndarray
    box_hi_m: np.ndarray
    periodic: np.ndarray
    index: int = 0
    step: int = 0
    time_s: float | None = None
    ids: np.ndarray | None = None
    types: np.ndarray | None = None
    columns: dict = field(default_factory=dict)
    cathode_y_m: float = 0.0
    interaction: Interaction = field(default_factory=Interaction)
    source: str = ""
    cache: dict = field(default_factory=dict, repr=False)
    has_cathode: bool = True

    def __post_init__(self):
        self.positions_m = np.asarray(self.positions_m, dtype=float)
        if self.positions_m.ndim != 2 or self.positions_m.shape[1] not in (2, 3):
            raise InputError("positions_m", self.positions_m.shape, "an (N, 2) or (N, 3) array")
        n, d = self.positions_m.shape
        self.radii_m = np.broadcast_to(np.asarray(self.radii_m, dtype=float), (n,)).copy()
        if n and not np.all(self.radii_m > 0):
            raise InputError("radii_m", float(self.radii_m.min()), "radii > 0 m")
        self.box_lo_m = np.asarray(self.box_lo_m, dtype=float).reshape(d)
        self.box_hi_m = np.asarray(self.box_hi_m, dtype=float).reshape(d)
        if not np.all(self.box_hi_m > self.box_lo_m):
            raise InputError("box", (self.box_lo_m.tolist(), self.box_hi_m.tolist()), "hi > lo in every direction")
        self.periodic = np.asarray(self.periodic, dtype=bool).reshape(d)
        if self.ids is None:
            self.ids = np.arange(1, n + 1)
        if self.types is None:
            self.types = np.ones(n, dtype=int)

    @classmethod
    def from_arrays(cls, positions_m, radii_m, box_lo_m, box_hi_m, periodic=None, **kw) -> Frame:
        """A frame from arrays (SI). ``periodic`` defaults to the contract: x (and z) periodic, y fixed."""
        pos = np.asarray(positions_m, dtype=float)
        if periodic is None:
            periodic = [True, False] if pos.shape[1] == 2 else [True, False, True]
        return cls(pos, radii_m, box_lo_m, box_hi_m, periodic, **kw)

    @property
    def frame(self) -> int:
        """Frame number in the dump (MDAnalysis ``ts.frame``)."""
        return self.index

    @property
    def time(self) -> float:
        """Time in s (MDAnalysis ``ts.time``); NaN when dt is unknown."""
        return float("nan") if self.time_s is None else float(self.time_s)

    def subset(self, indices) -> Frame:
        """The frame of the atoms ``indices`` only (an AtomGroup's selection); fresh cache."""
        ix = np.asarray(indices, dtype=np.int64)
        return replace(self, positions_m=self.positions_m[ix], radii_m=self.radii_m[ix], ids=self.ids[ix],
                       types=self.types[ix], columns={k: np.asarray(v)[ix] for k, v in self.columns.items()},
                       cache={})

    @property
    def n(self) -> int:
        return int(self.positions_m.shape[0])

    @property
    def dimension(self) -> int:
        return int(self.positions_m.shape[1])

    @property
    def box_length_m(self) -> np.ndarray:
        return self.box_hi_m - self.box_lo_m

    @property
    def mean_radius_m(self) -> float:
        return float(np.mean(self.radii_m)) if self.n else float(self.interaction.radius_m)

    @property
    def particle_measure_m(self) -> np.ndarray:
        """Area (2D, pi a^2) or volume (3D, 4/3 pi a^3) of each particle."""
        a = self.radii_m
        return np.pi * a**2 if self.dimension == 2 else (4.0 / 3.0) * np.pi * a**3

    def column(self, name: str):
        """Per-atom column (N,) or None when the dump does not have it."""
        return self.columns.get(name)

    def minimum_image(self, vectors: np.ndarray) -> np.ndarray:
        """Apply the minimum-image convention in the periodic directions (in place and returned)."""
        L = self.box_length_m
        for k in np.nonzero(self.periodic)[0]:
            vectors[..., k] -= L[k] * np.round(vectors[..., k] / L[k])
        return vectors


@dataclass(frozen=True)
class _Scan:
    n_atoms: int
    attrs: tuple
    periodic_flags: tuple  # e.g. ("pp", "ff", "pp")
    n_good: int
    box_lo: np.ndarray  # (n_good, 3) in dump units
    steps: np.ndarray  # (n_good,)
    error: DumpFrameError | None


#: magic bytes of compressed files (a dump written through gzip, bzip2, xz or zstd) -> the format's name
_COMPRESSED_NAMES = {b"\x1f\x8b": "gzip", b"BZh": "bzip2", b"\xfd7zXZ": "xz", b"\x28\xb5\x2f\xfd": "zstd"}
_COMPRESSED = tuple(_COMPRESSED_NAMES)


def _scan(path: Path) -> _Scan:
    """Check the structure of every frame (header lines, atom count, line count).

    Reads line by line without parsing atom lines; stores per frame only the step and the box
    lower corner. Stops at the first bad frame.
    """
    n_atoms = None
    attrs = None
    flags = None
    lows, steps = [], []
    k = 0
    error = None

    def fail(reason, step=None):
        return DumpFrameError(path, k, reason, step=step, good_frames=k)

    with open(path, "rb") as f:
        while True:
            line = f.readline()
            if not line:
                break
            if not line.strip():
                continue  # blank line between frames / at the end
            step = None
            try:
                if k == 0 and line.startswith(_COMPRESSED):
                    kind = next(name for magic, name in _COMPRESSED_NAMES.items() if line.startswith(magic))
                    raise ValueError(f"a {kind}-compressed file, not a text dump: decompress it first")
                if not line.startswith(b"ITEM: TIMESTEP"):
                    raise ValueError(f"expected 'ITEM: TIMESTEP', found {line[:40].decode(errors='replace').strip()!r}")
                s = f.readline()
                try:
                    step = int(s)
                except ValueError:
                    raise ValueError(f"bad timestep {s[:40].decode(errors='replace').strip()!r}") from None
                if not f.readline().startswith(b"ITEM: NUMBER OF ATOMS"):
                    raise ValueError("expected 'ITEM: NUMBER OF ATOMS' (truncated frame?)")
                s = f.readline()
                try:
                    n = int(s)
                except ValueError:
                    raise ValueError(f"bad number of atoms {s[:40].decode(errors='replace').strip()!r}") from None
                if n < 1:
                    raise ValueError(f"{n} atoms in the frame (a dump with no particles has nothing to analyse)")
                if n_atoms is None:
                    n_atoms = n
                elif n != n_atoms:
                    raise ValueError(f"number of atoms changed from {n_atoms} to {n} "
                                     "(MDAnalysis reads a constant number of atoms)")
                hb = f.readline().decode(errors="replace")
                if not hb.startswith("ITEM: BOX BOUNDS"):
                    raise ValueError("expected 'ITEM: BOX BOUNDS' (truncated frame?)")
                tokens = hb.split()[3:]
                if any(t in ("xy", "xz", "yz") for t in tokens):
                    raise ValueError("triclinic boxes are not supported (orthogonal boxes only)")
                fl = tuple(tokens) if len(tokens) == 3 else ("pp", "pp", "pp")
                lo = []
                for _ in range(3):
                    parts = f.readline().split()
                    if len(parts) < 2:
                        raise ValueError("incomplete box bounds (truncated frame?)")
                    lo.append(float(parts[0]))
                    if float(parts[1]) <= float(parts[0]):
                        raise ValueError(f"box bounds {float(parts[0])} {float(parts[1])}: hi must exceed lo")
                ha = f.readline().decode(errors="replace")
                if not ha.startswith("ITEM: ATOMS"):
                    raise ValueError("expected 'ITEM: ATOMS' (truncated frame?)")
                at = tuple(ha.split()[2:])
                if attrs is None:
                    attrs, flags = at, fl
                elif at != attrs:
                    raise ValueError(f"atom columns changed from {' '.join(attrs)} to {' '.join(at)}")
                for i in range(n):
                    a = f.readline()
                    if not a:
                        raise ValueError(f"truncated: {i} of {n} atom lines present")
                    if a.startswith(b"ITEM:"):
                        raise ValueError(f"only {i} of {n} atom lines present")
                    if i == n - 1 and len(a.split()) != len(attrs):
                        raise ValueError(f"last atom line has {len(a.split())} of {len(attrs)} columns (truncated?)")
            except ValueError as exc:
                error = fail(str(exc), step)
                break
            lows.append(lo)
            steps.append(step)
            k += 1
    if n_atoms is None and error is None:
        error = DumpFrameError(path, 0, "empty file: no frame found", good_frames=0)
    return _Scan(n_atoms or 0, attrs or (), flags or ("pp", "ff", "pp"), k,
                 np.asarray(lows, dtype=float).reshape(-1, 3), np.asarray(steps, dtype=np.int64), error)


def find_run_json(dump_path) -> Path | None:
    """The run.json in the dump's folder, or None."""
    p = Path(dump_path).resolve().parent / "run.json"
    return p if p.is_file() else None


def read_run_json(path) -> dict:
    path = Path(path)
    try:
        with open(path) as f:
            d = json.load(f)
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError("run_json", str(path), f"a readable JSON file ({exc})") from None
    if not isinstance(d, dict):
        raise InputError("run_json", str(path), "a JSON object")
    return d


def _universe(path: Path, columns: list[str]):
    import MDAnalysis as mda

    with warnings.catch_warnings():
        # The LAMMPSDUMP topology parser warns that it guessed all masses to 1.0 (dumps carry no
        # mass column); masses are not used here. Only that message is silenced.
        warnings.filterwarnings("ignore", message="Guessed all Masses to 1.0", category=UserWarning)
        warnings.filterwarnings("ignore", message="Set all atom types to 1", category=UserWarning)
        # float32 positions: 1e300 overflows to inf, which the frame check refuses with the file's name
        warnings.filterwarnings("ignore", message="overflow encountered", category=RuntimeWarning)
        # dt=1.0 only silences "Reader has no dt information"; time is step * dt_s, computed here.
        return mda.Universe(str(path), format="LAMMPSDUMP", topology_format="LAMMPSDUMP",
                            additional_columns=columns or None, dt=1.0)


class DumpTrajectory:
    """A LAMMPS dump read lazily with MDAnalysis, yielding SI :class:`Frame` objects.

    Parameters
    ----------
    path : str or Path
        The ``dump custom`` text file.
    run_json : path, dict, False or None
        The run's metadata; None looks for ``run.json`` beside the dump, False ignores it.
    length_unit : {"um", "m", "nm", "A"} or None
        Length unit of the dump; None = from run.json (``lammps_units``), else ``um``.
    dt_s : float or None
        Time step in s; None = from run.json. Without it ``Frame.time_s`` is None.
    radius_m : float or None
        Radius of every particle when the dump has no ``radius``/``diameter`` column;
        None = run.json ``interaction.radius_m``, else 420 nm.
    dimension : {2, 3} or None
        None = run.json ``dimension``, else 2 when all z of the first frame are equal.
    interaction : Interaction, dict or None
        Bulk DLVO parameters; None = run.json ``interaction`` (missing keys: defaults).
    cathode : None, "ylo" or "none"
        Where the deposition electrode is. None: from the run's metadata (run.json or scene): the
        run-output contract's cathode plane y = 0 when the y boundary is not periodic and the
        scene has the ``electrode`` effect (a run.json without a scene: the contract); without
        metadata there is none. "ylo": the lower y boundary of the box (not periodic). "none":
        no cathode. Deposit analyses (deposit, front, band) need one; without it packing and order
        are measured over all particles and the state over the whole suspension.
    cathode_y_m : float or None
        Position of the cathode plane (None: y = 0 by the contract, the box's lower y for "ylo").

    Attributes: ``n_frames`` (readable frames), ``error`` (the :class:`DumpFrameError` of the
    structural scan, or None), ``periodic``, ``dimension``, ``length_scale_m``, ``dt_s``,
    ``interaction`` (``interaction.known``: False when no parameters were given, the DLVO-based
    analyses then report ``unknown``), ``has_cathode``, ``cathode_y_m``, ``notes`` (one line each:
    what is unknown and what to pass), ``columns`` (per-atom columns read), ``universe``.
    """

    CATHODES = (None, "ylo", "none")

    def __init__(self, path, run_json=None, length_unit=None, dt_s=None, radius_m=None, dimension=None,
                 interaction=None, cathode=None, cathode_y_m: float | None = None):
        self.path = Path(path)
        if not self.path.is_file():
            raise InputError("dump", str(path), "an existing LAMMPS dump file")
        meta = {}
        if run_json is None:
            found = find_run_json(self.path)
            meta = read_run_json(found) if found else {}
            self.run_json_path = found
        elif run_json is False:
            self.run_json_path = None
        elif isinstance(run_json, dict):
            meta, self.run_json_path = run_json, None
        else:
            meta, self.run_json_path = read_run_json(run_json), Path(run_json)
        self.meta = meta

        if length_unit is None:
            style = meta.get("lammps_units")
            length_unit = _LAMMPS_STYLE_LENGTH.get(style, "um") if style else "um"
            if style and style not in _LAMMPS_STYLE_LENGTH:
                raise InputError("run.json lammps_units", style, f"one of {sorted(_LAMMPS_STYLE_LENGTH)}")
        if length_unit not in LENGTH_UNITS_M:
            raise InputError("length_unit", length_unit, f"one of {list(LENGTH_UNITS_M)}")
        self.length_unit = length_unit
        self.length_scale_m = LENGTH_UNITS_M[length_unit]

        if dt_s is None:
            dt_s = meta.get("dt_s")
        if dt_s is not None and not (isinstance(dt_s, (int, float)) and math.isfinite(dt_s) and dt_s > 0):
            raise InputError("dt_s", dt_s, "a time step > 0 s")
        self.dt_s = None if dt_s is None else float(dt_s)

        if isinstance(interaction, Interaction):
            inter = interaction
        else:
            base = dict(meta.get("interaction") or {})
            src = str(meta.get("_source", "run.json")) if base else "defaults"
            if isinstance(interaction, dict):
                given = {k: v for k, v in interaction.items() if v is not None}
                if src == "defaults" and given and not {"zeta_V", "kappa_per_m"} <= set(given):
                    missing = "zeta_V (--zeta-mV)" if "zeta_V" not in given else "kappa_per_m (--debye-length-nm)"
                    raise InputError("interaction", sorted(given),
                                     f"both zeta_V and kappa_per_m without a run.json or scene; add {missing}")
                base.update(given)
                if given:
                    src = "arguments" if src == "defaults" else src + "+arguments"
            inter = Interaction.from_mapping(base, src) if base else Interaction()
        if radius_m is not None:
            if not (isinstance(radius_m, (int, float)) and math.isfinite(radius_m) and radius_m > 0):
                raise InputError("radius_m", radius_m, "a radius > 0 m")
            inter = replace(inter, radius_m=float(radius_m))
        self.interaction = inter
        if cathode not in self.CATHODES:
            raise InputError("cathode", cathode, "None (from run.json or scene), 'ylo' (the lower y boundary) or 'none'")

        self._scan = _scan(self.path)
        self.error = self._scan.error
        self.n_frames = self._scan.n_good
        attrs = self._scan.attrs
        self.attrs = attrs
        if attrs and "id" not in attrs:
            raise InputError("dump columns", " ".join(attrs), "an 'id' column (LAMMPS dump custom id type x y z ...)")
        if attrs and not any(all(c in attrs for c in cs) for cs in _COORD_SETS):
            raise InputError("dump columns", " ".join(attrs), "coordinates x y z (or xs ys zs, xu yu zu, xsu ysu zsu)")
        extra = [c for c in ("radius", "diameter") if c in attrs]
        self.columns = [c for c in attrs if c in STATE_COLUMNS]
        # the atom type is read per frame: with electrolysis it is the particle's state bin, which the
        # callback changes during the run (MDAnalysis' topology keeps only the first frame's types)
        self._read_columns = extra[:1] + self.columns + (["type"] if "type" in attrs else [])
        self.has_radius = bool(extra)
        self.periodic3 = np.array([f[0] == "p" for f in self._scan.periodic_flags], dtype=bool)
        self._find_cathode(cathode, cathode_y_m)

        self.universe = None
        if self.n_frames > 0:
            try:
                self.universe = _universe(self.path, self._read_columns)
            except Exception as exc:  # MDAnalysis reads frame 0 on opening
                self.error = DumpFrameError(self.path, 0, f"{type(exc).__name__}: {exc}",
                                            step=int(self._scan.steps[0]), good_frames=0)
                self.n_frames = 0
        if dimension is None:
            dimension = meta.get("dimension")
        if dimension is None:
            dimension = 3
            if self.universe is not None:
                z = self.universe.trajectory.ts.positions[:, 2]
                dimension = 2 if z.size == 0 or float(np.ptp(z)) == 0.0 else 3
        if dimension not in (2, 3):
            raise InputError("dimension", dimension, "2 or 3")
        self.dimension = int(dimension)
        self.periodic = self.periodic3[: self.dimension]
        if self.universe is not None:
            self.ids = np.asarray(self.universe.atoms.ids)
            self.types = np.asarray(self.universe.atoms.types)
            ids, counts = np.unique(self.ids, return_counts=True)
            if ids.size != self.ids.size:  # bonds, clusters and tables are by id: two atoms of one id mix
                raise InputError("dump atom ids", f"id {ids[counts > 1][0]} on {counts.max()} atoms",
                                 f"distinct ids (frame 0 of {self.path} repeats {int((counts > 1).sum())} of them)")
        else:
            self.ids = self.types = None

        self.notes = []
        if not self.interaction.known:
            self.notes.append("no interaction parameters (no run.json): DLVO bonds, state and t_c are unknown; "
                              "pass --scene SCENE, or --zeta-mV and --debye-length-nm")
        if not self.has_cathode:
            why = ("the y boundary is periodic" if self.periodic3[1] else
                   "no run.json or scene names one" if not self.meta else "the run has no electrode")
            self.notes.append(f"no cathode ({why}): no deposit metrics; packing and order over all particles"
                              + ("" if self.periodic3[1] else "; pass --cathode ylo if the lower y boundary is one"))
        if not self.has_radius and "radius_m" not in (self.meta.get("interaction") or {}) and radius_m is None:
            self.notes.append(f"no radius column: every particle has radius {self.interaction.radius_m * 1e9:g} nm "
                              "(pass --radius-nm)")

    def _find_cathode(self, cathode, cathode_y_m):
        periodic_y = bool(self.periodic3[1])
        if cathode == "none":
            has = False
        elif cathode == "ylo":
            if periodic_y:
                raise InputError("cathode", "ylo", "a non-periodic lower y boundary (this dump's y is periodic)")
            has = True
            if cathode_y_m is None and self._scan.n_good:
                cathode_y_m = float(self._scan.box_lo[0][1]) * self.length_scale_m
        else:
            scene = self.meta.get("scene")
            effects = scene.get("effects") if isinstance(scene, dict) else None
            names = set()
            for e in effects or ():
                names |= set(e) if isinstance(e, dict) else {str(e)}
            has = bool(self.meta) and not periodic_y and (effects is None or "electrode" in names)
        self.has_cathode = bool(has)
        self.cathode_y_m = 0.0 if cathode_y_m is None else float(cathode_y_m)

    @property
    def n_atoms(self) -> int:
        return self._scan.n_atoms

    def __len__(self) -> int:
        return self.n_frames

    def __repr__(self) -> str:
        return (f"DumpTrajectory({str(self.path)!r}, length_unit={self.length_unit!r}, dt_s={self.dt_s!r}, "
                f"dimension={self.dimension})")

    def time_of_step(self, step: int) -> float | None:
        return None if self.dt_s is None else float(step) * self.dt_s

    def frame_indices(self, start=None, stop=None, step=None) -> range:
        return range(self.n_frames)[slice(start, stop, step)]

    def read(self, k: int) -> Frame:
        """Read frame ``k`` (0 <= k < n_frames) as SI :class:`Frame`; raises :class:`DumpFrameError`."""
        if not 0 <= k < self.n_frames:
            raise IndexError(f"frame {k} out of range 0..{self.n_frames - 1}")
        step = int(self._scan.steps[k])
        try:
            with warnings.catch_warnings():
                # MDAnalysis keeps float32 positions: 1e300 overflows to inf there, refused below by name
                warnings.filterwarnings("ignore", message="overflow encountered", category=RuntimeWarning)
                ts = self.universe.trajectory[k]
            pos = np.array(ts.positions, dtype=float)
            data = {c: np.array(ts.data[c], dtype=float) for c in self._read_columns}
        except Exception as exc:  # any parse error inside the frame
            raise DumpFrameError(self.path, k, f"{type(exc).__name__}: {exc}", step=step, good_frames=k) from None
        if int(ts.data.get("step", step)) != step:
            raise DumpFrameError(self.path, k, "frame offsets do not match the file structure", step=step, good_frames=k)
        lo = self._scan.box_lo[k]
        pos += lo[None, :]
        dims = np.asarray(ts.dimensions[:3], dtype=float)
        hi = lo + dims
        s = self.length_scale_m
        d = self.dimension
        if "radius" in data:
            radii = data.pop("radius") * s
        elif "diameter" in data:
            radii = 0.5 * data.pop("diameter") * s
        else:
            radii = np.full(pos.shape[0], self.interaction.radius_m)
        if not np.all(np.isfinite(pos)) or not np.all(np.isfinite(radii)) or np.any(radii <= 0):
            raise DumpFrameError(self.path, k, "non-finite coordinates or non-positive radii", step=step, good_frames=k)
        types = self.types
        if "type" in data:  # this frame's types, as the topology's strings
            types = np.asarray(data.pop("type")).astype(np.int64).astype(str)
        return Frame(
            positions_m=pos[:, :d] * s,
            radii_m=radii,
            box_lo_m=lo[:d] * s,
            box_hi_m=hi[:d] * s,
            periodic=self.periodic,
            index=k,
            step=step,
            time_s=self.time_of_step(step),
            ids=self.ids,
            types=types,
            columns=data,
            cathode_y_m=self.cathode_y_m,
            has_cathode=self.has_cathode,
            interaction=self.interaction,
            source=str(self.path),
        )

    def iter_frames(self, start=None, stop=None, step=None):
        """Yield frames lazily; raises :class:`DumpFrameError` at the first unreadable frame in range.

        When the structural scan found a bad frame inside the requested range, it is raised after
        the readable frames before it were yielded.
        """
        for k in self.frame_indices(start, stop, step):
            yield self.read(k)
        if self.error is not None and (stop is None or stop > self.error.frame):
            raise self.error

    def __iter__(self):
        return self.iter_frames()


def open_dump(path, **kw) -> DumpTrajectory:
    """Shorthand for :class:`DumpTrajectory` (see there for the keyword arguments)."""
    return DumpTrajectory(path, **kw)


def write_dump(path, frames, box_lo, box_hi, periodic=(True, False, True), columns=None, length_unit="um",
               digits: int = 9):
    """Write a LAMMPS ``dump custom`` text file (for tests, examples and conversions).

    ``frames`` is an iterable of ``(step, positions_m (N, 2|3), radii_m (N,), extra)`` where
    ``extra`` is a dict of per-atom arrays (or None; an entry ``type`` fills the type column, else 1);
    positions in m are written in ``length_unit`` with ``digits`` significant digits. 2D positions get z = 0.
    ``box_lo``/``box_hi`` are 3-vectors in m.
    """
    s = LENGTH_UNITS_M[length_unit]
    flags = " ".join("pp" if p else "ff" for p in periodic)
    lo = np.asarray(box_lo, dtype=float) / s
    hi = np.asarray(box_hi, dtype=float) / s
    with open(path, "w") as f:
        for step, pos, rad, extra in frames:
            pos = np.asarray(pos, dtype=float) / s
            n = pos.shape[0]
            if pos.shape[1] == 2:
                pos = np.column_stack([pos, np.zeros(n)])
            rad = np.broadcast_to(np.asarray(rad, dtype=float) / s, (n,))
            extra = dict(extra or {})
            types = np.broadcast_to(np.asarray(extra.pop("type", 1), dtype=int), (n,))
            names = [c for c in (columns or extra.keys()) if c != "type"]
            f.write(f"ITEM: TIMESTEP\n{int(step)}\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS {flags}\n")
            for k in range(3):
                f.write(f"{lo[k]:.10g} {hi[k]:.10g}\n")
            f.write("ITEM: ATOMS id type x y z radius" + "".join(f" {c}" for c in names) + "\n")
            cols = [np.arange(1, n + 1), types, pos[:, 0], pos[:, 1], pos[:, 2], rad]
            cols += [np.broadcast_to(np.asarray(extra[c], dtype=float), (n,)) for c in names]
            fmt = ["%d", "%d"] + [f"%.{int(digits)}g"] * (len(cols) - 2)
            np.savetxt(f, np.column_stack(cols), fmt=fmt)
    return Path(path)


__all__ = [
    "DumpFrameError",
    "DumpTrajectory",
    "Frame",
    "Interaction",
    "LENGTH_UNITS_M",
    "STATE_COLUMNS",
    "open_dump",
    "write_dump",
    "find_run_json",
    "read_run_json",
]
