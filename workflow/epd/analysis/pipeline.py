"""All analyses of a dump in one pass: the per-frame summary behind ``epd analyze``.

:class:`DepositAnalysis` runs :class:`Deposit`, :class:`PackingDensity`, :class:`BondOrder`,
:class:`Clusters`, :class:`SuspensionState` and :class:`Profiles` over one trajectory (each
frame read once, intermediate results shared) and assembles:

- ``rows``: one dict per frame with at least ``time_s``, ``packing_density``, ``psi6``
  (None in 3D, where ``q6`` is given), ``deposit_count`` and ``state`` (see :data:`FRAME_KEYS`;
  ``deposit_state`` and ``state_resolved`` judge the deposit once the zone ahead is empty, see
  :mod:`.state`);
  the same quantities as numpy arrays (n_frames,) on ``results`` (``results.packing_density``,
  ``results.psi6``, ``results.state``, ...); ``frames`` and ``times`` are MDAnalysis' arrays;
- ``final``: the dict of the last analysed frame; ``t_c_s``: the coagulation time or None;
- tables (:meth:`DepositAnalysis.write_tables`): ``frames.csv``, ``profiles.csv``,
  ``clusters.csv``, ``particles.csv`` and ``bonds.csv`` (last frame), ``analysis.json``.

Quantities that cannot be measured are None in the rows and NaN in the arrays: deposit metrics
without a cathode, bond fractions without an interaction (state ``unknown``); ``notes`` says why
and what to pass.

Example::

    import MDAnalysis as mda
    from epd.analysis import DepositAnalysis
    u = mda.Universe("runs/paper_stable/dump.lammpstrj", format="LAMMPSDUMP")
    a = DepositAnalysis(u).run(verbose=True)
    a.final["packing_density"], a.final["state"], a.t_c_s
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from .base import AnalysisGroup, FrameAnalysis, as_source
from .bonds import KIND_NAMES, BondClassifier
from .clusters import Clusters
from .deposit import Deposit, DepositSettings, Region, check_selection
from .dump import DumpTrajectory
from .order import BondOrder
from .packing import PackingDensity
from .profiles import Profiles
from .state import StateCriteria, SuspensionState

#: the keys every per-frame row (``rows``) holds at least
FRAME_KEYS = (
    "frame", "step", "time_s", "n_particles", "deposit_count", "front_mean_m", "front_max_m", "front_roughness_m",
    "band_lo_m", "band_hi_m", "n_band", "packing_density", "local_density_mean", "psi6", "q6",
    "order_local_mean", "coordination_mean", "state", "f_primary", "f_secondary", "f_bound", "n_zone",
    "regime_dlvo", "n_clusters", "largest_cluster", "mean_cluster_size", "fraction_in_clusters",
    "n_primary_bonds", "n_secondary_bonds", "fractal_dimension", "fractal_dimension_ensemble",
    "deposit_state", "deposit_f_primary", "deposit_f_secondary", "state_resolved", "state_source",
)


class _LastFrame(FrameAnalysis):
    def _single_frame(self):
        self.frame = self._frame


def _clean(v):
    """JSON-safe scalar: NaN/inf -> None, numpy -> Python."""
    if v is None or isinstance(v, (str, bool)):
        return v
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return None if not math.isfinite(float(v)) else float(v)
    if isinstance(v, (int,)):
        return v
    if isinstance(v, dict):
        return {str(k): _clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple, np.ndarray)):
        return [_clean(x) for x in v]
    return v


class DepositAnalysis(AnalysisGroup):
    """Deposit, packing, order, clusters, suspension state and profiles of one trajectory.

    Parameters
    ----------
    trajectory : Universe, AtomGroup, DumpTrajectory, path, or sequence of Frame
    selection : None (default: the deposit band; all particles without a cathode), "band",
        "deposit", "all" or :class:`Region`
        Where packing density and order are measured ("analysed as a region" = a Region).
    method : "voronoi" | "exact"       (packing-density estimator, see :mod:`.packing`)
    neighbors : str                    (order-parameter neighbours, see :mod:`.neighbors`)
    settings : DepositSettings         (contact gap, band edges)
    classifier : BondClassifier        (DLVO bond classification; default: bound_kT = 1)
    criteria : StateCriteria           (state thresholds; t_c threshold = coagulated_fraction)
    zone_thickness_m : float or None   (suspension zone ahead of the front; None = all non-deposit)
    bin_width_m : float or None        (profiles; None = one mean diameter)
    profile_every : int or None        (keep every k-th frame's profiles and the last; None: so
                                        that at most ~200 are kept, bounding memory)
    verbose : bool                     (MDAnalysis' progress bar)
    reader : keyword arguments of :class:`DumpTrajectory` for a path or Universe (``cathode``,
        ``interaction``, ``dt_s``, ``length_unit``, ``radius_m``, ``run_json``, ``dimension``)
    """

    def __init__(self, trajectory, selection=None, method="voronoi", neighbors="voronoi",
                 settings: DepositSettings | None = None, classifier: BondClassifier | None = None,
                 criteria: StateCriteria | None = None, zone_thickness_m=None, bin_width_m=None,
                 profile_every: int | None = None, verbose: bool = False, **reader):
        check_selection(selection)
        trajectory = as_source(trajectory, **reader)
        self.trajectory = trajectory.trajectory
        self.settings = settings or DepositSettings()
        self.classifier = classifier or BondClassifier(contact_gap_factor=self.settings.gap_factor)
        self.criteria = criteria or StateCriteria()
        self.selection = selection
        self.deposit = Deposit(trajectory, self.settings)
        self.packing = PackingDensity(trajectory, selection, method, self.settings)
        self.order = BondOrder(trajectory, selection, neighbors, settings=self.settings)
        self.clusters = Clusters(trajectory, self.classifier)
        self.state = SuspensionState(trajectory, self.classifier, self.criteria, self.settings, zone_thickness_m)
        if profile_every is None:
            n = len(trajectory) if hasattr(trajectory, "__len__") else 0
            profile_every = max(1, -(-n // 200))
        self.profiles = Profiles(trajectory, bin_width_m, neighbors=neighbors, settings=self.settings,
                                 every=profile_every)
        self._last = _LastFrame(trajectory)
        super().__init__([self.deposit, self.packing, self.order, self.clusters, self.state, self.profiles,
                          self._last], verbose=verbose)
        self.rows: list[dict] = []
        self.notes = list(getattr(self.trajectory, "notes", []))
        self.options = {
            "selection": (selection if selection is None or isinstance(selection, str)
                          else {k: v for k, v in vars(selection).items()}),
            "method": method, "neighbors": neighbors,
            "contact_gap_factor": self.settings.gap_factor,
            "wall_exclusion_m": self.settings.wall_exclusion_m, "front_exclusion_m": self.settings.front_exclusion_m,
            "front_sigmas": self.settings.front_sigmas, "bound_kT": self.classifier.bound_kT,
            "coagulated_fraction": self.criteria.coagulated_fraction,
            "flocculated_fraction": self.criteria.flocculated_fraction,
            "min_zone_particles": self.criteria.min_particles, "zone_thickness_m": zone_thickness_m,
            "bin_width_m": bin_width_m, "profile_every": profile_every,
        }

    # --- assembly ------------------------------------------------------------------------
    def _conclude(self):
        super()._conclude()
        d, p, o, c, s = (a.results for a in (self.deposit, self.packing, self.order, self.clusters, self.state))
        n = self.deposit.n_frames
        three_d = "q6" in o
        n_part = self._last.frame.n if getattr(self._last, "frame", None) is not None else 0
        nan = np.full(n, np.nan)
        r = self.results
        r.n_particles = np.full(n, n_part, dtype=int)
        r.has_cathode = d.has_cathode
        r.deposit_count = np.where(d.has_cathode, d.count, -1)
        for key in ("front_mean_m", "front_max_m", "front_roughness_m", "band_lo_m", "band_hi_m"):
            r[key] = d[key]
        r.n_band, r.packing_density, r.local_density_mean = p.n_selected, p.packing_density, p.local_density_mean
        r.psi6, r.q6 = (nan, o.order) if three_d else (o.order, nan)
        r.order_local_mean, r.coordination_mean = o.order_local_mean, o.coordination_mean
        r.state, r.regime_dlvo = s.state, s.regime_dlvo
        r.deposit_state, r.state_resolved, r.state_source = s.deposit_state, s.state_resolved, s.state_source
        r.f_primary, r.f_secondary, r.f_bound, r.n_zone = s.f_primary, s.f_secondary, s.f_bound, s.n_zone
        r.n_clusters, r.largest_cluster, r.mean_cluster_size = c.n_clusters, c.largest, c.mean_size
        r.fraction_in_clusters, r.fractal_dimension = c.fraction_in_clusters, c.fractal_dimension
        r.fractal_dimension_ensemble, r.clusters_bonded_by = c.fractal_dimension_ensemble, c.bonded_by
        dlvo = c.bonded_by == "dlvo"
        r.n_primary_bonds = np.where(dlvo, c.n_primary_bonds, -1)
        r.n_secondary_bonds = np.where(dlvo, c.n_secondary_bonds, -1)
        r.t_c_s, r.t_c_step = s.t_c_s, s.t_c_step
        rows = []
        for k in range(n):
            cath = bool(d.has_cathode[k])

            def dep(v, cath=cath):
                return _clean(v) if cath else None

            rows.append({
                "frame": int(d.frame[k]), "step": int(d.step[k]), "time_s": _clean(d.time_s[k]),
                "n_particles": n_part,
                "deposit_count": int(d.count[k]) if cath else None, "front_mean_m": dep(d.front_mean_m[k]),
                "front_max_m": dep(d.front_max_m[k]), "front_roughness_m": dep(d.front_roughness_m[k]),
                "band_lo_m": dep(d.band_lo_m[k]), "band_hi_m": dep(d.band_hi_m[k]),
                "n_band": int(p.n_selected[k]),
                "packing_density": _clean(p.packing_density[k]),
                "local_density_mean": _clean(p.local_density_mean[k]),
                "psi6": None if three_d else _clean(o.order[k]),
                "q6": _clean(o.order[k]) if three_d else None,
                "order_local_mean": _clean(o.order_local_mean[k]),
                "coordination_mean": _clean(o.coordination_mean[k]),
                "state": s.state[k], "f_primary": _clean(s.f_primary[k]), "f_secondary": _clean(s.f_secondary[k]),
                "f_bound": _clean(s.f_bound[k]), "n_zone": int(s.n_zone[k]), "regime_dlvo": s.regime_dlvo[k],
                "n_clusters": int(c.n_clusters[k]), "largest_cluster": int(c.largest[k]),
                "mean_cluster_size": _clean(c.mean_size[k]), "fraction_in_clusters": _clean(c.fraction_in_clusters[k]),
                "n_primary_bonds": int(c.n_primary_bonds[k]) if dlvo[k] else None,
                "n_secondary_bonds": int(c.n_secondary_bonds[k]) if dlvo[k] else None,
                "fractal_dimension": _clean(c.fractal_dimension[k]),
                "fractal_dimension_ensemble": _clean(c.fractal_dimension_ensemble[k]),
                "deposit_state": s.deposit_state[k], "deposit_f_primary": _clean(s.deposit_f_primary[k]),
                "deposit_f_secondary": _clean(s.deposit_f_secondary[k]),
                "state_resolved": s.state_resolved[k], "state_source": s.state_source[k],
            })
        self.rows = rows

    @property
    def final(self) -> dict | None:
        return self.rows[-1] if self.rows else None

    @property
    def t_c_s(self):
        return self.state.results.get("t_c_s") if getattr(self.state, "_ran", False) else None

    @property
    def last_frame(self):
        return getattr(self._last, "frame", None)

    def to_dict(self) -> dict:
        tr = self.trajectory
        meta = {}
        if isinstance(tr, DumpTrajectory):
            meta = {"dump": str(tr.path), "run_json": None if tr.run_json_path is None else str(tr.run_json_path),
                    "length_unit": tr.length_unit, "dt_s": tr.dt_s, "dimension": tr.dimension,
                    "periodic": [bool(x) for x in tr.periodic], "radius_column": tr.has_radius,
                    "state_columns": list(tr.columns), "interaction": tr.interaction.to_dict(),
                    "interaction_known": tr.interaction.known, "cathode": tr.has_cathode,
                    "cathode_y_m": tr.cathode_y_m if tr.has_cathode else None}
        s = self.state.results if getattr(self.state, "_ran", False) else {}
        c = self.clusters.results if getattr(self.clusters, "_ran", False) else {}
        return _clean({
            **meta,
            "n_frames": len(self.rows),
            "options": self.options,
            "notes": self.notes,
            "frames": self.rows,
            "final": self.final,
            "t_c_s": s.get("t_c_s"),
            "t_c_step": s.get("t_c_step"),
            "t_c_threshold": self.criteria.coagulated_fraction,
            "final_cluster_sizes": c.get("size_distribution", {}),
            "error": None if self.error is None else str(self.error),
        })

    def to_json(self, **kw) -> str:
        return json.dumps(self.to_dict(), allow_nan=False, **kw)

    # --- tables ----------------------------------------------------------------------------
    def write_tables(self, folder) -> list[Path]:
        """Write the CSV tables and analysis.json into ``folder``; returns the paths."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        out = []

        def write(name, header, rows):
            path = folder / name
            with open(path, "w", newline="") as f:
                w = csv.writer(f)
                w.writerow(header)
                for row in rows:
                    w.writerow(["" if v is None else v for v in row])
            out.append(path)

        write("frames.csv", FRAME_KEYS, ([fr.get(k) for k in FRAME_KEYS] for fr in self.rows))
        if getattr(self.profiles, "_ran", False) and self.profiles.n_frames:
            pr = self.profiles.results
            q = Profiles.QUANTITIES

            def prow():
                for k in range(pr.frame.size):
                    for b in range(pr.y_centers_m.size):
                        yield [int(pr.frame[k]), int(pr.step[k]), _clean(pr.time_s[k]), float(pr.y_edges_m[b]),
                               float(pr.y_edges_m[b + 1]), float(pr.y_centers_m[b])] + [_clean(pr[x][k, b]) for x in q]

            write("profiles.csv", ["frame", "step", "time_s", "y_lo_m", "y_hi_m", "y_center_m", *q], prow())
        c = self.clusters.results if getattr(self.clusters, "_ran", False) else {}
        write("clusters.csv", ["size", "n_clusters"], sorted(c.get("size_distribution", {}).items()))
        f = self.last_frame
        if f is not None:
            write(*self._particle_table(f))
            b = c.get("last_bonds")
            if b is not None:
                sel = b.kind > 0
                write("bonds.csv", ["id_i", "id_j", "h_m", "energy_kT", "kind"],
                      zip(f.ids[b.i[sel]].tolist(), f.ids[b.j[sel]].tolist(), b.h_m[sel].tolist(),
                          b.energy_kT[sel].tolist(), [KIND_NAMES[int(k)] for k in b.kind[sel]]))
        path = folder / "analysis.json"
        path.write_text(self.to_json(indent=1) + "\n")
        out.append(path)
        return out

    def _particle_table(self, f):
        d = f.dimension
        dep = self.deposit.results.last_mask
        band = self.packing.results.last_mask
        loc = self.packing.results.last_local_density
        order = self.order.results.last_particle_order
        z = self.order.results.last_coordination
        labels = self.clusters.results.last_labels
        bonds = self.clusters.results.last_bonds
        strongest = bonds.particle_kind() if bonds is not None else np.zeros(f.n, int)
        by = self.clusters.results.bonded_by
        dlvo = bool(len(by)) and by[-1] == "dlvo"
        oname = "psi6_abs" if d == 2 else "q6"
        omag = np.abs(order) if d == 2 else order
        header = ["id", "type", "x_m", "y_m"] + (["z_m"] if d == 3 else []) + [
            "radius_m", "in_deposit", "in_selection", "local_density", oname] + (
            ["psi6_re", "psi6_im"] if d == 2 else []) + ["coordination", "strongest_bond", "cluster"]

        def rows():
            for n in range(f.n):
                row = [int(f.ids[n]), f.types[n]] + f.positions_m[n].tolist() + [
                    float(f.radii_m[n]), int(dep[n]), int(band[n]), _clean(loc[n]), _clean(omag[n])]
                if d == 2:
                    row += [_clean(order[n].real), _clean(order[n].imag)]
                row += [int(z[n]), KIND_NAMES[int(strongest[n])] if dlvo else "unknown", int(labels[n])]
                yield row

        return "particles.csv", header, rows()


__all__ = ["DepositAnalysis", "FRAME_KEYS", "Region", "StateCriteria"]
