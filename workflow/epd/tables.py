"""Writer of LAMMPS ``pair_style table`` files with error-controlled resolution.

(Over 400 lines: the N search, the near/far split and the error measure are one algorithm on one
emulation of LAMMPS' interpolation, and the file format (~60 lines) writes what it found; the disk
cache, a third job, lives in epd.table_cache.)

How LAMMPS uses a table (pair_table.cpp, style ``linear``): when a file section is written
with ``RSQ lo hi`` spacing, ``N`` equal to the pair style's N and ``hi`` equal to the pair
cutoff, LAMMPS uses the file values directly (no spline): energy and F/r on N points evenly
spaced in r^2, linearly interpolated in r^2. This module writes exactly that and emulates the
interpolation to *measure* the worst relative force error between knots against the analytic
function, increasing N until the requested tolerance is met.

Two scales. The DLVO force varies on the scale of h_min (0.4 nm) near contact and of 1/kappa
and the secondary minimum (tens of nm) further out; one uniform grid in r^2 fine enough for
the first is wasteful for the second. A table can therefore be split at ``r_split`` into a
*near* segment and a *far* segment that LAMMPS sums through ``pair_style hybrid/overlay``
(two ``table`` sub-styles, each with its own N):

    far(r)  = F(r)              for r >= r_split,  F(r_split) (constant)  for r < r_split
    near(r) = F(r) - F(r_split) for r <  r_split,  absent beyond its cutoff r_split

so near + far = F everywhere, both are continuous, and energies follow the same split
(the far energy continues linearly below r_split). Energies are shifted so that E(r_cut) = 0.

Spacing. Pair tables are evenly spaced in r^2 (``spacing="rsq"``: LAMMPS interpolates E and F/r
linearly in r^2). ``fix wall/table`` files are evenly spaced in the distance itself (``spacing="r"``: the
fix splines the file onto N points evenly spaced between its first and last distance, which returns
the file values when the file has that N and spacing, and interpolates E and F linearly in r). The
same search for N, near/far split and error measure serve both.

Units: the functions passed in and the numbers written are in whatever units the caller
uses (the deck converts to LAMMPS ``micro`` units before calling).

Cache. When every spec carries a ``key`` (what its functions depend on) and a
:class:`epd.table_cache.TableCache` is given, the N search and each table (values and formatted knot
lines) are looked up by a SHA-256 of everything that determines them (key, range, floor, kink, spacing,
N, tolerance, and the epd version and source) before they are built, and stored after: a campaign builds
each distinct table once. The cache itself (folder, size cap, verified entries) is epd.table_cache.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .errors import InputError

# the disk cache lives in epd.table_cache (its names stay importable from here)
from .table_cache import (  # noqa: F401
    CACHE_ENV,
    CACHE_MAX_ENV,
    CACHE_MAX_MB_DEFAULT,
    TableCache,
    cache_key,
    cache_max_bytes,
    code_fingerprint,
    default_table_cache,
    table_cache_folder,
)

ForceFn = Callable[[np.ndarray], np.ndarray]


SPACINGS = ("rsq", "r")


def _x(r, spacing: str):
    """The variable the knots are evenly spaced in: r^2 (pair tables) or r (wall tables)."""
    r = np.asarray(r, dtype=float) if np.ndim(r) else float(r)
    return r * r if spacing == "rsq" else r


def _r(x, spacing: str):
    return np.sqrt(x) if spacing == "rsq" else x


@dataclass(frozen=True)
class TableSegment:
    """One table section: N knots evenly spaced in r^2 (``rsq``) or r (``r``) on [r_inner, r_cut]."""

    r_inner: float
    r_cut: float
    n: int
    energy: np.ndarray  # at the knots
    force: np.ndarray  # at the knots (not divided by r)
    spacing: str = "rsq"
    rows: str | None = field(default=None, repr=False, compare=False)  # the formatted knot lines (cache)

    @property
    def r(self) -> np.ndarray:
        return knots(self.r_inner, self.r_cut, self.n, self.spacing)

    def interpolate(self, r) -> tuple[np.ndarray, np.ndarray]:
        """Energy and force as LAMMPS computes them (rsq: E and F/r linear in r^2; r: E and F linear in r);
        0 beyond r_cut."""
        r = np.asarray(r, dtype=float)
        rk = self.r
        xk = _x(rk, self.spacing)
        x_in = _x(self.r_inner, self.spacing)
        delta = (_x(self.r_cut, self.spacing) - x_in) / (self.n - 1)
        x = _x(r, self.spacing)
        inside = (r < self.r_cut) & (r >= self.r_inner)
        u = np.where(inside, (x - x_in) / delta, 0.0)
        i = np.clip(u.astype(int), 0, self.n - 2)
        frac = (x - xk[i]) / delta
        g = self.force / rk if self.spacing == "rsq" else self.force
        e = self.energy[i] + frac * (self.energy[i + 1] - self.energy[i])
        gi = g[i] + frac * (g[i + 1] - g[i])
        f = gi * r if self.spacing == "rsq" else gi
        return np.where(inside, e, 0.0), np.where(inside, f, 0.0)


def knots(r_inner: float, r_cut: float, n: int, spacing: str = "rsq") -> np.ndarray:
    """Knot distances LAMMPS computes for ``N n RSQ r_inner r_cut`` (or, ``spacing="r"``, for a wall table)."""
    i = np.arange(n)
    x0, x1 = _x(r_inner, spacing), _x(r_cut, spacing)
    return _r(x0 + i * (x1 - x0) / (n - 1), spacing)


@dataclass(frozen=True)
class PairTable:
    """A tabulated pair interaction: one or two segments (near, far), their errors."""

    keyword: str
    segments: tuple[TableSegment, ...]
    max_rel_force_error: float
    force_floor: float
    r_split: float | None = None

    def interpolate(self, r) -> tuple[np.ndarray, np.ndarray]:
        """Energy and force LAMMPS applies at r (sum over segments)."""
        e = np.zeros_like(np.asarray(r, dtype=float))
        f = np.zeros_like(e)
        for seg in self.segments:
            de, df = seg.interpolate(r)
            e = e + de
            f = f + df
        return e, f


@dataclass
class PairSpec:
    """What to tabulate: analytic force and energy of one type pair, on [r_inner, r_cut]."""

    keyword: str
    force: ForceFn
    energy: ForceFn
    r_inner: float
    r_cut: float
    r_split: float | None = None
    force_floor: float | None = None  # |F| below this counts as absolute error vs the floor
    r_kink: float | None = None  # where F has a kink (e.g. contact + h_min): made a knot of the near segment
    spacing: str = "rsq"  # "rsq": pair_style table; "r": fix wall/table
    key: str | None = None  # everything force and energy depend on (terms' parameters, states): the cache key


def _check_keyword(keyword: str) -> None:
    if not keyword or not all(c.isalnum() or c in "_-" for c in keyword):
        raise InputError("table keyword", keyword, "letters, digits, '_' and '-' only")


def _split_functions(spec: PairSpec):
    """Force/energy of the far and near parts (see module docstring); energies shifted to E(r_cut)=0."""
    e_cut = float(spec.energy(np.array([spec.r_cut]))[0])
    if spec.r_split is None:
        return [(spec.r_inner, spec.r_cut, spec.r_kink, spec.force, lambda r: spec.energy(r) - e_cut)]
    rs = spec.r_split
    f_s = float(spec.force(np.array([rs]))[0])
    e_s = float(spec.energy(np.array([rs]))[0])

    def far_force(r):
        r = np.asarray(r, dtype=float)
        return np.where(r >= rs, spec.force(np.maximum(r, rs)), f_s)

    def far_energy(r):
        r = np.asarray(r, dtype=float)
        return np.where(r >= rs, spec.energy(np.maximum(r, rs)), e_s + f_s * (rs - r)) - e_cut

    def near_force(r):
        r = np.asarray(r, dtype=float)
        return spec.force(np.minimum(r, rs)) - f_s

    def near_energy(r):
        r = np.asarray(r, dtype=float)
        rc = np.minimum(r, rs)
        return spec.energy(rc) - (e_s + f_s * (rs - rc))

    # far's kink is r_split itself; near's is the caller's (the h_min hold)
    return [(spec.r_inner, rs, spec.r_kink, near_force, near_energy),
            (spec.r_inner, spec.r_cut, rs, far_force, far_energy)]


def aligned_inner(r_inner: float, r_cut: float, n: int, r_align: float | None, spacing: str = "rsq") -> float:
    """Inner distance <= r_inner such that r_align is a knot of ``N n RSQ inner r_cut`` (or of a wall table).

    Linear interpolation is then exact across a kink of F at r_align (both sides smooth).
    """
    if r_align is None or not (r_inner < r_align < r_cut):
        return r_inner
    xi, xa, xc = _x(r_inner, spacing), _x(r_align, spacing), _x(r_cut, spacing)
    rho = (xa - xi) / (xc - xa)
    m = min(n - 2, int(np.ceil(rho * (n - 1) / (1.0 + rho) - 1e-12)))
    delta = (xc - xa) / (n - 1 - m)
    return float(_r(max(xa - m * delta, 0.0), spacing))


#: largest relative change of a knot's force that :func:`consistent_force` makes (round-off, force extrema);
#: the table error is measured after it, so N still meets numerics.table_tolerance
CONSISTENCY_MAX_REL = 1e-3


def consistent_force(r, energy, force) -> np.ndarray:
    """Force values LAMMPS accepts as consistent with -dE/dr (its check in pair_table.cpp ``read_table``).

    LAMMPS warns "force values inconsistent with -dE/dr" at every interior knot whose force lies
    strictly above (or below) both secants -(E_i - E_i-1)/(r_i - r_i-1) and -(E_i+1 - E_i)/(r_i+1 - r_i).
    Where the force is held constant (below h_min, and the far segment below r_split) the energy is
    linear and the two secants equal the force up to round-off (~1e-12), so about a quarter of those
    knots are flagged; at a force extremum the smooth force lies above both secants by O(dr^2).
    Such a knot's force is set to the nearer secant when that moves it by at most
    ``CONSISTENCY_MAX_REL`` of its value (the table's error is measured after this); larger
    mismatches are left for LAMMPS to report. Values are written round-trip exact (``%.17g``),
    so LAMMPS checks these very numbers.
    """
    r, e, f = (np.asarray(a, dtype=float) for a in (r, energy, force))
    f = f.copy()
    if f.size < 3:
        return f
    fl = -(e[1:-1] - e[:-2]) / (r[1:-1] - r[:-2])
    fr = -(e[2:] - e[1:-1]) / (r[2:] - r[1:-1])
    fi = f[1:-1]
    bad = ((fi < fl) & (fi < fr)) | ((fi > fl) & (fi > fr))
    nearer = np.where(np.abs(fi - fl) <= np.abs(fi - fr), fl, fr)
    ok = bad & (np.abs(nearer - fi) <= CONSISTENCY_MAX_REL * np.abs(fi))
    fi[ok] = nearer[ok]
    return f


def _segment(r_inner, r_cut, r_align, n, force_fn, energy_fn, spacing: str = "rsq") -> TableSegment:
    r_inner = aligned_inner(r_inner, r_cut, n, r_align, spacing)
    rk = knots(r_inner, r_cut, n, spacing)
    energy = np.asarray(energy_fn(rk), float)
    return TableSegment(float(r_inner), float(r_cut), int(n), energy,
                        consistent_force(rk, energy, np.asarray(force_fn(rk), float)), spacing)


def _probe_points(r_inner, r_cut, n, spacing: str = "rsq") -> np.ndarray:
    """Points between knots (quarter, half, three-quarter of each interval of the spacing) and the knots."""
    x0, x1 = _x(r_inner, spacing), _x(r_cut, spacing)
    d = (x1 - x0) / (n - 1)
    x = x0 + np.arange(n - 1)[:, None] * d + np.array([0.0, 0.25, 0.5, 0.75])[None, :] * d
    return _r(x.ravel(), spacing)


def _floor(spec: PairSpec) -> float:
    if spec.force_floor is not None:
        return float(spec.force_floor)
    r = np.linspace(spec.r_inner, spec.r_cut, 4001)
    return 1e-6 * float(np.max(np.abs(spec.force(r))))


def measure_error(spec: PairSpec, segments: Sequence[TableSegment], floor: float) -> float:
    """Worst ``|F_table - F|`` / max(``|F|``, floor) over points between every segment's knots."""
    probes = np.unique(np.concatenate([_probe_points(s.r_inner, s.r_cut, s.n, s.spacing) for s in segments]))
    # the segments' inner ends may lie below spec.r_inner (knot alignment); measure on spec's range
    probes = probes[(probes >= spec.r_inner) & (probes < spec.r_cut)]
    f_exact = spec.force(probes)
    f_tab = np.zeros_like(probes)
    for s in segments:
        f_tab = f_tab + s.interpolate(probes)[1]
    return float(np.max(np.abs(f_tab - f_exact) / np.maximum(np.abs(f_exact), floor)))


def tabulate_pairs(specs: Sequence[PairSpec], rel_tol: float = 1e-3, n_min: int = 101,
                   n_max: int = 100_001, cache: TableCache | None = None) -> tuple[list[PairTable], list[int]]:
    """Tabulate several pairs that share one pair style: a common N per segment level.

    Returns the tables and the N of each segment level ([N] or [N_near, N_far]); N grows by
    factors of 1.5 from n_min, then is bisected to within 3 % of the smallest N, until every table meets ``rel_tol`` (worst relative force error
    between knots, ``|F|`` floored at each spec's force_floor). Raises InputError naming the
    tolerance when n_max points are not enough.

    With a ``cache`` (:class:`TableCache`) and a ``key`` on every spec, the N found and each table (values and
    formatted lines) are looked up by content first and stored after they are built.
    """
    if not (0 < rel_tol < 1):
        raise InputError("numerics.table_tolerance", rel_tol, "between 0 and 1 (e.g. 1e-3)")
    if not specs:
        return [], []
    levels = {1 if s.r_split is None else 2 for s in specs}
    if len({s.spacing for s in specs}) != 1 or specs[0].spacing not in SPACINGS:
        raise InputError("spacing", sorted({s.spacing for s in specs}), f"one of {SPACINGS} for every table")
    spacing = specs[0].spacing
    if len(levels) != 1:
        raise InputError("r_split", "mixed", "either every pair of one pair style is split or none")
    n_levels = levels.pop()
    for s in specs:
        _check_keyword(s.keyword)
        if not (0 < s.r_inner < s.r_cut) or (s.r_split is not None and not (s.r_inner < s.r_split < s.r_cut)):
            raise InputError(f"table {s.keyword}: r range", (s.r_inner, s.r_split, s.r_cut), "0 < r_inner < r_split < r_cut")
    floors = [_floor(s) for s in specs]
    if cache is not None and not all(s.key for s in specs):
        cache = None
    descs = [_spec_description(s, fl) for s, fl in zip(specs, floors, strict=True)]
    search_key = cache_key(["search", descs, rel_tol, n_min, n_max, n_levels]) if cache else ""
    n_cached = cache.get_json(search_key) if cache else None
    if n_cached is not None:
        n_level = [int(n) for n in n_cached["n_level"]]
        return [_cached_table(cache, s, d, fl, n_level) for s, d, fl in zip(specs, descs, floors, strict=True)], \
            n_level
    parts = [_split_functions(s) for s in specs]
    # Each level's N is found on its own: error of the level with the other level exact.
    n_level = []
    for lev in range(n_levels):

        def worst_error(n, lev=lev):
            worst = 0.0
            for s, p, fl in zip(specs, parts, floors, strict=True):
                r0, r1, ra, ff, ee = p[lev]
                seg = _segment(r0, r1, ra, n, ff, ee, spacing)
                probes = _probe_points(seg.r_inner, r1, n, spacing)
                probes = probes[(probes >= r0) & (probes < r1)]
                err = np.abs(seg.interpolate(probes)[1] - ff(probes)) / np.maximum(np.abs(s.force(probes)), fl)
                worst = max(worst, float(np.max(err)))
            return worst

        target = rel_tol / n_levels
        n_lo, n = None, n_min
        while (worst := worst_error(n)) > target:
            if n >= n_max:
                raise InputError("numerics.table_tolerance", rel_tol,
                                 f"needs more than {n_max} table points here (reached {worst:.2e} against "
                                 f"{target:.2e}" + (f" = the tolerance over {n_levels} table levels" if n_levels > 1
                                                    else "") + "); loosen the tolerance or raise "
                                 "numerics.table_max_points")
            n_lo, n = n, min(n_max, int(n * 1.5) | 1)
        # bisect between the last failing and the first passing N (within 3 %)
        while n_lo is not None and n - n_lo > max(2, n // 33):
            mid = (n_lo + n) // 2
            if worst_error(mid) <= target:
                n = mid
            else:
                n_lo = mid
        n_level.append(n)
    tables = [_cached_table(cache, s, d, fl, n_level, p) for s, d, fl, p in zip(specs, descs, floors, parts,
                                                                                 strict=True)]
    if cache:
        cache.put_json(search_key, {"n_level": n_level})
    return tables, n_level


def _build_table(spec: PairSpec, floor: float, n_level: Sequence[int], parts=None) -> PairTable:
    parts = _split_functions(spec) if parts is None else parts
    segs = tuple(_segment(r0, r1, ra, n, ff, ee, spec.spacing)
                 for (r0, r1, ra, ff, ee), n in zip(parts, n_level, strict=True))
    return PairTable(spec.keyword, segs, measure_error(spec, segs, floor), floor, spec.r_split)


def _cached_table(cache: TableCache | None, spec: PairSpec, desc, floor: float, n_level: Sequence[int],
                  parts=None) -> PairTable:
    """The table of ``spec`` at ``n_level`` points: from the cache when it holds it, else built (and stored)."""
    if cache is None:
        return _build_table(spec, floor, n_level, parts)
    key = cache_key(["table", desc, list(n_level)])
    hit = _table_from_arrays(cache.get_arrays(key), spec)
    if hit is not None:
        return hit
    table = _build_table(spec, floor, n_level, parts)
    table = PairTable(table.keyword, tuple(_with_rows(s) for s in table.segments), table.max_rel_force_error,
                      table.force_floor, table.r_split)
    cache.put_arrays(key, _table_arrays(table))
    return table


def _table_arrays(table: PairTable) -> dict[str, np.ndarray]:
    """A table as the arrays of its cache entry (values and formatted knot lines of every segment)."""
    arrays: dict[str, np.ndarray] = {"levels": np.array(len(table.segments)),
                                     "error": np.array(table.max_rel_force_error),
                                     "floor": np.array(table.force_floor)}
    for i, s in enumerate(table.segments):
        arrays.update({f"r_inner{i}": np.array(s.r_inner), f"r_cut{i}": np.array(s.r_cut), f"n{i}": np.array(s.n),
                       f"energy{i}": s.energy, f"force{i}": s.force,
                       f"rows{i}": np.frombuffer(segment_rows(s).encode(), dtype=np.uint8)})
    return arrays


def _table_from_arrays(z: dict[str, np.ndarray] | None, spec: PairSpec) -> PairTable | None:
    """The table of a (verified) cache entry, or None when there is none or it is not one of a table."""
    if z is None:
        return None
    try:
        segs = tuple(TableSegment(float(z[f"r_inner{i}"]), float(z[f"r_cut{i}"]), int(z[f"n{i}"]),
                                  np.array(z[f"energy{i}"]), np.array(z[f"force{i}"]), spec.spacing,
                                  z[f"rows{i}"].tobytes().decode())
                     for i in range(int(z["levels"])))
        return PairTable(spec.keyword, segs, float(z["error"]), float(z["floor"]), spec.r_split)
    except (KeyError, ValueError, TypeError):
        return None


#: how the knot lines of each spacing are written: pair tables %.17g (LAMMPS reads back exactly the doubles that
#: consistent_force checked), wall tables %.16g
ROW_FORMAT = {"rsq": "%.17g", "r": "%.16g"}


def segment_rows(seg: TableSegment) -> str:
    """The knot lines ``i r E F`` of a segment, one per line, each ending in a newline.

    Bytes equal to formatting every value with ``ROW_FORMAT[seg.spacing]``; a whole column is formatted at once
    (``str.__mod__`` mapped over the column: CPython's float formatting is the whole cost, about 1 us a value).
    """
    if seg.rows is not None:
        return seg.rows
    fmt = ROW_FORMAT[seg.spacing].__mod__
    cols = (map(str, range(1, seg.n + 1)), map(fmt, seg.r.tolist()), map(fmt, np.asarray(seg.energy).tolist()),
            map(fmt, np.asarray(seg.force).tolist()))
    return "\n".join(map(" ".join, zip(*cols, strict=True))) + "\n"


def _with_rows(seg: TableSegment) -> TableSegment:
    return TableSegment(seg.r_inner, seg.r_cut, seg.n, seg.energy, seg.force, seg.spacing, segment_rows(seg))


def table_section(keyword: str, seg: TableSegment, comment: str = "") -> str:
    """Text of one table section in LAMMPS format (``N n RSQ lo hi``)."""
    lines = []
    if comment:
        lines += [f"# {c}" for c in comment.splitlines()]
    # %.17g: LAMMPS reads back exactly these doubles (its -dE/dr check sees what consistent_force saw)
    lines += [keyword, f"N {seg.n} RSQ {seg.r_inner:.17g} {seg.r_cut:.17g}", ""]
    return "\n".join(lines) + "\n" + segment_rows(seg) + "\n"


def table_file_text(tables: Sequence[PairTable], level: int, header: str = "") -> str:
    """One file holding segment ``level`` of every table (one file per pair_style table instance)."""
    out = [f"# {h}" for h in header.splitlines()] + [""] if header else []
    body = "".join(table_section(t.keyword, t.segments[level],
                                 f"worst relative force error (all segments) {t.max_rel_force_error:.3e}")
                   for t in tables)
    return "\n".join(out) + body




def _spec_description(spec: PairSpec, floor: float) -> list:
    """Everything that determines a spec's table except its keyword and N (floats round-trip exact in JSON)."""
    return [spec.key, spec.r_inner, spec.r_cut, spec.r_split, floor, spec.r_kink, spec.spacing, CONSISTENCY_MAX_REL]
