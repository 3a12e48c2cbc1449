"""Cluster counts N_c(s) for every probing radius s at once (docs/physics.md "Clusters", paper Sec. IV).

DBSCAN with min_samples = 1 and no noise is single-linkage clustering at distance s, so
N_c(s) = N - #(edges <= s of one minimum spanning tree). In a periodic, possibly oblique, cell
the tree is built by Kruskal over the periodic Delaunay edges with minimum-image lengths
(`forcespace.delaunay.delaunay_edges` says why that candidate set is enough). Real space: the
particle centres in the Lees-Edwards box (s in a); force space: the height vertices in the
tiling's lattice cell (s* in h*). Cost O(N log N) per snapshot for the whole curve. The curves
from the lengths are `forcespace.clusters.counts`.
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
    """Kruskal: indices (K,) into the edges i, j, weight (E,) of the tree of n nodes (a forest
    when the graph is not connected); the weights in any one unit (a length in a or h*)."""
    order = np.argsort(weight, kind="stable")
    return _kruskal(int(n), np.asarray(i, np.int64), np.asarray(j, np.int64), order)


def _brute_edges(points):
    n = len(points)
    i, j = np.triu_indices(n, 1)
    return i, j


def mst_lengths(points, cell) -> np.ndarray:
    """Sorted minimum-image lengths (N - 1,) of the periodic Euclidean MST of `points` (N, 2), in
    their unit (a for positions, h* for heights).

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
