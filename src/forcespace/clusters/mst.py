"""Cluster counts N_c(s) for every probing radius s at once (docs/physics.md "Clusters", paper Sec. IV).

DBSCAN with min_samples = 1 and no noise is single-linkage clustering at distance s, so
N_c(s) = N - #(edges <= s of one minimum spanning tree). In a periodic, possibly oblique, cell
the tree is built by Kruskal over the periodic Delaunay edges with minimum-image lengths
(`forcespace.delaunay.delaunay_edges` says why that candidate set is enough). Real space: the
particle centres in the Lees-Edwards box (s in a); force space: the height vertices in the
tiling's lattice cell (s* in h*). Cost O(N log N) per snapshot for the whole curve.
"""

from __future__ import annotations

import numba
import numpy as np

from forcespace.delaunay import delaunay_edges, periodic_distance


@numba.njit(cache=True)
def _find(parent, a):
    root = a
    while parent[root] != root:
        root = parent[root]
    while parent[a] != root:  # path compression
        parent[a], a = root, parent[a]
    return root


@numba.njit(cache=True)
def _kruskal(n, i, j, order):
    parent = np.arange(n)
    rank = np.zeros(n, dtype=np.int64)
    tree = np.empty(max(n - 1, 0), dtype=np.int64)
    k = 0
    for e in order:
        a, b = _find(parent, i[e]), _find(parent, j[e])
        if a == b:
            continue
        if rank[a] < rank[b]:
            a, b = b, a
        parent[b] = a
        if rank[a] == rank[b]:
            rank[a] += 1
        tree[k] = e
        k += 1
        if k == n - 1:
            break
    return tree[:k]


def minimum_spanning_tree(n, i, j, weight):
    """Kruskal: indices of the tree edges (a forest when the graph is not connected)."""
    order = np.argsort(weight, kind="stable")
    return _kruskal(int(n), np.asarray(i, np.int64), np.asarray(j, np.int64), order)


def _brute_edges(points):
    n = len(points)
    i, j = np.triu_indices(n, 1)
    return i, j


def mst_lengths(points, cell) -> np.ndarray:
    """Sorted minimum-image lengths of the periodic Euclidean MST of `points` (N - 1 values).

    cell: (2, 2) rows = lattice vectors (the Lees-Edwards box `[[Lx, 0], [shift, Ly]]`, or a
    tiling lattice). Lengths use `periodic_distance`, the same bits a DBSCAN reference sees.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    n = len(points)
    if n <= 1:
        return np.zeros(0)
    margin = None
    for _ in range(8):
        if n <= 64:  # all pairs are cheaper than images, and exact whatever the cell
            i, j = _brute_edges(points)
            margin = np.inf
        else:
            i, j, margin = delaunay_edges(points, cell, margin)
        w = periodic_distance(points[i], points[j], cell)
        tree = minimum_spanning_tree(n, i, j, w)
        lengths = np.sort(w[tree])
        if len(tree) == n - 1 and (len(lengths) == 0 or lengths[-1] <= margin):
            return lengths
        # a tree edge longer than the images reach (sparse points, a wide gap): wider margin
        margin = 2.0 * max(margin, lengths[-1] if len(lengths) else 0.0)
    i, j = _brute_edges(points)
    w = periodic_distance(points[i], points[j], cell)
    return np.sort(w[minimum_spanning_tree(n, i, j, w)])


def cluster_counts(lengths, n, s) -> np.ndarray:
    """N_c(s) = n - #(MST lengths <= s): DBSCAN(min_samples=1, eps=s) cluster counts."""
    return int(n) - np.searchsorted(np.asarray(lengths), np.asarray(s, dtype=float), side="right")


def smoothed_derivative(lengths, s, width) -> np.ndarray:
    """dN_c/ds of N_c convolved with a Gaussian of standard deviation `width` (units of s).

    N_c drops by one at each MST length l, so the smoothed derivative is -sum_l G_width(s - l).
    """
    lengths = np.asarray(lengths, dtype=float)
    s = np.asarray(s, dtype=float)
    if not width > 0:
        raise ValueError(f"smoothing width must be > 0, got {width!r}")
    out = np.zeros(s.shape)
    norm = 1.0 / (np.sqrt(2 * np.pi) * width)
    for chunk in np.array_split(lengths, max(1, len(lengths) // 4096)):
        z = (s[:, None] - chunk[None, :]) / width
        out -= norm * np.exp(-0.5 * z * z).sum(axis=1)
    return out


def mean_curves(lengths_per_snapshot, n_per_snapshot, s, width):
    """Means over snapshots and standard errors of N_c(s) and its smoothed derivative.

    Returns dict n_clusters, n_clusters_err, dn_ds, dn_ds_err (errors NaN for one snapshot, all NaN
    for none).
    """
    k = len(lengths_per_snapshot)
    if k == 0:  # a run that stored no snapshot (e.g. jammed at once): nothing to average
        nan = np.full(np.shape(s), np.nan)
        return {"n_clusters": nan, "n_clusters_err": nan, "dn_ds": nan, "dn_ds_err": nan}
    pairs = zip(lengths_per_snapshot, n_per_snapshot, strict=True)
    counts = np.array([cluster_counts(w, n, s) for w, n in pairs])
    deriv = np.array([smoothed_derivative(w, s, width) for w in lengths_per_snapshot])
    return curve_means(counts, deriv)


def curve_means(counts, deriv):
    """`mean_curves` from the per-snapshot curves on the grid: counts, deriv (S, G)."""
    k = len(counts)
    if k == 0:
        nan = np.full(np.shape(counts)[1:], np.nan)
        return {"n_clusters": nan, "n_clusters_err": nan, "dn_ds": nan, "dn_ds_err": nan}

    def sem(x):
        return x.std(axis=0, ddof=1) / np.sqrt(k) if k > 1 else np.full(x.shape[1:], np.nan)

    return {
        "n_clusters": counts.mean(axis=0),
        "n_clusters_err": sem(counts.astype(float)),
        "dn_ds": deriv.mean(axis=0),
        "dn_ds_err": sem(deriv),
    }
