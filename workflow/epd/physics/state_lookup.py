"""Fast evaluation of the per-particle state chain pH -> zeta -> kappa -> drift force, for the callback.

In the cathode pH model every quantity a particle needs (pH, zeta(pH), kappa, the local field
E = j/sigma and so the electrophoretic drift force gamma mu(zeta, kappa a) E) depends on its height y
and the time t only through the generated-base excess Delta(y, t) (Eqs. 10-13; the closure, Eq. 8 and
sigma are local in Delta). :class:`ExcessTable` tabulates smooth functions of Delta once, on a grid
refined until linear interpolation reproduces the exact chain within a stated tolerance at every
interval midpoint, and then evaluates all of them for N particles with a handful of numpy operations
(no search; two gathers), instead of the ~40 small array operations of the exact chain.
This is what makes the callback's fixed cost per call small (benchmarks/bench_callback.py).

Accuracy: by default ``|pH error|`` <= 1e-10 and ``|error|`` <= 1e-9 (``|f|`` + max ``|f|``) for zeta, kappa and the
drift force (relative, with an absolute floor since zeta and the force change sign at the IEP),
checked against the exact functions at every sub-interval midpoint (where the error of a linear
interpolant of a function with a continuous second derivative is largest). Delta = 0 (the bulk, and every
particle beyond the Nernst layer) is a grid point, so the bulk state is exact.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from . import electrochem, mobility

DEFAULT_PH_ABS_TOL = 1e-10
DEFAULT_REL_TOL = 1e-9


class ExcessTable:
    """Rows f_k(Delta) of smooth functions tabulated on [0, hi] (mol/m^3), evaluated without a search.

    The range is split into ``n_coarse`` equal intervals; interval j holds a uniform sub-grid of 2^L_j
    sub-intervals, L_j raised until linear interpolation meets the tolerance at every sub-interval
    midpoint. A value is found by two multiplications and truncations (coarse interval, then
    sub-interval), not a binary search: ``np.searchsorted`` on a refined grid costs 15-30 us for 300
    unsorted queries (branch mispredictions), this about a third of that.

    Parameters
    ----------
    fn : callable(excess array of shape (n,)) -> array of shape (k, n), the exact functions
    hi : upper end of the tabulated excess (mol/m^3); ``__call__`` extends the table on demand
    abs_tol, rel_tol : sequences of length k: row k is accurate to abs_tol[k] + rel_tol[k] ``|f_k|``
    """

    def __init__(self, fn: Callable[[np.ndarray], np.ndarray], hi: float, abs_tol: Sequence[float],
                 rel_tol: Sequence[float], n_coarse: int = 256, max_points: int = 2**22):
        self.fn = fn
        self.abs_tol = np.asarray(abs_tol, dtype=float)[:, None]
        self.rel_tol = np.asarray(rel_tol, dtype=float)[:, None]
        self.n_coarse = int(n_coarse)
        self.max_points = int(max_points)
        self.builds = 0
        self._build(max(float(hi), 1e-12))

    def _nodes(self, j: int, lev: int) -> np.ndarray:
        h0 = self.hi / self.n_coarse
        return j * h0 + h0 * np.arange(2**lev + 1) / 2**lev

    def _build(self, hi: float) -> None:
        self.hi = hi
        m = self.n_coarse
        level = np.full(m, 1)
        todo = np.arange(m)
        while len(todo):
            lo = todo * (hi / m)
            sub = 2.0 ** level[todo]
            # midpoints of every sub-interval of the intervals still to check, and their end nodes
            counts = (2 ** level[todo]).astype(int)
            owner = np.repeat(np.arange(len(todo)), counts)
            k = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
            h = (hi / m) / sub[owner]
            left = lo[owner] + k * h
            right = np.where(k + 1 == counts[owner], lo[owner] + hi / m, left + h)
            mid = 0.5 * (left + right)
            vals = np.asarray(self.fn(np.concatenate([left, right, mid])), dtype=float)
            n = len(mid)
            exact = vals[:, 2 * n:]
            approx = 0.5 * (vals[:, :n] + vals[:, n:2 * n])
            bad = np.any(np.abs(approx - exact) > self.abs_tol + self.rel_tol * np.abs(exact), axis=0)
            failing = np.unique(owner[bad])
            todo = todo[failing]
            level[todo] += 1
            if int((2 ** level).sum()) > self.max_points:
                raise RuntimeError(f"ExcessTable: more than {self.max_points} points needed on [0, {hi:g}] mol/m^3")
        nsub = (2 ** level).astype(np.intp)
        offset = np.concatenate([[0], np.cumsum(nsub + 1)[:-1]]).astype(np.intp)
        nodes = np.concatenate([(j + np.arange(n + 1) / n) * (hi / m) for j, n in enumerate(nsub)])
        nodes[offset] = np.arange(m) * (hi / m)  # exact coarse boundaries (Delta = 0 is a node)
        vals = np.asarray(self.fn(nodes), dtype=float)
        self.values = vals
        self.slopes = np.zeros_like(vals)  # per node: value step to the next node (unused at interval ends)
        self.slopes[:, :-1] = np.diff(vals, axis=1)
        # one row per node holding (values, steps) of every function: a lookup touches one cache line
        # per particle (the table is larger than the L2 cache, and a callback every 100 steps finds it cold)
        self.packed = np.ascontiguousarray(np.hstack([vals.T, self.slopes.T]))
        self.k = vals.shape[0]
        self.nsub = nsub
        self.nsub_f = nsub.astype(float)
        self.offset = offset
        self.inv_h0 = m / hi
        self.builds += 1

    @property
    def n_points(self) -> int:
        return self.values.shape[1]

    def __call__(self, excess) -> np.ndarray:
        """Rows at ``excess`` (array, mol/m^3, >= 0): array (k, n). Extends the table past ``hi`` first."""
        d = np.asarray(excess, dtype=float)
        if d.size and float(d.max()) > self.hi:
            self._build(2.0 * float(d.max()))
        u = d * self.inv_h0
        j = u.astype(np.intp)
        np.minimum(j, self.n_coarse - 1, out=j)
        f = (u - j) * self.nsub_f[j]
        m = f.astype(np.intp)
        np.minimum(m, self.nsub[j] - 1, out=m)
        w = f - m
        g = np.take(self.packed, self.offset[j] + m, axis=0)
        k = self.k
        return (g[:, :k] + g[:, k:] * w[:, None]).T


class ParticleStateTable:
    """pH, zeta (V), kappa (1/m) and the drift force gamma_c mu E (N) of each size class, as functions of Delta.

    ``conditions``: electrochem.CathodeConditions; ``zeta_curve``: callable pH -> zeta (V);
    ``radii_m``, ``gamma``: per size class; ``drift``: tabulate the drift forces too.
    :meth:`state` gives the values at heights y (m) and time t (s) within the stated tolerances of
    the exact chain (electrochem.local_state, zeta, mobility.electrophoretic_mobility).
    """

    def __init__(self, conditions, zeta_curve, radii_m, gamma, viscosity, eps_r, drift: bool = True,
                 hi_excess: float | None = None, ph_abs_tol: float = DEFAULT_PH_ABS_TOL,
                 rel_tol: float = DEFAULT_REL_TOL):
        self.conditions = conditions
        self.zeta = zeta_curve
        self.radii = np.asarray(radii_m, dtype=float)
        self.gamma = np.asarray(gamma, dtype=float)
        self.viscosity, self.eps_r = viscosity, eps_r
        self.drift = bool(drift)
        self.n_rows = 3 + (len(self.radii) if self.drift else 0)
        if hi_excess is None:  # the surface excess after 1 s; extended on demand
            hi_excess = float(electrochem.surface_excess_mol_m3(conditions.current_density_A_m2, 1.0,
                                                                conditions.D_profile))
        floor = self.exact(np.array([0.0, hi_excess]))  # magnitudes for the absolute floors
        scale = np.max(np.abs(floor), axis=1)
        abs_tol = [ph_abs_tol] + [rel_tol * s for s in scale[1:]]
        rel = [0.0] + [rel_tol] * (self.n_rows - 1)
        self.table = ExcessTable(self.exact, hi_excess, abs_tol, rel)

    def exact(self, excess) -> np.ndarray:
        """The exact rows (pH, zeta_V, kappa_per_m, force_N per class) at ``excess`` (mol/m^3)."""
        st = electrochem.local_state_from_excess(self.conditions, excess)
        ph = np.asarray(st.pH, dtype=float)
        zeta = np.asarray(self.zeta(ph), dtype=float)
        kappa = np.asarray(st.kappa_per_m, dtype=float)
        rows = [ph, zeta, kappa]
        if self.drift:
            for a, g in zip(self.radii, self.gamma, strict=True):
                rows.append(g * mobility.electrophoretic_mobility(zeta, kappa, a, self.viscosity, self.eps_r)
                            * np.asarray(st.field_V_m, dtype=float))
        return np.vstack(rows)

    def excess(self, y_m, t_s) -> np.ndarray:
        """Generated-base excess at heights ``y_m`` (m, clipped at 0) and time ``t_s`` (s), mol/m^3."""
        c = self.conditions
        y = np.maximum(np.asarray(y_m, dtype=float), 0.0)
        if c.profile == "linear":
            return electrochem.base_excess_linear(y, float(t_s), c.current_density_A_m2, c.D_profile)
        return electrochem.base_excess_exact(y, float(t_s), c.current_density_A_m2, c.D_profile)

    def state(self, y_m, t_s) -> np.ndarray:
        """Rows (pH, zeta_V, kappa_per_m, drift force N of each class) at (y, t): array (n_rows, n)."""
        return self.table(self.excess(y_m, t_s))
