"""Clusters of bonded particles, cluster-size distribution and fractal dimension.

Clusters are the connected components of the graph of classified bonds
(:class:`~epd.analysis.bonds.BondClassifier`; default: primary and secondary bonds), over all
particles or a selection (e.g. the suspension ahead of the deposit); with
``bond_types=("contact",)``, or when the interaction is unknown (a dump without run.json or
parameters), the contacts of :func:`~epd.analysis.neighbors.contacts` instead (clusters by
distance; ``results.bonded_by`` says which). Periodic directions are
respected: each cluster is unwrapped along its bonds (minimum image) before its centre and
radius of gyration Rg = sqrt(<``|p - p_cm|^2``>) (centres, equal weights) are computed.

Fractal dimension, from radius-of-gyration scaling N ~ Rg^D:

- ``fractal_dimension`` (of the largest cluster): nested sub-clusters. Around up to 100
  centres taken from the cluster's core (particles within 0.3 R_max of its centre of mass,
  R_max the largest distance from it), the particles within R form a sub-cluster of N(R)
  particles with Rg(R) about the centre; D is the slope of log <N> against log <Rg> for ten
  R from 4 mean radii to 0.5 R_max (the outer, still-growing part is left out). A hollow
  cluster (fewer than 5 particles in the core) takes its 10 % most central particles as
  centres. Needs at least 50 particles (else NaN). Off-lattice DLA gives 1.69 +- 0.03 on 1000-2000 particle clusters
  (Witten & Sander: 1.71).
- ``fractal_dimension_ensemble``: the slope of log N_c against log Rg_c over all clusters of at
  least ``min_size`` (10) particles; NaN unless there are 5 such clusters spanning a factor 4 in N.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components

from ..errors import InputError
from .base import FrameAnalysis
from .bonds import KIND_NAMES, PRIMARY, SECONDARY, BondClassifier, Bonds
from .dump import Frame
from .neighbors import contacts

_NAME_TO_KIND = {v: k for k, v in KIND_NAMES.items()}


def cluster_labels(frame: Frame, i, j, mask=None):
    """Connected components of the bonds (i, j) among ``mask`` (N,) (default all).

    Returns ``labels`` (N,) (-1 outside the mask) and ``sizes`` (n_clusters,); every selected
    particle is in a cluster (a lone particle is a cluster of size 1).
    """
    n = frame.n
    sel = np.ones(n, bool) if mask is None else np.asarray(mask, bool)
    keep = sel[i] & sel[j]
    i, j = i[keep], j[keep]
    g = coo_matrix((np.ones(i.size), (i, j)), shape=(n, n))
    _, lab = connected_components(g, directed=False)
    labels = np.full(n, -1, dtype=np.int64)
    _, labels[sel] = np.unique(lab[sel], return_inverse=True)
    sizes = np.bincount(labels[sel]) if sel.any() else np.zeros(0, int)
    return labels, sizes


def unwrap(frame: Frame, labels, i, j) -> np.ndarray:
    """Positions with each cluster made whole across periodic faces (walk along its bonds).

    One breadth-first pass from a virtual root joined to one member of every cluster gives each
    particle a parent along the bonds; the offsets to the cluster's first member are then summed
    by pointer doubling (log2 of the depth vectorised steps).
    """
    pos = frame.positions_m.copy()
    if not frame.periodic.any() or i.size == 0:
        return pos
    keep = (labels[i] >= 0) & (labels[i] == labels[j])
    i, j = i[keep], j[keep]
    n = frame.n
    sel = np.nonzero(labels >= 0)[0]
    _, first = np.unique(labels[sel], return_index=True)
    reps = sel[first]
    rows = np.r_[i, reps]
    cols = np.r_[j, np.full(reps.size, n)]
    g = coo_matrix((np.ones(rows.size), (rows, cols)), shape=(n + 1, n + 1)).tocsr()
    _, pred = breadth_first_order(g, n, directed=False, return_predecessors=True)
    parent = pred[:n].copy()
    roots = (parent < 0) | (parent == n)
    parent[roots] = np.nonzero(roots)[0]
    off = frame.positions_m - frame.positions_m[parent]
    frame.minimum_image(off)
    anc = parent
    while True:
        nxt = anc[anc]
        if np.array_equal(nxt, anc):
            break
        off = off + off[anc]
        anc = nxt
    return frame.positions_m[anc] + off


def gyration(pos, labels, n_clusters):
    """Centre (n_clusters, d) and radius of gyration (n_clusters,) of each cluster."""
    sel = labels >= 0
    lab = labels[sel]
    p = pos[sel]
    cnt = np.bincount(lab, minlength=n_clusters).astype(float)
    com = np.stack([np.bincount(lab, weights=p[:, k], minlength=n_clusters) for k in range(p.shape[1])], 1)
    com /= np.maximum(cnt, 1.0)[:, None]
    r2 = np.sum((p - com[lab]) ** 2, axis=1)
    rg = np.sqrt(np.bincount(lab, weights=r2, minlength=n_clusters) / np.maximum(cnt, 1.0))
    return com, rg


def fractal_dimension_nested(pos, mean_radius, max_centres: int = 100) -> float:
    """D of one cluster from N(R) ~ Rg(R)^D of nested sub-clusters (see the module docstring)."""
    n = pos.shape[0]
    if n < 50:
        return float("nan")
    com = pos.mean(axis=0)
    r = np.linalg.norm(pos - com, axis=1)
    rmax = float(r.max())
    r_lo, r_hi = 4.0 * mean_radius, 0.5 * rmax
    if not r_hi > 2.0 * r_lo:
        return float("nan")
    core = np.nonzero(r <= 0.3 * rmax)[0]
    if core.size < 5:  # a hollow or two-lobed cluster: the particles nearest to its centre
        core = np.argsort(r)[: max(5, n // 10)]
    core = core[np.linspace(0, core.size - 1, min(max_centres, core.size)).astype(int)]
    c = pos - com
    cc = c[core]
    d2 = np.maximum(np.sum(cc**2, 1)[:, None] + np.sum(c**2, 1)[None, :] - 2.0 * cc @ c.T, 0.0)
    radii = np.geomspace(r_lo, r_hi, 10)
    # one pass: each distance's shell between consecutive R, then cumulative counts and sums per centre
    nr, nc = radii.size, cc.shape[0]
    shell = np.searchsorted(radii * radii, d2, side="left")  # d2 <= R_k^2  <=>  shell <= k
    flat = (np.arange(nc)[:, None] * (nr + 1) + shell).ravel()
    cnt = np.cumsum(np.bincount(flat, minlength=nc * (nr + 1)).reshape(nc, nr + 1), axis=1)[:, :nr]
    s2 = np.cumsum(np.bincount(flat, weights=d2.ravel(), minlength=nc * (nr + 1)).reshape(nc, nr + 1), axis=1)[:, :nr]
    with np.errstate(divide="ignore", invalid="ignore"):
        rg = np.sqrt(s2 / cnt)
        ln_n = np.log(cnt.mean(axis=0))
        ln_rg = np.log(rg.mean(axis=0))
    ok = np.isfinite(ln_n) & np.isfinite(ln_rg)
    if ok.sum() < 4 or np.ptp(ln_rg[ok]) <= 0:
        return float("nan")
    return float(np.polyfit(ln_rg[ok], ln_n[ok], 1)[0])


def fractal_dimension_ensemble(sizes, rg, min_size: int = 10) -> float:
    """Slope of log N_c vs log Rg_c over clusters with N_c >= min_size (NaN if too few, see module)."""
    sizes = np.asarray(sizes)
    rg = np.asarray(rg)
    ok = (sizes >= min_size) & (rg > 0)
    if ok.sum() < 5 or sizes[ok].max() < 4 * sizes[ok].min():
        return float("nan")
    return float(np.polyfit(np.log(rg[ok]), np.log(sizes[ok]), 1)[0])


class Clusters(FrameAnalysis):
    """Clusters of bonded particles per frame.

    Parameters: ``classifier`` (:class:`BondClassifier`; default one with the frame's
    interaction), ``bond_types`` (names among "primary", "secondary"), ``selection`` (None = all
    particles, or a callable ``frame -> mask``), ``min_size`` (of the ensemble fit).

    Results per frame: ``n_clusters`` (clusters of >= 2 particles), ``largest`` (particles),
    ``mean_size`` (weight-average sum s^2 / sum s over all selected particles), ``fraction_in_clusters``,
    ``n_primary_bonds``, ``n_secondary_bonds``, ``fractal_dimension`` (largest cluster),
    ``fractal_dimension_ensemble``, ``largest_rg_m``. Last frame: ``last_labels`` (N,),
    ``last_sizes`` (n_clusters,), ``size_distribution`` (dict size -> number of clusters),
    ``last_bonds`` (:class:`~epd.analysis.bonds.Bonds`).
    """

    def __init__(self, trajectory, classifier: BondClassifier | None = None,
                 bond_types=("primary", "secondary"), selection=None, min_size: int = 10, verbose: bool = False,
                 **reader):
        super().__init__(trajectory, verbose=verbose, **reader)
        bond_types = tuple(bond_types)
        if bond_types != ("contact",):
            bad = [b for b in bond_types if b not in ("primary", "secondary")]
            if bad or not bond_types:
                raise InputError("bond_types", bond_types,
                                 "a non-empty subset of ('primary', 'secondary'), or ('contact',)")
        self.classifier = classifier or BondClassifier()
        self.by_contact = bond_types == ("contact",)
        self.kinds = () if self.by_contact else tuple(_NAME_TO_KIND[b] for b in bond_types)
        self.selection = selection
        self.min_size = int(min_size)

    def _prepare(self):
        self._rows = []
        self._by = []

    def _bonds(self, f: Frame):
        """(bonds, bonded mask, by): DLVO-classified bonds, or contacts when asked or when the
        interaction is unknown (clusters by distance, a geometry-only analysis)."""
        if not self.by_contact and (self.classifier.interaction or f.interaction).known:
            bonds = self.classifier.classify(f)
            return bonds, bonds.of_kind(*self.kinds), "dlvo"
        i, j, h, _ = contacts(f, self.classifier.contact_gap_factor)
        bonds = Bonds(f.n, i, j, h, np.full(i.size, np.nan), np.zeros(i.size, dtype=np.int8))
        return bonds, np.ones(i.size, dtype=bool), "contact"

    def _single_frame(self):
        f = self._frame
        bonds, b, by = self._bonds(f)
        self._by.append(by)
        mask = None if self.selection is None else self.selection(f)
        labels, sizes = cluster_labels(f, bonds.i[b], bonds.j[b], mask)
        multi = sizes[sizes >= 2]
        pos = unwrap(f, labels, bonds.i[b], bonds.j[b])
        com, rg = gyration(pos, labels, sizes.size)
        if sizes.size:
            big = int(np.argmax(sizes))
            d_big = fractal_dimension_nested(pos[labels == big], f.mean_radius_m)
            largest, rg_big = int(sizes[big]), float(rg[big])
        else:
            d_big, largest, rg_big = float("nan"), 0, float("nan")
        tot = sizes.sum()
        self._rows.append((
            multi.size, largest,
            float((sizes.astype(float) ** 2).sum() / tot) if tot else float("nan"),
            float(multi.sum() / tot) if tot else float("nan"),
            int(np.sum(bonds.kind == PRIMARY)), int(np.sum(bonds.kind == SECONDARY)),
            d_big, fractal_dimension_ensemble(sizes, rg, self.min_size), rg_big,
        ))
        self._last = (labels, sizes, bonds)

    def _conclude(self):
        a = np.array(self._rows, dtype=float).reshape(-1, 9)
        r = self.results
        r.bonded_by = np.asarray(self._by, dtype=object)  # "dlvo" or "contact" per frame
        r.n_clusters, r.largest = a[:, 0].astype(int), a[:, 1].astype(int)
        r.mean_size, r.fraction_in_clusters = a[:, 2], a[:, 3]
        r.n_primary_bonds, r.n_secondary_bonds = a[:, 4].astype(int), a[:, 5].astype(int)
        r.fractal_dimension, r.fractal_dimension_ensemble, r.largest_rg_m = a[:, 6], a[:, 7], a[:, 8]
        labels, sizes, bonds = getattr(self, "_last", (None, None, None))
        r.last_labels, r.last_sizes, r.last_bonds = labels, sizes, bonds
        if sizes is not None and sizes.size:
            s, c = np.unique(sizes, return_counts=True)
            r.size_distribution = {int(k): int(v) for k, v in zip(s, c)}
        else:
            r.size_distribution = {}


__all__ = ["Clusters", "cluster_labels", "unwrap", "gyration", "fractal_dimension_nested",
           "fractal_dimension_ensemble"]
