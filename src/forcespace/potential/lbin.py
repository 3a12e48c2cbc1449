"""The l_bin rule: coarse-grain at the s* where the plateau of force-space N_c(s*) starts.

Paper Sec. V: l_bin should preserve the structure the DBSCAN analysis shows (the plateau of
N_c(s*), the meta-clusters) while removing the small-scale clustering below it (the drag-force
clusters, the fast initial decay of N_c). The plateau is the valley of the decay rate
r = -d ln N_c/ds* between that fast decay and the hump (`claims.curves.rate_valley`); it starts
where r, falling from the peak of the fast decay, has come down half-way to the valley's bottom.
Coarse-graining at that s* merges each small cluster into one point and keeps the meta-clusters.
"""

from __future__ import annotations

import math

import numpy as np

from forcespace.claims.curves import TAIL_CLUSTERS, count_curves, rate_valley
from forcespace.rheology.pdf import block_bootstrap


def plateau_start(s, counts, deriv, s_min: float = 0.05, s_max: float = 2.5) -> dict:
    """Where the plateau of the mean N_c(s*) starts, from per-snapshot curves.

    s (G,) the s* grid (h*); counts, deriv (S, G): per-snapshot N_c(s*) and smoothed dN_c/ds*
    (`claims.claim_clusters.snapshot_curves`). On s_min <= s* <= s_max while <N_c> > 2 (one merge
    from a single cluster), r = -<dN_c/ds*>/<N_c>; its deepest valley (`rate_valley`) at s_dip, the
    peak of r left of it r_peak. Returns {"s_start": the first s* after that peak with
    r <= (r_peak + r(s_dip)) / 2 (h*, linear interpolation), "s_dip", "depth": the valley's relative
    depth}; s_start NaN when r has no valley (no plateau).
    """
    s, counts, deriv = np.asarray(s, float), np.asarray(counts, float), np.asarray(deriv, float)
    mean = counts.mean(axis=0)
    sel = (s >= s_min) & (s <= s_max) & (mean > TAIL_CLUSTERS)
    out = {"s_start": math.nan, "s_dip": math.nan, "depth": math.nan}
    if sel.sum() < 3:
        return out
    s_w, r = s[sel], -deriv[:, sel].mean(axis=0) / mean[sel]
    valley = rate_valley(s_w, r)
    out.update(s_dip=valley["s_dip"], depth=valley["depth"])
    if not valley["depth"] > 0:
        return out
    j = int(np.searchsorted(s_w, valley["s_dip"]))
    i = int(np.argmax(r[: j + 1]))  # the peak of the fast decay
    half = 0.5 * (r[i] + r[j])
    k = i + int(np.argmax(r[i : j + 1] <= half))  # first grid point at or below half-way
    if k > i and r[k - 1] != r[k]:
        out["s_start"] = float(s_w[k - 1] + (s_w[k] - s_w[k - 1]) * (r[k - 1] - half) / (r[k - 1] - r[k]))
    else:
        out["s_start"] = float(s_w[k])
    return out


def plateau_start_with_error(s, counts, deriv, s_min=0.05, s_max=2.5, block=2, n_boot=200, seed=1) -> dict:
    """`plateau_start` of the mean curve with its block-bootstrap error over snapshots (`s_start_err`,
    the standard deviation over the replicates that have a valley; NaN with fewer than two)."""
    out = plateau_start(s, counts, deriv, s_min, s_max)
    out["s_start_err"] = math.nan
    n = np.asarray(counts).shape[0]
    if n < 2 or not math.isfinite(out["s_start"]):
        return out
    rng = np.random.default_rng(seed)
    reps = [
        plateau_start(s, counts[i], deriv[i], s_min, s_max)["s_start"]
        for i in block_bootstrap(n, block, n_boot, rng)
    ]
    reps = np.array([r for r in reps if math.isfinite(r)])
    if reps.size >= 2:
        out["s_start_err"] = float(np.std(reps, ddof=1))
    return out


def l_bin_rule(starts, depths, min_depth: float) -> tuple[float, int]:
    """The run's l_bin (h*): the median of the plateau starts (h*) over the state points whose plateau
    is present (relative depth of the rate's valley >= min_depth, claim (d)'s test); NaN without one.
    starts, depths: (n_states,). Returns (l_bin, states used). One l_bin for all states, as the paper
    uses, so their potentials compare at one coarse-graining."""
    starts, depths = np.asarray(starts, float), np.asarray(depths, float)
    use = np.isfinite(starts) & (depths >= min_depth)
    return (float(np.median(starts[use])) if use.any() else math.nan), int(use.sum())


def force_curves(ds):
    """(s* grid (G,), per-snapshot N_c(s*) (S, G), dN_c/ds* (S, G)) of a clusters.nc, from its ragged
    `mst_length_force` smoothed at its `smoothing_force` (as claim (d) reads them); None when the
    file predates the per-snapshot lengths."""
    if "mst_length_force" not in ds or "force_edge_count" not in ds:
        return None
    s = ds["s_force"].values.astype(float)
    offsets = np.concatenate([[0], np.cumsum(ds["force_edge_count"].values.astype(np.int64))])
    flat = ds["mst_length_force"].values.astype(float)
    lengths = [flat[offsets[k] : offsets[k + 1]] for k in range(len(offsets) - 1)]
    n = ds["n_points_force"].values.astype(int)
    counts, deriv = count_curves(lengths, n, s, float(ds.attrs["smoothing_force"]))
    return s, counts, deriv
