"""Laguerre (power) tessellation in 2D and 3D from scipy's ConvexHull of lifted points.

The power distance of a point x to particle i is ``|x - p_i|^2`` - a_i^2. The cell of i holds the
points nearer to i in that sense than to any other particle; for equal radii the tessellation
is the ordinary Voronoi one, and for unequal radii the cell walls are the radical planes, which
never cut a particle unless particles overlap (Gellatly & Finney 1982; Okabe et al. 2000 §3.1).

Construction: lift each point to (p, ``|p|^2`` - a^2) in d+1 dimensions; the lower facets of the
convex hull form the regular (weighted Delaunay) triangulation, and the facet with plane
z = g.x + c has as its dual vertex the power centre g/2. A cell's walls are dual to the
triangulation's edges: in 2D the segment between the centres of the two triangles sharing an
edge; in 3D the polygon of the centres of the ring of tetrahedra around an edge. Cell measures
(area / volume) follow from the divergence theorem, V_i = (1/d) sum_f A_f (c_f - p_i).u_f, which
also holds when a particle lies outside its own (power) cell.

Boundaries: periodic directions are handled by images (p +- L), fixed walls by mirror images
(2 lo - p, 2 hi - p), which puts the cell wall exactly on the box face. Images are added within
a margin of the box faces; the margin grows until no cell depends on a left-out image
(see :func:`power_diagram`).

Points whose cell is empty (possible only for strongly overlapping particles of unequal size)
get measure 0 and no neighbours. Positions should be given in units of the particle size
(the frame-level helper in :mod:`epd.analysis.neighbors` scales them) for Qhull's tolerances.
The exactness check makes the result independent of the image margin (tested).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError, cKDTree

ORIGINAL, PERIODIC_IMAGE, MIRROR_IMAGE = 0, 1, 2


@dataclass
class PowerDiagram:
    """Cells and neighbours of the original points of a Laguerre tessellation.

    measure (n,): cell area (2D) or volume (3D); NaN where a cell could not be closed.
    i, j (m,): directed neighbour pairs between original points (each pair both ways);
    vectors (m, d): p_j - p_i with the image actually adjacent (periodic vector);
    weights (m,): length (2D) or area (3D) of the shared cell wall;
    mirror (m,): True where the neighbour is the mirror image of j across a fixed wall
    (a wall contact, not a real neighbour); n_neighbors (n,) real neighbours per point.
    """

    measure: np.ndarray
    i: np.ndarray
    j: np.ndarray
    vectors: np.ndarray
    weights: np.ndarray
    mirror: np.ndarray
    margin: float

    @property
    def n(self) -> int:
        return int(self.measure.shape[0])

    def real(self) -> PowerDiagram:
        """Only the neighbour pairs between real particles (mirror-image walls dropped)."""
        k = ~self.mirror
        return PowerDiagram(self.measure, self.i[k], self.j[k], self.vectors[k], self.weights[k], self.mirror[k],
                            self.margin)

    @property
    def n_neighbors(self) -> np.ndarray:
        k = ~self.mirror
        return np.bincount(self.i[k], minlength=self.n)


def _images(points, radii, lo, hi, periodic, margin, mirror_margin=None):
    """All first-order images (periodic +-L, mirrors at both fixed faces) and which are kept.

    Direction by direction, every current point gets its images; an image is *kept* when its
    source is kept and lies within ``margin`` of the face it is imaged across (periodic faces) or
    of the outermost particle towards a fixed face (so corners are covered). ``mirror_margin`` (default ``margin``) applies to the fixed faces. Returns points,
    radii, original index, kind and the kept mask; the kept points feed the triangulation, the
    others are checked afterwards (:func:`power_diagram`).
    """
    mm = margin if mirror_margin is None else mirror_margin
    n, d = points.shape
    pts = points.copy()
    rad = radii.copy()
    orig = np.arange(n)
    kind = np.zeros(n, dtype=np.int8)
    kept = np.ones(n, dtype=bool)
    L = hi - lo
    for k in range(d):
        x = pts[:, k]
        if periodic[k]:
            m = min(margin, L[k])
            near_lo, near_hi = x < lo[k] + m, x >= hi[k] - m
            add_lo, add_hi = pts.copy(), pts.copy()
            add_lo[:, k] += L[k]
            add_hi[:, k] -= L[k]
            img_kind = np.maximum(kind, PERIODIC_IMAGE)
            new_kind = [img_kind, img_kind]
        else:
            # fixed faces: mirror the particles within the margin of the lowest / highest particle
            # (not of the face), so an empty layer at a wall (the box top) costs nothing
            near_lo, near_hi = x < x.min() + mm, x > x.max() - mm
            add_lo, add_hi = pts.copy(), pts.copy()
            add_lo[:, k] = 2.0 * lo[k] - add_lo[:, k]
            add_hi[:, k] = 2.0 * hi[k] - add_hi[:, k]
            new_kind = [np.full(pts.shape[0], MIRROR_IMAGE, np.int8)] * 2
        pts = np.concatenate([pts, add_lo, add_hi])
        rad = np.concatenate([rad, rad, rad])
        orig = np.concatenate([orig, orig, orig])
        kind = np.concatenate([kind, *new_kind])
        kept = np.concatenate([kept, kept & near_lo, kept & near_hi])
    return pts, rad, orig, kind, kept


def _regular_triangulation(pts, rad):
    """Lower-hull simplices, their power centres, and a flag per point 'on the outer boundary'."""
    d = pts.shape[1]
    centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    q = pts - centre
    lifted = np.column_stack([q, np.einsum("ij,ij->i", q, q) - rad**2])
    try:
        hull = ConvexHull(lifted)
    except QhullError:
        hull = ConvexHull(lifted, qhull_options="QJ")
    eq = hull.equations
    lower = eq[:, d] < -1e-12
    simp = hull.simplices[lower]
    cen = -eq[lower, :d] / (2.0 * eq[lower, d : d + 1]) + centre
    # a lower facet next to a non-lower facet is on the outer boundary: its vertices have open cells
    nb_lower = lower[hull.neighbors[lower]]
    boundary = np.zeros(pts.shape[0], dtype=bool)
    boundary[simp[~nb_lower.all(axis=1)].ravel()] = True
    return simp, cen, boundary


def _walls_2d(pts, simp, cen):
    """Cell walls (edges of the triangulation) in 2D: endpoints a<b, wall length, a wall point."""
    e = np.concatenate([simp[:, [0, 1]], simp[:, [1, 2]], simp[:, [2, 0]]])
    tri = np.tile(np.arange(simp.shape[0]), 3)
    e.sort(axis=1)
    key = e[:, 0].astype(np.int64) * pts.shape[0] + e[:, 1]
    order = np.argsort(key, kind="stable")
    key, e, tri = key[order], e[order], tri[order]
    first = np.r_[True, key[1:] != key[:-1]]
    start = np.nonzero(first)[0]
    count = np.diff(np.r_[start, key.size])
    ok = count == 2
    s = start[ok]
    a, b = e[s, 0], e[s, 1]
    c1, c2 = cen[tri[s]], cen[tri[s + 1]]
    length = np.linalg.norm(c1 - c2, axis=1)
    return a, b, length, c1


def _walls_3d(pts, simp, cen):
    """Cell walls in 3D: one polygon per triangulation edge (ring of tetrahedron centres)."""
    pairs = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]
    e = np.concatenate([simp[:, list(p)] for p in pairs])
    tet = np.tile(np.arange(simp.shape[0]), len(pairs))
    e.sort(axis=1)
    key = e[:, 0].astype(np.int64) * pts.shape[0] + e[:, 1]
    pa, pb = pts[e[:, 0]], pts[e[:, 1]]
    u = pb - pa
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    ref = np.zeros_like(u)
    ref[np.arange(u.shape[0]), np.argmin(np.abs(u), axis=1)] = 1.0
    e1 = np.cross(u, ref)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.cross(u, e1)
    c = cen[tet] - pa
    x, y = np.einsum("ij,ij->i", c, e1), np.einsum("ij,ij->i", c, e2)
    # the wall polygon is convex but need not surround the edge axis (non-Gabriel edges):
    # order its vertices by angle around their own mean
    _, inv, cnt = np.unique(key, return_inverse=True, return_counts=True)
    mx = np.bincount(inv, weights=x) / cnt
    my = np.bincount(inv, weights=y) / cnt
    ang = np.arctan2(y - my[inv], x - mx[inv])
    order = np.lexsort((ang, key))
    key, e, x, y, tet = key[order], e[order], x[order], y[order], tet[order]
    first = np.r_[True, key[1:] != key[:-1]]
    start = np.nonzero(first)[0]
    count = np.diff(np.r_[start, key.size])
    group = np.repeat(np.arange(start.size), count)
    nxt = np.arange(key.size) + 1
    last = np.r_[start[1:], key.size] - 1
    nxt[last] = start
    cross = x * y[nxt] - x[nxt] * y
    area = 0.5 * np.abs(np.bincount(group, weights=cross, minlength=start.size))
    area[count < 3] = 0.0
    a, b = e[start, 0], e[start, 1]
    wall_pt = cen[tet[start]]
    return a, b, area, wall_pt


def _diagram(points, radii, lo, hi, periodic, margin, mirror_margin):
    n, d = points.shape
    all_pts, all_rad, all_orig, all_kind, kept = _images(points, radii, lo, hi, periodic, margin, mirror_margin)
    pts, rad, orig, kind = all_pts[kept], all_rad[kept], all_orig[kept], all_kind[kept]
    simp, cen, boundary = _regular_triangulation(pts, rad)
    walls = _walls_2d if d == 2 else _walls_3d
    a, b, w, wall_pt = walls(pts, simp, cen)
    u = pts[b] - pts[a]
    dist = np.linalg.norm(u, axis=1)
    u /= dist[:, None]
    ha = np.einsum("ij,ij->i", wall_pt - pts[a], u)  # signed height of a below the wall
    hb = np.einsum("ij,ij->i", pts[b] - wall_pt, u)
    measure = np.zeros(n)
    sel_a = kind[a] == ORIGINAL
    sel_b = kind[b] == ORIGINAL
    np.add.at(measure, a[sel_a], w[sel_a] * ha[sel_a] / d)
    np.add.at(measure, b[sel_b], w[sel_b] * hb[sel_b] / d)
    open_cell = boundary[:n]
    measure[open_cell] = np.nan
    # directed neighbour pairs from each original endpoint
    ii = np.concatenate([a[sel_a], b[sel_b]])
    jj_pt = np.concatenate([b[sel_a], a[sel_b]])
    vec = pts[jj_pt] - pts[ii]
    ww = np.concatenate([w[sel_a], w[sel_b]])
    mirror = kind[jj_pt] == MIRROR_IMAGE
    diag = PowerDiagram(measure, ii, orig[jj_pt], vec, ww, mirror, margin)
    # exactness: no left-out image may have a smaller power distance to a vertex of an original's
    # cell than the vertex's own generators (pow = |c - p|^2 - a^2, the same for all of them)
    own = (kind[simp] == ORIGINAL).any(axis=1)
    c = cen[own]
    g = simp[own, 0]
    pw = np.sum((c - pts[g]) ** 2, axis=1) - rad[g] ** 2
    missing = all_pts[~kept]
    bad_kinds = set()  # kinds of left-out images that would cut a cell
    if missing.shape[0] and c.shape[0]:
        amax = float(all_rad.max())
        tree = cKDTree(missing)
        reach = np.sqrt(np.maximum(pw, 0.0) + amax**2)
        hits = tree.query_ball_point(c, reach, return_length=True)
        if np.any(hits):
            cand = np.nonzero(hits)[0]
            lists = tree.query_ball_point(c[cand], reach[cand])
            v = np.repeat(cand, [len(x) for x in lists])
            q = np.concatenate([np.asarray(x, dtype=int) for x in lists])
            cut = np.sum((missing[q] - c[v]) ** 2, axis=1) - all_rad[~kept][q] ** 2 < pw[v] - 1e-12 * np.abs(pw[v])
            bad_kinds = set(np.unique(all_kind[~kept][q[cut]]).tolist())
    return diag, bad_kinds, open_cell


def power_diagram(points, radii, box_lo, box_hi, periodic, margin=None, max_rounds=3) -> PowerDiagram:
    """Laguerre tessellation of ``points`` (n, d), d = 2 or 3, in a box with periodic/fixed faces.

    ``margin`` is the initial image margin (default: 3 mean spacings + 6 max radii). After each
    construction the result is checked exactly: every vertex of an original's cell must have no
    left-out (first-order) image with a smaller power distance than its own generators, and no
    original cell may be open; otherwise the tessellation is rebuilt with all first-order
    images of the offending kind (periodic or mirror; margin = box size). A dilute region or an empty top of the box makes large cells and may
    need a larger margin; the check keeps the result independent of the initial margin.
    """
    points = np.asarray(points, dtype=float)
    radii = np.asarray(radii, dtype=float)
    lo = np.asarray(box_lo, dtype=float)
    hi = np.asarray(box_hi, dtype=float)
    periodic = np.asarray(periodic, dtype=bool)
    n, d = points.shape
    if d not in (2, 3):
        raise ValueError("points must be (n, 2) or (n, 3)")
    L = hi - lo
    if n < d + 1:
        return PowerDiagram(np.full(n, np.nan), np.zeros(0, int), np.zeros(0, int), np.zeros((0, d)),
                            np.zeros(0), np.zeros(0, bool), 0.0)
    amax = float(radii.max())
    if margin is None:
        spacing = float(np.prod(L) / n) ** (1.0 / d)
        margin = 3.0 * spacing + 6.0 * amax
    margin = min(float(margin), float(L.max()))
    mirror_margin = margin
    full = float(L.max())
    for _ in range(max_rounds):
        diag, bad, open_cell = _diagram(points, radii, lo, hi, periodic, margin, mirror_margin)
        if not bad and not open_cell.any():
            return diag
        if margin >= full and mirror_margin >= full:
            return diag
        # the default margin fails mostly where an empty part of the box (e.g. above the
        # suspension) makes cells that reach far; there every image of that kind matters
        # periodic images first (a missing mirror of a missing periodic image counts as a mirror)
        if (PERIODIC_IMAGE in bad or open_cell.any()) and margin < full:
            margin = full
        else:
            mirror_margin = full
    return diag
