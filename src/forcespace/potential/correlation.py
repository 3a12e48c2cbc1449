"""Pair correlation g(r) of points in a periodic, possibly oblique, 2D cell.

The cell is spanned by the rows of `lattice` (shape (2, 2)); points are periodic modulo any
integer combination of them. Pairs are counted over all periodic images (i != j; a point and its
own images are not a pair), so for N independent uniform points the expected number of unordered
pairs at separation in [r1, r2) is exactly N (N - 1) / (2 A) * pi (r2^2 - r1^2) at every r, and
g = counts / that. Below half the cell's shortest width (`min_width(lattice) / 2`) at most one
image of each pair is in range, so the counts equal minimum-image counts (what freud's RDF does).

Speed: a cell list in fractional coordinates (cells at least r_max wide across), compiled with
numba; cost O(N * neighbours). Units: whatever the points are in (h* for height vertices).
"""

from __future__ import annotations

import numba
import numpy as np


def cell_area(lattice) -> float:
    """Area of the periodic cell spanned by the rows of `lattice` (2, 2), in the square of its length unit
    (h*^2 for tilings)."""
    lattice = np.asarray(lattice, dtype=float)
    return float(abs(np.linalg.det(lattice)))


def cell_widths(lattice) -> np.ndarray:
    """Distances between opposite sides: widths[k] = area / |lattice[1 - k]| (along fractional k).

    lattice (2, 2) in one length unit (h* for tilings); returns (2,) in that unit.
    """
    lattice = np.asarray(lattice, dtype=float)
    area = cell_area(lattice)
    if not area > 0:
        raise ValueError(f"degenerate periodic cell: lattice {lattice.tolist()} has zero area")
    return np.array([area / np.linalg.norm(lattice[1]), area / np.linalg.norm(lattice[0])])


def min_width(lattice) -> float:
    """The shortest width: every non-zero lattice vector is at least this long.

    lattice (2, 2) in one length unit (h* for tilings); returns a float in that unit.
    """
    return float(cell_widths(lattice).min())


def fractional(points, lattice) -> np.ndarray:
    """Fractional coordinates in [0, 1) of `points` (shape (n, 2)) in the cell `lattice`.

    points (n, 2) and lattice (2, 2) in one length unit (h* for tilings); returns (n, 2), dimensionless.
    """
    lattice = np.asarray(lattice, dtype=float)
    frac = np.asarray(points, dtype=float) @ np.linalg.inv(lattice)
    frac -= np.floor(frac)
    frac[frac >= 1.0] = 0.0  # -tiny mod 1 rounds to 1.0
    return frac


def cell_grid(lattice, r: float):
    """Cells per fractional axis (each at least r wide across) and the stencil half-width.

    lattice (2, 2) and r in one length unit (h* for tilings); returns two (2,) int arrays (counts,
    dimensionless).
    """
    widths = cell_widths(lattice)
    n = np.maximum(1, np.floor(widths / r)).astype(np.int64)
    reach = np.ceil(r * n / widths - 1e-12).astype(np.int64)
    return n, np.maximum(reach, 1)


@numba.njit(cache=True)
def _sort_into_cells(frac, n0, n1):
    npts = frac.shape[0]
    cell = np.empty(npts, np.int64)
    for i in range(npts):
        c0 = min(int(frac[i, 0] * n0), n0 - 1)
        c1 = min(int(frac[i, 1] * n1), n1 - 1)
        cell[i] = c0 * n1 + c1
    order = np.argsort(cell, kind="mergesort")
    start = np.zeros(n0 * n1 + 1, np.int64)
    for i in range(npts):
        start[cell[i] + 1] += 1
    for c in range(n0 * n1):
        start[c + 1] += start[c]
    return order, start


@numba.njit(cache=True)
def _pair_histogram(xy, frac, lattice, r_max, n_bins, n0, n1, reach0, reach1):
    order, start = _sort_into_cells(frac, n0, n1)
    npts = xy.shape[0]
    # positions in cell order, so each cell's points are contiguous
    px = np.empty(npts)
    py = np.empty(npts)
    for k in range(npts):
        px[k] = xy[order[k], 0]
        py[k] = xy[order[k], 1]
    counts = np.zeros(n_bins, np.int64)
    r2max = r_max * r_max
    scale = n_bins / r_max
    for c0 in range(n0):
        for c1 in range(n1):
            a, b = start[c0 * n1 + c1], start[c0 * n1 + c1 + 1]
            for o0 in range(-reach0, reach0 + 1):
                u0 = c0 + o0
                s0 = u0 // n0
                w0 = u0 - s0 * n0
                for o1 in range(-reach1, reach1 + 1):
                    u1 = c1 + o1
                    s1 = u1 // n1
                    w1 = u1 - s1 * n1
                    sx = s0 * lattice[0, 0] + s1 * lattice[1, 0]
                    sy = s0 * lattice[0, 1] + s1 * lattice[1, 1]
                    cb = w0 * n1 + w1
                    lo, hi = start[cb], start[cb + 1]
                    for k in range(a, b):
                        xk = px[k] - sx
                        yk = py[k] - sy
                        # unordered pairs: each (i, j, image) once, from the lower index
                        for m in range(max(lo, k + 1), hi):
                            dx = px[m] - xk
                            dy = py[m] - yk
                            d2 = dx * dx + dy * dy
                            if d2 < r2max:
                                bin_ = int(np.sqrt(d2) * scale)
                                if bin_ < n_bins:
                                    counts[bin_] += 1
    return counts


def pair_histogram(points, lattice, r_max: float, n_bins: int) -> np.ndarray:
    """Unordered pairs (over all images, i != j) per bin of width r_max / n_bins on [0, r_max).

    points: (n, 2) in any periodic copy; lattice: (2, 2) rows are the cell vectors (same units).
    """
    lattice = np.ascontiguousarray(lattice, dtype=float)
    if not r_max > 0 or n_bins < 1:
        raise ValueError(f"need r_max > 0 and n_bins >= 1, got r_max={r_max}, n_bins={n_bins}")
    n, reach = cell_grid(lattice, r_max)  # checks the cell first
    frac = fractional(points, lattice)
    # each cell pair must be visited once per image: with few cells the stencil wraps onto itself,
    # which is right (different images) as long as the unwrapped offsets are distinct, as here
    xy = np.ascontiguousarray(frac @ lattice)
    return _pair_histogram(
        xy, frac, lattice, float(r_max), int(n_bins), int(n[0]), int(n[1]), int(reach[0]), int(reach[1])
    )


def pair_histogram_bruteforce(points, lattice, r_max: float, n_bins: int) -> np.ndarray:
    """Reference O(n^2 * images) count, the definition of `pair_histogram` spelled out.

    points (n, 2), lattice (2, 2) and r_max in one length unit (h* for tilings); returns (n_bins,) int counts.
    """
    lattice = np.asarray(lattice, dtype=float)
    xy = fractional(points, lattice) @ lattice
    m = np.ceil(r_max / cell_widths(lattice)).astype(int) + 1
    shifts = np.array(
        [i * lattice[0] + j * lattice[1] for i in range(-m[0], m[0] + 1) for j in range(-m[1], m[1] + 1)]
    )
    counts = np.zeros(n_bins, np.int64)
    for i in range(len(xy) - 1):
        d = xy[i + 1 :, None, :] - xy[i] + shifts[None, :, :]
        r = np.sqrt((d**2).sum(-1)).ravel()
        r = r[r < r_max]
        counts += np.bincount(np.minimum((r * n_bins / r_max).astype(int), n_bins - 1), minlength=n_bins)
    return counts


def ideal_pairs(n_points: int, area: float, edges) -> np.ndarray:
    """Expected unordered pairs per bin for n uniform points: n (n - 1) / (2 A) * pi (r2^2 - r1^2).

    area in the square of the length unit of edges (n_bins + 1,) (h* for tilings); returns (n_bins,) expected
    counts, dimensionless.
    """
    edges = np.asarray(edges, dtype=float)
    return n_points * (n_points - 1) / (2.0 * area) * np.pi * np.diff(edges**2)


def pooled_g(counts, ideal, n_bootstrap: int = 200, seed: int = 0, replicates: bool = False):
    """g averaged over snapshots (sum of counts / sum of ideal counts) with a bootstrap error.

    counts, ideal: (n_snapshots, n_bins). The error is the standard deviation of g over
    `n_bootstrap` resamplings of the snapshots with replacement; with a single snapshot there is
    nothing to resample and the error is the Poisson counting error sqrt(count) / ideal.
    Returns (g, g_err, method), and the (n_bootstrap, n_bins) replicates when `replicates` (None
    without a bootstrap). The resampled snapshots depend only on (seed, n_snapshots, n_bootstrap),
    so two sets of the same snapshots with one seed are resampled together (paired errors).

    g and g_err (n_bins,) are dimensionless.
    """
    counts = np.asarray(counts, dtype=float)
    ideal = np.asarray(ideal, dtype=float)
    total = ideal.sum(axis=0)
    g = np.divide(counts.sum(axis=0), total, out=np.zeros(total.shape), where=total > 0)
    n_snap = counts.shape[0]
    if n_snap < 2 or n_bootstrap < 2:
        err = np.divide(np.sqrt(counts.sum(axis=0)), total, out=np.zeros(total.shape), where=total > 0)
        return (g, err, "poisson", None) if replicates else (g, err, "poisson")
    rng = np.random.default_rng(seed)
    pick = rng.integers(0, n_snap, size=(n_bootstrap, n_snap))
    num = counts[pick].sum(axis=1)
    den = ideal[pick].sum(axis=1)
    boot = np.divide(num, den, out=np.zeros(num.shape), where=den > 0)
    if replicates:
        return g, boot.std(axis=0, ddof=1), "bootstrap", boot
    return g, boot.std(axis=0, ddof=1), "bootstrap"


def g_of_snapshots(points_list, lattices, r_max: float, n_bins: int, n_bootstrap: int = 200, seed: int = 0):
    """Radially averaged g(r) over snapshots: dict with edges, r (bin centres), g, g_err, counts,
    ideal, error_method and the bootstrap replicates of g (`pooled_g`).

    points_list holds S arrays (n_k, 2), lattices (S, 2, 2), r_max: one length unit (h* for heights). edges
    (n_bins + 1,) and r (n_bins,) in that unit; g, g_err (n_bins,) dimensionless; counts and
    ideal (S, n_bins); replicates (n_bootstrap, n_bins) or None.
    """
    return g_of_realizations([[p] for p in points_list], lattices, r_max, n_bins, n_bootstrap, seed)


def g_of_realizations(
    sets_per_snapshot, lattices, r_max: float, n_bins: int, n_bootstrap: int = 200, seed: int = 0
):
    """`g_of_snapshots` of several point sets per snapshot (realizations of a null model in the cell
    lattices[k]): the pairs and ideal pairs of a snapshot's sets are summed, so the bootstrap
    resamples snapshots, as for the data (paired with them when the seed is the same).

    sets_per_snapshot: S lists of (n, 2) point sets; lattices (S, 2, 2) and r_max in their length unit (h*);
    returns the dict of `g_of_snapshots` (g (n_bins,) dimensionless).
    """
    counts = count_pairs(sets_per_snapshot, lattices, r_max, n_bins)
    sizes = [[len(p) for p in sets] for sets in sets_per_snapshot]
    return g_of_counts(counts, sizes, lattices, r_max, n_bins, n_bootstrap, seed)


def count_pairs(sets_per_snapshot, lattices, r_max: float, n_bins: int) -> np.ndarray:
    """(S, n_bins) pairs per bin of each snapshot, summed over its point sets (`pair_histogram`).

    Points (n, 2), lattices (S, 2, 2) and r_max in one length unit (h* for heights); counts are dimensionless.
    """
    return np.array(
        [sum((pair_histogram(p, lat, r_max, n_bins) for p in sets), np.zeros(n_bins, np.int64))
         for sets, lat in zip(sets_per_snapshot, lattices, strict=True)], np.int64,
    ).reshape(-1, n_bins)  # fmt: skip


def g_of_counts(counts, sizes, lattices, r_max: float, n_bins: int, n_bootstrap: int = 200, seed: int = 0):
    """`g_of_realizations` from each snapshot's pair counts (`pair_histogram` summed over its sets,
    (S, n_bins)) and the sizes of its sets: the ideal pairs follow from the sizes and the cells, so
    a snapshot's counts are all a run keeps of it (a segment's snapshots are counted once).

    sizes: S lists of set sizes; lattices (S, 2, 2) and r_max in h* (the points' unit); returns the dict of
    `g_of_snapshots` (g (n_bins,) dimensionless).
    """
    edges = np.linspace(0.0, r_max, n_bins + 1)
    ideal = np.zeros((len(sizes), n_bins))
    for k, (sets, lat) in enumerate(zip(sizes, lattices, strict=True)):
        for n in sets:
            ideal[k] += ideal_pairs(int(n), cell_area(lat), edges)
    counts = np.asarray(counts, dtype=float).reshape(-1, n_bins)
    g, g_err, method, boot = pooled_g(counts, ideal, n_bootstrap, seed, replicates=True)
    return {
        "replicates": boot,
        "edges": edges,
        "r": 0.5 * (edges[1:] + edges[:-1]),
        "g": g,
        "g_err": g_err,
        "counts": counts.astype(np.int64),
        "ideal": ideal,
        "error_method": method,
    }
