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

Speed: Qhull's cost per point grows several-fold between 1e3 and 1e5 points, so large 2D sets are
triangulated in tiles of about ``TILE_POINTS`` originals with a halo, checked by the same exact
criterion (a tile's cells are the full triangulation's; tested against one triangulation).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError, cKDTree

ORIGINAL, PERIODIC_IMAGE, MIRROR_IMAGE = 0, 1, 2
#: points per tile of the triangulation (Qhull's cost per point grows several-fold from 1e3 to 1e5 points)
TILE_POINTS = 1500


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


def _cells(pts, rad, kind, orig, n, sub, own):
    """Walls of the owned originals ``own`` from the regular triangulation of the points ``sub``.

    Returns the measure contributions (owner, value), the directed pairs from owned points (point
    indices into ``pts``), their wall sizes, the owned originals on the outer boundary of this
    triangulation (open cells) and the power centres and powers of the owned cells' vertices.
    """
    d = pts.shape[1]
    p = pts[sub]
    simp, cen, boundary = _regular_triangulation(p, rad[sub])
    walls = _walls_2d if d == 2 else _walls_3d
    a, b, w, wall_pt = walls(p, simp, cen)
    u = p[b] - p[a]
    dist = np.linalg.norm(u, axis=1)
    u /= dist[:, None]
    ha = np.einsum("ij,ij->i", wall_pt - p[a], u)  # signed height of a below the wall
    hb = np.einsum("ij,ij->i", p[b] - wall_pt, u)
    own_l = own[sub]
    sel_a, sel_b = own_l[a], own_l[b]
    a_g, b_g = sub[a], sub[b]
    owner = np.concatenate([a_g[sel_a], b_g[sel_b]])
    value = np.concatenate([w[sel_a] * ha[sel_a] / d, w[sel_b] * hb[sel_b] / d])
    ii = np.concatenate([a_g[sel_a], b_g[sel_b]])
    jj = np.concatenate([b_g[sel_a], a_g[sel_b]])
    ww = np.concatenate([w[sel_a], w[sel_b]])
    open_own = sub[boundary & own_l]
    has_own = own_l[simp].any(axis=1)
    c = cen[has_own]
    g = sub[simp[has_own, 0]]
    pw = np.sum((c - pts[g]) ** 2, axis=1) - rad[g] ** 2
    return owner, value, ii, jj, ww, open_own, c, pw


def _cuts(tree, cand_pts, cand_rad, c, pw, amax, exclude=None):
    """Indices (into the tree's points) of the points with a smaller power distance to a vertex
    ``c`` than its generators (``pw``); ``exclude`` (bool over the tree's points) are skipped."""
    if not c.shape[0]:
        return np.zeros(0, dtype=int)
    reach = np.sqrt(np.maximum(pw, 0.0) + amax**2)
    lists = tree.query_ball_point(c, reach)
    cnt = np.fromiter((len(x) for x in lists), dtype=np.int64, count=len(lists))
    if not cnt.any():
        return np.zeros(0, dtype=int)
    v = np.repeat(np.arange(c.shape[0]), cnt)
    q = np.concatenate([np.asarray(x, dtype=int) for x in lists])
    if exclude is not None:
        keep = ~exclude[q]
        v, q = v[keep], q[keep]
    cut = np.sum((cand_pts[q] - c[v]) ** 2, axis=1) - cand_rad[q] ** 2 < pw[v] - 1e-12 * np.abs(pw[v])
    return q[cut]


def _outside(c, r, lo, hi):
    """Vertices whose ball (c, r) is not inside the box [lo, hi] (per direction)."""
    return np.any((c - r[:, None] <= lo) | (c + r[:, None] >= hi), axis=1)


def _tiles(x, idx, size):
    """Split the points ``idx`` (rows of ``x``) at medians along their longest extent into groups of <= size."""
    if idx.size <= size:
        return [idx]
    p = x[idx]
    k = int(np.argmax(p.max(axis=0) - p.min(axis=0)))
    half = idx.size // 2
    part = np.argpartition(p[:, k], half)
    return _tiles(x, idx[part[:half]], size) + _tiles(x, idx[part[half:]], size)


def _diagram(points, radii, lo, hi, periodic, margin, mirror_margin, tile_points=None):
    n, d = points.shape
    all_pts, all_rad, all_orig, all_kind, kept = _images(points, radii, lo, hi, periodic, margin, mirror_margin)
    pts, rad, orig, kind = all_pts[kept], all_rad[kept], all_orig[kept], all_kind[kept]
    m = pts.shape[0]
    amax = float(all_rad.max())
    measure = np.zeros(n)
    open_cell = np.zeros(n, dtype=bool)
    parts, verts = [], []
    if tile_points is None or n <= tile_points or d == 3:  # 3D: the halo of a tile costs more than it saves
        groups: list[tuple[np.ndarray | None, np.ndarray]] = [(np.arange(m), np.arange(n))]
    else:
        groups = [(None, t) for t in _tiles(pts, np.arange(n), int(tile_points))]
    tree = None
    for sub, own_idx in groups:
        own = np.zeros(m, dtype=bool)
        own[own_idx] = True
        if sub is None:
            # a tile: its originals and every kept point in the box of their reaches, widened until no
            # point left out cuts an owned cell (then the cells are those of all kept points)
            if tree is None:
                tree = cKDTree(pts)
                # how far a point's cell may reach: a few of its nearest-neighbour distances
                dk, _ = tree.query(pts[:n], k=min(2 * d + 2, m))
                down = np.repeat(1.5 * dk[:, -1:] + 1.0 * amax, d, axis=1)
                up = down.copy()
                for k in np.nonzero(~periodic)[0]:
                    # a cell that reaches a fixed wall needs the mirror images across it
                    x = points[:, k]
                    m_lo, m_hi = x < x.min() + mirror_margin, x > x.max() - mirror_margin
                    down[m_lo, k] = np.maximum(down[m_lo, k], 2.0 * (x[m_lo] - lo[k]) + 2.0 * amax)
                    up[m_hi, k] = np.maximum(up[m_hi, k], 2.0 * (hi[k] - x[m_hi]) + 2.0 * amax)
            q = pts[own_idx]
            t_lo = (q - down[own_idx]).min(axis=0)
            t_hi = (q + up[own_idx]).max(axis=0)
            halo = 0.0
            inside = np.zeros(m, dtype=bool)
            while True:
                h_lo, h_hi = t_lo - halo, t_hi + halo
                cand = np.asarray(tree.query_ball_point(0.5 * (h_lo + h_hi), 0.5 * float(np.max(h_hi - h_lo)), p=np.inf),
                                  dtype=int)
                cand = cand[np.all((pts[cand] > h_lo) & (pts[cand] < h_hi), axis=1)]
                inside[:] = False
                inside[cand] = True
                sub = np.sort(cand)
                out = _cells(pts, rad, kind, orig, n, sub, own)
                c, pw = out[6], out[7]
                r = np.sqrt(np.maximum(pw, 0.0) + amax**2)
                near = _outside(c, r, h_lo, h_hi)
                everything = sub.size == m
                if everything or (out[5].size == 0 and not _cuts(tree, pts, rad, c[near], pw[near], amax,
                                                                   exclude=inside).size):
                    break
                # grow by the size of the tile itself (its reach box may be tall: a wall far away)
                halo = max(2.0 * halo, 0.25 * float(np.max(q.max(axis=0) - q.min(axis=0))) + 2.0 * amax)
        else:
            out = _cells(pts, rad, kind, orig, n, sub, own)
        owner, value, ii, jj, ww, open_own, c, pw = out
        np.add.at(measure, orig[owner], value)
        open_cell[orig[open_own]] = True
        parts.append((ii, jj, ww))
        verts.append((c, pw))
    ii = np.concatenate([x[0] for x in parts])
    jj_pt = np.concatenate([x[1] for x in parts])
    ww = np.concatenate([x[2] for x in parts])
    measure[open_cell] = np.nan
    vec = pts[jj_pt] - pts[ii]
    mirror = kind[jj_pt] == MIRROR_IMAGE
    diag = PowerDiagram(measure, orig[ii], orig[jj_pt], vec, ww, mirror, margin)
    # exactness: no left-out image may have a smaller power distance to a vertex of an original's
    # cell than the vertex's own generators (pow = |c - p|^2 - a^2, the same for all of them).
    # Left-out images lie outside the zone of the kept ones in at least one direction: only the
    # vertices whose reach leaves that zone are looked up.
    c = np.concatenate([x[0] for x in verts])
    pw = np.concatenate([x[1] for x in verts])
    missing = ~kept
    bad_kinds = set()  # kinds of left-out images that would cut a cell
    if missing.any() and c.shape[0]:
        z_lo, z_hi = np.empty(d), np.empty(d)
        for k in range(d):
            if periodic[k]:
                mk = min(margin, hi[k] - lo[k])
                z_lo[k], z_hi[k] = lo[k] - mk, hi[k] + mk
            else:
                z_lo[k] = 2.0 * lo[k] - points[:, k].min() - mirror_margin
                z_hi[k] = 2.0 * hi[k] - points[:, k].max() + mirror_margin
        r = np.sqrt(np.maximum(pw, 0.0) + amax**2)
        near = _outside(c, r, z_lo, z_hi)
        if near.any():
            # only the left-out images within reach of a looked-up vertex can cut
            b_lo = (c[near] - r[near, None]).min(axis=0)
            b_hi = (c[near] + r[near, None]).max(axis=0)
            idx = np.nonzero(missing)[0]
            idx = idx[np.all((all_pts[idx] >= b_lo) & (all_pts[idx] <= b_hi), axis=1)]
            if idx.size:
                mp = all_pts[idx]
                q = _cuts(cKDTree(mp), mp, all_rad[idx], c[near], pw[near], amax)
                bad_kinds = set(np.unique(all_kind[idx][q]).tolist())
    return diag, bad_kinds, open_cell


def power_diagram(points, radii, box_lo, box_hi, periodic, margin=None, max_rounds=3,
                  tile_points: int | None = None) -> PowerDiagram:
    """Laguerre tessellation of ``points`` (n, d), d = 2 or 3, in a box with periodic/fixed faces.

    ``margin`` is the initial image margin (default: 3 mean spacings + 6 max radii). After each
    construction the result is checked exactly: every vertex of an original's cell must have no
    left-out (first-order) image with a smaller power distance than its own generators, and no
    original cell may be open; otherwise the tessellation is rebuilt with the offending kind's
    margin (periodic or mirror) tripled, and in the last of ``max_rounds`` with every first-order
    image (margin = box size). A dilute region or an empty top of the box makes large cells and may
    need a larger margin; the check keeps the result independent of the initial margin.

    ``tile_points`` (2D): above this many points (originals and kept images) the originals are split
    into tiles of at most that many (median cuts), each triangulated with the kept points within
    a halo around it; the halo is doubled until no point outside it cuts an owned cell (the same
    exact check), so the cells are those of the single triangulation (None: one triangulation).
    """
    tile_points = int(TILE_POINTS if tile_points is None else tile_points) or None
    if tile_points is not None and tile_points < 16:
        raise ValueError(f"tile_points = {tile_points}: 0 (one triangulation) or at least 16")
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
        if d == 2:
            # a dense deposit under a dilute suspension: the dilute cells reach further than the mean
            # spacing says, and a rebuild (with every image) costs more than a wider margin
            dk, _ = cKDTree(points).query(points, k=min(2 * d + 1, n))
            margin = max(margin, 3.0 * float(dk[:, -1].max()) + 2.0 * amax)
    margin = min(float(margin), float(L.max()))
    mirror_margin = margin
    full = float(L.max())
    for k in range(max_rounds):
        diag, bad, open_cell = _diagram(points, radii, lo, hi, periodic, margin, mirror_margin, tile_points)
        if not bad and not open_cell.any():
            return diag
        if margin >= full and mirror_margin >= full:
            return diag
        # the default margin fails mostly where an empty part of the box (e.g. above the
        # suspension) makes cells that reach far: the offending kind's margin is tripled, and the
        # last round takes every first-order image (exact by construction)
        if k + 2 >= max_rounds:
            margin = mirror_margin = full
            continue
        if PERIODIC_IMAGE in bad or open_cell.any():
            margin = min(full, 3.0 * margin)
        if MIRROR_IMAGE in bad or not (PERIODIC_IMAGE in bad or open_cell.any()):
            mirror_margin = min(full, 3.0 * mirror_margin)
    return diag
