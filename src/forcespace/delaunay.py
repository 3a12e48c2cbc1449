"""Periodic Delaunay triangulations in 2D oblique cells (Lees-Edwards boxes, tiling lattices).

A cell is a (2, 2) array whose rows are its edge vectors: the Lees-Edwards box is
`[[Lx, 0], [shift, Ly]]` (the image above is displaced by `shift` along the flow), a force tiling's
cell is its two lattice vectors. Points are replicated over the images of a Lagrange-reduced cell
and triangulated once; every periodic edge or triangle is kept once, with the integer image
offsets (in the reduced basis) of its vertices. Lengths in the units of the input.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, Delaunay, QhullError


class TriangulationError(ValueError):
    """The periodic triangulation is not a valid planar triangulation of the torus."""


def lees_edwards_cell(box, shift) -> np.ndarray:
    """Cell rows (Lx, 0) and (shift, Ly) of a Lees-Edwards box (a)."""
    lx, ly = float(box[0]), float(box[1])
    return np.array([[lx, 0.0], [float(shift), ly]])


def reduce_cell(cell) -> tuple[np.ndarray, np.ndarray]:
    """Lagrange-Gauss reduction: (reduced, U) with reduced = U @ cell, U unimodular.

    The reduced basis has the two shortest independent lattice vectors, so the 3 x 3 images of
    the reduced cell hold the nearest image of every point.
    `cell` (2, 2), its rows the lattice vectors in the points' length unit (a for particle centres, F0 or
    h* for height vertices); reduced (2, 2) in the same unit, U (2, 2) integer."""
    cell = np.asarray(cell, dtype=float)
    if cell.shape != (2, 2) or not np.all(np.isfinite(cell)):
        raise ValueError(f"cell must be a finite (2, 2) array, got {cell!r}")
    area = abs(np.linalg.det(cell))
    if not area > 1e-12 * max(np.sum(cell**2), 1e-300):
        raise ValueError(f"cell {cell.tolist()} is degenerate (area {area:g})")
    b = cell.copy()
    u = np.eye(2, dtype=np.int64)
    for _ in range(200):
        if b[0] @ b[0] > b[1] @ b[1]:
            b, u = b[::-1].copy(), u[::-1].copy()
        mu = int(np.round((b[0] @ b[1]) / (b[0] @ b[0])))
        if mu == 0:
            break
        b[1] -= mu * b[0]
        u[1] -= mu * u[0]
    if np.linalg.det(b) < 0:  # keep a right-handed basis
        b[1], u[1] = -b[1], -u[1]
    return b, u


def _inverse(cell):
    (a, b), (c, d) = cell
    det = a * d - b * c
    return np.array([[d, -b], [-c, a]]) / det


def fractional(vectors, cell) -> np.ndarray:
    """Coordinates of `vectors` in the basis of `cell` rows (elementwise, reproducible). `vectors` (..., 2)
    in the points' length unit (a for particle centres, F0 or h* for height vertices), `cell` (2, 2) in the
    same unit; returns (..., 2), dimensionless."""
    inv = _inverse(cell)
    v = np.asarray(vectors, dtype=float)
    return np.stack(
        [v[..., 0] * inv[0, 0] + v[..., 1] * inv[1, 0], v[..., 0] * inv[0, 1] + v[..., 1] * inv[1, 1]], -1
    )


def cartesian(frac, cell) -> np.ndarray:
    """Cartesian vectors (..., 2) of fractional coordinates `frac` (..., 2, dimensionless) in the basis of
    the rows of `cell` (2, 2) in the points' length unit (a for particle centres, F0 or h* for height
    vertices); the inverse of fractional()."""
    f = np.asarray(frac, dtype=float)
    return np.stack(
        [f[..., 0] * cell[0, 0] + f[..., 1] * cell[1, 0], f[..., 0] * cell[0, 1] + f[..., 1] * cell[1, 1]], -1
    )


def wrap(points, cell) -> np.ndarray:
    """Points moved into the cell spanned by the rows of `cell` (fractional coordinates in [0, 1)).
    `points` (..., 2) and `cell` (2, 2) in the points' length unit (a for particle centres, F0 or h* for
    height vertices); returns (..., 2) in the same unit."""
    frac = fractional(points, cell)
    frac = frac - np.floor(frac)
    frac[frac >= 1.0] = 0.0  # -1e-17 wraps to 1.0 in floating point
    return cartesian(frac, cell)


def periodic_distance(p, q, cell) -> np.ndarray:
    """Minimum-image distance between points p and q (broadcast), cell rows = lattice vectors.

    Elementwise arithmetic only, so that the same pair gives the same bits whatever the array
    shape: the cluster counts and the DBSCAN reference use this one function.
    `p`, `q` (..., 2) and `cell` (2, 2) in the points' length unit (a for particle centres, F0 or h* for
    height vertices); the distances (...) in the same unit."""
    red, _ = reduce_cell(cell)
    d = np.asarray(q, dtype=float) - np.asarray(p, dtype=float)
    frac = fractional(d, red)
    frac = frac - np.round(frac)
    best = None
    for m in (-1, 0, 1):
        for n in (-1, 0, 1):
            f0, f1 = frac[..., 0] + m, frac[..., 1] + n
            x = f0 * red[0, 0] + f1 * red[1, 0]
            y = f0 * red[0, 1] + f1 * red[1, 1]
            r = np.sqrt(x * x + y * y)
            best = r if best is None else np.minimum(best, r)
    return best


def _images(points, red, layers):
    n = len(points)
    rng = np.arange(-layers, layers + 1)
    offs = np.array([(m, k) for m in rng for k in rng], dtype=np.int64)
    # the central image first, so extended index e < n is the original point
    offs = offs[np.argsort(np.abs(offs).sum(1), kind="stable")]
    ext = (points[None, :, :] + cartesian(offs.astype(float), red)[:, None, :]).reshape(-1, 2)
    return ext, np.repeat(offs, n, axis=0), np.tile(np.arange(n), len(offs))


def _layers(n):
    return 1 if n >= 40 else 2 if n >= 6 else 3


@dataclass
class PeriodicTriangulation:
    """Triangles of a periodic triangulation, each listed once, counter-clockwise.

    `triangle[t]` are particle indices, `offset[t, v]` the image (in the basis `cell`) of vertex v,
    with the lowest-indexed vertex in the central image. `position` are the points wrapped into the
    cell (up to the jitter), so vertex v of triangle t sits at position[triangle[t, v]] + offset[t, v] @ cell.
    """

    triangle: np.ndarray  # (F, 3) int
    offset: np.ndarray  # (F, 3, 2) int, in the reduced basis `cell`
    cell: np.ndarray  # (2, 2) reduced cell
    unimodular: np.ndarray  # U with cell = U @ input cell
    position: np.ndarray  # (N, 2) wrapped into `cell`
    hidden: np.ndarray  # (N,) bool: vertices with no triangle (weighted case)


def periodic_weighted_delaunay(points, cell, weights=None, jitter=1e-7, margin=None) -> PeriodicTriangulation:
    """Weighted (radical, power) Delaunay triangulation of points in a periodic cell.

    weights: radii (power distance |x - p|^2 - r^2); None for the ordinary Delaunay.
    jitter: relative size (of the mean spacing) of a fixed pseudo-random displacement used only to
    choose the triangulation: cocircular sets (a square lattice) then get one consistent choice
    in every image; the returned positions are the exact ones.
    margin: width (lengths) of the images triangulated around the cell, default five spacings plus
    two radii; a triangle is kept only when its power circle, widened by the largest radius, lies
    inside the images (then no point outside can invalidate it), else (and for margin = inf) all
    3 x 3 images are used.
    Raises TriangulationError when the result is not a triangulation of the torus (checked: every
    edge in two triangles, F = 2 V).
    """
    points = np.asarray(points, dtype=float)
    n = len(points)
    if points.ndim != 2 or points.shape[1] != 2 or n < 1:
        raise ValueError(f"points must be (N >= 1, 2), got shape {points.shape}")
    red, u = reduce_cell(cell)
    pos = wrap(points, red)
    area = abs(np.linalg.det(red))
    spacing = np.sqrt(area / n)
    rng = np.random.default_rng(20170611)
    kick = jitter * spacing * rng.uniform(-1, 1, pos.shape)
    shaken = wrap(pos + kick, red)
    pos = shaken - kick  # the exact points in the images the shaken ones fell into (may sit 1e-7 outside)
    w = np.zeros(n) if weights is None else np.asarray(weights, dtype=float)
    if margin is None:
        margin = 5.0 * spacing + 2.0 * w.max(initial=0.0)
    if n >= 40 and np.isfinite(margin):
        try:
            return _triangulate(shaken, pos, red, u, w, weights is None, margin)
        except (_ReplicaTooSmall, TriangulationError):
            pass  # a wide triangle or a sparse region: all images
    return _triangulate(shaken, pos, red, u, w, weights is None, None)


class _ReplicaTooSmall(Exception):
    pass


def _triangulate(shaken, pos, red, u, w, plain, margin):
    n = len(shaken)
    if margin is None:
        ext, offs, idx = _images(shaken, red, _layers(n))
        width = None
    else:
        ext, idx, offs, width = _buffer_images(shaken, red, margin)
    centre = cartesian(np.array([0.5, 0.5]), red)
    rel = ext - centre
    try:
        if plain:
            simplices = Delaunay(rel).simplices
        else:
            lifted = np.column_stack([rel, np.sum(rel**2, axis=1) - w[idx] ** 2])
            hull = ConvexHull(lifted)
            simplices = hull.simplices[hull.equations[:, 2] < 0]
    except QhullError as err:
        raise TriangulationError(f"qhull failed on {n} points: {str(err).splitlines()[0]}") from err
    tri_p = idx[simplices]
    tri_o = offs[simplices]
    # counter-clockwise
    a, b, c = (ext[simplices[:, k]] for k in range(3))
    cross = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    flip = cross < 0
    simplices = np.where(flip[:, None], simplices[:, ::-1], simplices)
    tri_p[flip] = tri_p[flip][:, ::-1]
    tri_o[flip] = tri_o[flip][:, ::-1]
    # lowest vertex by (particle, offset) first, keep the copy where it is in the central image
    lim = int(np.abs(offs).max(initial=0))
    k = 2 * lim + 1
    key = (tri_p * k + (tri_o[..., 0] + lim)) * k + (tri_o[..., 1] + lim)
    first = np.argmin(key, axis=1)
    roll = (np.arange(3)[None, :] + first[:, None]) % 3
    tri_p = np.take_along_axis(tri_p, roll, 1)
    tri_o = np.take_along_axis(tri_o, roll[..., None], 1)
    keep = np.all(tri_o[:, 0] == 0, axis=1)
    tri_p, tri_o = tri_p[keep], tri_o[keep]
    if width is not None:
        _check_power_circles(
            rel[simplices[keep]], w[idx[simplices[keep]]], w.max(initial=0.0), centre, red, width
        )
    hidden = np.ones(n, dtype=bool)
    hidden[tri_p.ravel()] = False
    result = PeriodicTriangulation(tri_p, tri_o, red, u, pos, hidden)
    _check_torus(result)
    return result


def _check_power_circles(vertices, radii, r_max, centre, red, width):
    """Raise _ReplicaTooSmall unless every power circle, widened by r_max, lies inside the images.

    A point q can lie inside the power circle (c, R) of a triangle only if |q - c|^2 < R^2 + r_q^2.
    """
    x, y = vertices[..., 0], vertices[..., 1]
    z = x * x + y * y - radii**2
    mat = np.stack([2 * x, 2 * y, np.ones_like(x)], axis=-1)
    try:
        sol = np.linalg.solve(mat, z[..., None])[..., 0]
    except np.linalg.LinAlgError as err:
        raise _ReplicaTooSmall from err
    c = sol[:, :2]
    reach = np.sqrt(np.maximum(sol[:, 2] + np.sum(c * c, axis=1), 0.0) + r_max**2)
    frac = fractional(c + centre, red)
    area = abs(np.linalg.det(red))
    r_frac = reach[:, None] * np.array([np.hypot(*red[1]), np.hypot(*red[0])]) / area
    if not (
        np.all(np.isfinite(frac)) and np.all(frac - r_frac >= -width) and np.all(frac + r_frac <= 1 + width)
    ):
        raise _ReplicaTooSmall


def directed_edges(tri: PeriodicTriangulation):
    """Directed edges a -> b of every triangle: (start, end, end offset - start offset), (F, 3) each.
    Indices (dimensionless): start and end are particle indices, shift the image offset (F, 3, 2) in the
    reduced basis tri.cell."""
    start = tri.triangle
    end = np.roll(tri.triangle, -1, axis=1)
    shift = np.roll(tri.offset, -1, axis=1) - tri.offset
    return start, end, shift


def _check_torus(tri: PeriodicTriangulation) -> None:
    start, end, shift = directed_edges(tri)
    n_vertex = int(np.count_nonzero(~tri.hidden))
    keys = np.column_stack([start.ravel(), end.ravel(), shift.reshape(-1, 2)])
    uniq, counts = np.unique(keys, axis=0, return_counts=True)
    twins = np.column_stack([keys[:, 1], keys[:, 0], -keys[:, 2:]])
    have = set(map(tuple, uniq.tolist()))
    missing = sum(tuple(t) not in have for t in twins.tolist())
    if counts.max(initial=1) > 1 or missing or len(tri.triangle) != 2 * n_vertex:
        raise TriangulationError(
            f"periodic triangulation is inconsistent: {len(tri.triangle)} triangles for {n_vertex} "
            f"vertices (expected {2 * n_vertex}), {int((counts > 1).sum())} repeated and {missing} "
            "unmatched edges (degenerate or too few points for the cell)"
        )


def _buffer_images(points, red, margin):
    """Points (wrapped in `red`) and their images within `margin` of the cell, central first.

    Returns (positions, particle index, image offset, fractional margin per axis).
    """
    n = len(points)
    area = abs(np.linalg.det(red))
    frac = fractional(points, red)
    # fractional width of a margin along each axis: margin / (height of the cell across that axis)
    width = margin * np.array([np.hypot(*red[1]), np.hypot(*red[0])]) / area
    k0, k1 = (int(np.ceil(w)) for w in width)
    blocks, index, offsets = [points], [np.arange(n)], [np.zeros((n, 2), dtype=np.int64)]
    for m in range(-k0, k0 + 1):
        for q in range(-k1, k1 + 1):
            if m == 0 and q == 0:
                continue
            g = frac + np.array([m, q])
            sel = np.all((g >= -width) & (g <= 1 + width), axis=1)
            blocks.append(points[sel] + cartesian(np.array([m, q], dtype=float), red))
            index.append(np.flatnonzero(sel))
            offsets.append(np.tile(np.array([m, q], dtype=np.int64), (len(index[-1]), 1)))
    return np.concatenate(blocks), np.concatenate(index), np.concatenate(offsets), width


def delaunay_edges(points, cell, margin=None) -> tuple[np.ndarray, np.ndarray, float]:
    """Candidate edges (i, j), i != j, of the periodic Euclidean Delaunay graph (a superset).

    The points are triangulated with their images within `margin` of the cell (default four mean
    spacings). Exact duplicates are linked to one copy and triangulated once; points qhull still
    treats as coincident are linked to their nearest vertex and to its neighbours. Returns
    (i, j, margin): every edge of the torus' Euclidean minimum spanning tree (minimum-image
    metric) no longer than `margin` is among the pairs. Why: such an edge (p, q') of the infinite
    periodic set is a relative-neighbourhood, hence Delaunay, edge; q' lies among the images when
    |p q'| <= margin; and a Delaunay edge of a set stays one of any subset holding both ends.
    `points` (N, 2), `cell` (2, 2) and `margin` in the points' length unit (a for particle centres, F0 or
    h* for height vertices); i and j (E,) particle indices."""
    points = np.asarray(points, dtype=float)
    n = len(points)
    red, _ = reduce_cell(cell)
    pos = wrap(points, red)
    uniq, inverse = np.unique(pos, axis=0, return_inverse=True)
    inverse = inverse.ravel()
    rep = np.full(len(uniq), -1)
    rep[inverse[::-1]] = np.arange(n)[::-1]  # first original index of each distinct point
    dup = np.flatnonzero(rep[inverse] != np.arange(n))
    pairs = [np.column_stack([rep[inverse[dup]], dup])]
    m = len(uniq)
    if margin is None:
        margin = 4.0 * np.sqrt(abs(np.linalg.det(red)) / max(m, 1))
    if m >= 2:
        ext, idx, _, _ = _buffer_images(uniq, red, margin)
        tri = Delaunay(ext - cartesian(np.array([0.5, 0.5]), red))
        s = tri.simplices
        e = np.concatenate([s[:, [0, 1]], s[:, [1, 2]], s[:, [2, 0]]])
        e = e[(e < m).any(axis=1)]  # at least one end in the central image
        pairs.append(rep[idx[e]])
        if len(tri.coplanar):
            ip, iv = tri.coplanar[:, 0], tri.coplanar[:, 2]
            pairs.append(rep[np.column_stack([idx[ip], idx[iv]])])
            indptr, nbr = tri.vertex_neighbor_vertices
            for p, v in zip(ip, iv, strict=True):
                near = nbr[indptr[v] : indptr[v + 1]]
                pairs.append(rep[np.column_stack([np.full(len(near), idx[p]), idx[near]])])
    pairs = np.concatenate(pairs).astype(np.int64)
    lo, hi = np.minimum(pairs[:, 0], pairs[:, 1]), np.maximum(pairs[:, 0], pairs[:, 1])
    code = np.unique((lo * n + hi)[lo != hi])
    return code // n, code % n, float(margin)
