"""N_c(s) and dN_c/ds from the sorted MST lengths of a snapshot (`forcespace.clusters.mst`), and
their means over snapshots (docs/physics.md "Clusters").

N_c(s) = N - #(MST lengths <= s). numpy alone, apart from the tree (numba and Qhull), so that the
run's join of its segments' lengths and the claims read the curves without the tree's imports.
"""

from __future__ import annotations

import numpy as np


def cluster_counts(lengths, n, s) -> np.ndarray:
    """N_c(s) = n - #(MST lengths <= s): DBSCAN(min_samples=1, eps=s) cluster counts of n points.

    lengths (n - 1,) sorted, and s (G,) in one unit (a in real space, h* in force space); returns
    (G,) integers."""
    return int(n) - np.searchsorted(np.asarray(lengths), np.asarray(s, dtype=float), side="right")


def smoothed_derivative(lengths, s, width) -> np.ndarray:
    """dN_c/ds of N_c convolved with a Gaussian of standard deviation `width` (units of s).

    lengths (L,) and s (G,) in one unit (a or h*); returns (G,) in 1 / that unit. N_c drops by one
    at each MST length l, so the smoothed derivative is -sum_l G_width(s - l).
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

    lengths_per_snapshot: S arrays of sorted MST lengths, n_per_snapshot (S,) point counts, s (G,)
    and width in their unit (a or h*). Returns dict n_clusters, n_clusters_err (G,), dn_ds,
    dn_ds_err (G,) in 1 / that unit (errors NaN for one snapshot, all NaN for none).
    """
    k = len(lengths_per_snapshot)
    if k == 0:  # a run that stored no snapshot (e.g. jammed at once): nothing to average
        nan = np.full(np.shape(s), np.nan)
        return {"n_clusters": nan, "n_clusters_err": nan, "dn_ds": nan, "dn_ds_err": nan}
    return curve_means(*snapshot_curves(lengths_per_snapshot, n_per_snapshot, s, width))


def snapshot_curves(lengths_per_snapshot, n_per_snapshot, s, width):
    """Per-snapshot N_c(s) (S, G; int64) and smoothed dN_c/ds (S, G), in 1 / the unit of the
    lengths (a or h*), on the grid s (G,); the arguments as `mean_curves`'."""
    s = np.asarray(s, dtype=float)
    pairs = zip(lengths_per_snapshot, n_per_snapshot, strict=True)
    counts = np.array([cluster_counts(w, n, s) for w, n in pairs], np.int64).reshape(-1, s.size)
    deriv = np.array([smoothed_derivative(w, s, width) for w in lengths_per_snapshot]).reshape(-1, s.size)
    return counts, deriv


def curve_means(counts, deriv):
    """`mean_curves` from the per-snapshot curves on the grid: counts, deriv (S, G), the latter in
    1 / the unit of s (a or h*); returns its dict of (G,) means and standard errors."""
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
