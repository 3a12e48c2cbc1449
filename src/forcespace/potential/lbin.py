"""The l_bin rule: coarse-grain at the bottom of the plateau of force-space N_c(s*).

Paper Sec. V: l_bin replaces "the tightly packed clusters of points with effective points
representing these small clusters", preserving the structure the DBSCAN analysis shows (the plateau
of N_c(s*), the meta-clusters) while removing the small-scale clustering below it (the drag-force
clusters, the fast initial decay of N_c). The plateau is the valley of the decay rate
r = -d ln N_c/ds* between that fast decay and the hump where the meta-clusters merge
(`claims.curves.rate_valley`). Its admissible range runs from s_start, where r falling from the
peak of the fast decay is half-way down to the valley's bottom, to s_end, where r rising to the
hump is half-way up. The rule takes the bottom, s_dip, where N_c barely changes with s*: the most
scale-free point between the two scales. Single linkage at s_start joins the points of a small
cluster into a chain whose diameter exceeds s_start, so random sequential addition at
l_bin = s_start still keeps several points in a part of them (on the default run 15-34 % of the
small clusters keep two or more, 1.2-1.7 points each); at s_dip they are down to about one
effective point each (0-13 % keep two, 0.6-1.1 points each) while each meta-cluster, which merges
only near the hump, still keeps one to two.
"""

from __future__ import annotations

import math

import numpy as np

from forcespace.claims.curves import TAIL_CLUSTERS, rate_valley
from forcespace.rheology.pdf import block_bootstrap
from forcespace.schema import default


def _crossing(s, r, i, j, level) -> float:
    """The first s* from grid point i towards j (either direction) where r crosses `level`
    (linear interpolation between the grid points)."""
    step = 1 if j >= i else -1
    idx = np.arange(i, j + step, step)
    if r[i] >= level:
        hit = r[idx] <= level
    else:
        hit = r[idx] >= level
    k = int(idx[int(np.argmax(hit))])
    prev = k - step
    if k == i or r[prev] == r[k]:
        return float(s[k])
    return float(s[prev] + (s[k] - s[prev]) * (r[prev] - level) / (r[prev] - r[k]))


def plateau_start(
    s, counts, deriv, s_min: float = default("claims.hump_s_min"), s_max: float = default("claims.hump_s_max")
) -> dict:
    """The plateau of the mean N_c(s*), from per-snapshot curves.

    s (G,) the s* grid (h*); counts, deriv (S, G): per-snapshot N_c(s*) and smoothed dN_c/ds*
    (`claims.claim_clusters.snapshot_curves`). On s_min <= s* <= s_max while <N_c> > 2 (one merge
    from a single cluster), r = -<dN_c/ds*>/<N_c>; its deepest valley (`rate_valley`) at s_dip, the
    peak of r left of it r_peak, the hump right of it r_hump. Returns {"s_start": the first s* after
    the peak with r <= (r_peak + r(s_dip)) / 2, "s_dip", "s_end": the first s* after s_dip with
    r >= (r(s_dip) + r_hump) / 2 (h*, linear interpolation), "depth": the valley's relative depth};
    s_start, s_end NaN when r has no valley (no plateau).
    """
    s, counts, deriv = np.asarray(s, float), np.asarray(counts, float), np.asarray(deriv, float)
    mean = counts.mean(axis=0)
    sel = (s >= s_min) & (s <= s_max) & (mean > TAIL_CLUSTERS)
    out = {"s_start": math.nan, "s_dip": math.nan, "s_end": math.nan, "depth": math.nan}
    if sel.sum() < 3:
        return out
    s_w, r = s[sel], -deriv[:, sel].mean(axis=0) / mean[sel]
    valley = rate_valley(s_w, r)
    out.update(s_dip=valley["s_dip"], depth=valley["depth"])
    if not valley["depth"] > 0:
        return out
    j = int(np.searchsorted(s_w, valley["s_dip"]))
    i = int(np.argmax(r[: j + 1]))  # the peak of the fast decay
    h = j + int(np.argmax(r[j:]))  # the hump
    out["s_start"] = _crossing(s_w, r, i, j, 0.5 * (r[i] + r[j]))
    out["s_end"] = _crossing(s_w, r, j, h, 0.5 * (r[j] + r[h]))
    return out


PLATEAU_POINTS = ("s_start", "s_dip", "s_end")


def plateau_start_with_error(
    s,
    counts,
    deriv,
    s_min: float = default("claims.hump_s_min"),
    s_max: float = default("claims.hump_s_max"),
    block: int = default("claims.bootstrap_block"),
    n_boot: int = default("claims.bootstrap_samples"),
    seed: int = default("claims.bootstrap_seed"),
) -> dict:
    """`plateau_start` of the mean curve with block-bootstrap errors over snapshots: `s_start_err`,
    `s_dip_err`, `s_end_err`, the standard deviations over the replicates that have a valley (NaN
    with fewer than two), and `s_dip_boot` (n_boot,), each replicate's s_dip (NaN without a valley)
    for the error of the run's rule (`l_bin_rule`). The window and the bootstrap default to the
    claims' (claims.hump_s_min, hump_s_max, bootstrap_block, bootstrap_samples, bootstrap_seed).

    s (G,) in h*, counts and deriv (S, G) (dimensionless and 1/h*); the errors are in h*.
    """
    s, counts, deriv = np.asarray(s, float), np.asarray(counts, float), np.asarray(deriv, float)
    out = plateau_start(s, counts, deriv, s_min, s_max)
    out.update({f"{p}_err": math.nan for p in PLATEAU_POINTS}, s_dip_boot=np.full(n_boot, math.nan))
    n = counts.shape[0]
    if n < 2 or not math.isfinite(out["s_start"]):
        return out
    rng = np.random.default_rng(seed)
    reps = [
        plateau_start(s, counts[i], deriv[i], s_min, s_max) for i in block_bootstrap(n, block, n_boot, rng)
    ]
    for p in PLATEAU_POINTS:
        values = np.array([r[p] if math.isfinite(r["s_start"]) else math.nan for r in reps])
        if p == "s_dip":
            out["s_dip_boot"] = values
        values = values[np.isfinite(values)]
        if values.size >= 2:
            out[f"{p}_err"] = float(np.std(values, ddof=1))
    return out


def l_bin_rule(dips, depths, min_depth: float, dip_boot=None) -> tuple[float, int, float]:
    """The run's l_bin (h*): the median of the plateau bottoms s_dip (h*) over the state points whose
    plateau is present (relative depth of the rate's valley >= min_depth, claim (d)'s test); NaN
    without one. dips, depths: (n_states,); dip_boot (n_states, B): each state's bootstrap replicates
    of s_dip (`plateau_start_with_error`). Returns (l_bin, states used, error): the error is the
    standard deviation over the B replicates of the median of the states' replicates (NaN without
    them). One l_bin for all states, as the paper uses, so their potentials compare at one
    coarse-graining."""
    dips, depths = np.asarray(dips, float), np.asarray(depths, float)
    use = np.isfinite(dips) & (depths >= min_depth)
    if not use.any():
        return math.nan, 0, math.nan
    err = math.nan
    if dip_boot is not None:
        boot = np.asarray(dip_boot, float)[use]
        ok = np.isfinite(boot).any(axis=0)
        if ok.sum() >= 2:
            err = float(np.std(np.nanmedian(boot[:, ok], axis=0), ddof=1))
    return float(np.median(dips[use])), int(use.sum()), err
