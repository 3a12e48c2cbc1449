"""Claims (c) and (d) from per-snapshot cluster curves, with errors by block bootstrap over snapshots.

A clusters.nc stores, per snapshot, the sorted lengths of the minimum spanning tree of the particle
centres (real space, a) and of the height vertices (force space, h*). N_c(s) = n - #(lengths <= s)
(`forcespace.clusters.counts.cluster_counts`), so every snapshot's curve is known exactly and the mean
curve can be resampled. Snapshots closer in strain than the correlation time are not independent,
so the resampling draws blocks of `block` consecutive snapshots (moving-block bootstrap); block = 1
is the plain bootstrap over snapshots.

- (c) `distance_excess`: D = integral of |N_c/N (A) - N_c/N (B)| ds between two mean curves, which
  is (N - 1)/N times the Wasserstein-1 distance between the two MST length distributions (a mean
  shift of the lengths, in units of s). Its noise floor is the same distance between the first and
  second halves of one run, scaled to the full means; the statistic is D minus that floor.
- (d) `rate_hump`: the plateau of N_c(s*) as a valley of the logarithmic decay rate
  r = -d ln N_c/ds* followed by the hump, reported as the valley's relative depth and the hump's
  position s_h; their errors are never below the noise floor of the run's two halves
  (`half_run_error`).
"""

from __future__ import annotations

import math

import numpy as np

from forcespace.clusters.counts import cluster_counts, smoothed_derivative
from forcespace.rheology.pdf import block_bootstrap

#: the hump search ends where the mean cluster count has fallen to this: one merge from done
TAIL_CLUSTERS = 2.0


def count_curves(lengths_per_snapshot, n_per_snapshot, s, width=None):
    """Per-snapshot N_c(s) (S, G) and, with a smoothing `width`, dN_c/ds (S, G) (`clusters.mst`). The
    lengths (edges,) per snapshot and s (G,) in one unit (a in real space, h* in force space); N_c
    dimensionless, dN_c/ds in 1/(that unit)."""
    s = np.asarray(s, dtype=float)
    counts = np.array(
        [cluster_counts(w, n, s) for w, n in zip(lengths_per_snapshot, n_per_snapshot, strict=True)],
        dtype=float,
    ).reshape(-1, s.size)
    if width is None:
        return counts, None
    deriv = np.array([smoothed_derivative(w, s, width) for w in lengths_per_snapshot]).reshape(-1, s.size)
    return counts, deriv


def _trapezoid(y, s) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(s)))


def curve_distance(frac_a, frac_b, s) -> float:
    """Integral over s of |mean_a - mean_b|; frac_a (S_a, G), frac_b (S_b, G) fractions N_c/N. s (G,) in a
    (real space) or h* (force space); the distance in the same unit."""
    return _trapezoid(np.abs(frac_a.mean(axis=0) - frac_b.mean(axis=0)), s)


def half_distance(frac, s) -> float:
    """`curve_distance` between the first and second halves (in snapshot order) of one run. `frac` (S, G)
    dimensionless, s (G,) in a or h*; the distance in the unit of s."""
    h = frac.shape[0] // 2
    return curve_distance(frac[:h], frac[h : 2 * h], s) if h >= 1 else math.nan


def distance_excess(frac_a, frac_b, s, block=1, n_boot=200, seed=1) -> dict:
    """D between two runs' mean N_c/N curves, its noise floor and the excess D - floor with a
    block-bootstrap error.

    frac_a (S_a, G), frac_b (S_b, G): per-snapshot N_c(s)/N on the grid s (units of s). The floor
    is (D_half(A) + D_half(B)) / (2 sqrt 2): a half-run mean has twice the variance of the full
    mean, so the difference of two halves has twice that of two full runs of one distribution,
    and a noise-dominated D scales with the standard deviation. With no real difference the
    excess is consistent with 0; noise only raises D and the floor together. Error: standard
    deviation of the excess over `n_boot` block-bootstrap replicates of each run.
    """
    frac_a, frac_b = np.asarray(frac_a, float), np.asarray(frac_b, float)
    s = np.asarray(s, dtype=float)

    def stats(a, b):
        d = curve_distance(a, b, s)
        floor = (half_distance(a, s) + half_distance(b, s)) / (2 * math.sqrt(2))
        return d, floor

    d, floor = stats(frac_a, frac_b)
    out = {
        "distance": d,
        "floor": floor,
        "excess": d - floor,
        "excess_err": math.nan,
        "distance_err": math.nan,
    }
    if min(frac_a.shape[0], frac_b.shape[0]) < 2:
        return out
    rng = np.random.default_rng(seed)
    ia = block_bootstrap(frac_a.shape[0], block, n_boot, rng)
    ib = block_bootstrap(frac_b.shape[0], block, n_boot, rng)
    reps = np.array([stats(frac_a[i], frac_b[j]) for i, j in zip(ia, ib, strict=True)])
    out["excess_err"] = float(np.std(reps[:, 0] - reps[:, 1], ddof=1))
    out["distance_err"] = float(np.std(reps[:, 0], ddof=1))
    return out


def _peak_position(s, y, k) -> float:
    """Position of the maximum y[k], refined by the parabola through its neighbours."""
    if 0 < k < len(y) - 1:
        den = y[k - 1] - 2 * y[k] + y[k + 1]
        if den < 0:
            return float(s[k] + 0.5 * (y[k - 1] - y[k + 1]) / den * (s[k + 1] - s[k]))
    return float(s[k])


def rate_valley(s, rate) -> dict:
    """The deepest valley of `rate` bounded by higher rates on both sides, and the hump after it.

    For each grid point j: the valley depth is min(max rate left of j, max rate right of j) -
    rate[j] (0 where the rate is not lower than both sides: a monotone rate has no valley). The
    deepest valley gives `depth` = that depth relative to the lower of its two bounds (in [0, 1]:
    0.5 means the rate halves in the plateau before recovering), `s_dip` its position and `s_h`
    the position of the highest rate right of it (the hump; parabolic refinement). NaN rates end
    the curve.
    `s` (G,) in a or h*, `rate` (G,) in 1/(the unit of s); s_dip and s_h in the unit of s, depth
    dimensionless."""
    s, r = np.asarray(s, float), np.asarray(rate, float)
    ok = np.isfinite(r)
    if not ok.all():
        stop = int(np.argmin(ok))
        s, r = s[:stop], r[:stop]
    out = {"depth": 0.0, "s_dip": math.nan, "s_h": math.nan}
    if r.size < 3:
        return out | {"depth": math.nan}
    left = np.maximum.accumulate(np.concatenate([[-np.inf], r[:-1]]))
    right = np.maximum.accumulate(np.concatenate([[-np.inf], r[::-1][:-1]]))[::-1]
    bound = np.minimum(left, right)
    depth = np.where(np.isfinite(bound), bound - r, 0.0)
    j = int(np.argmax(depth))
    if not depth[j] > 0:
        return out
    k = j + 1 + int(np.argmax(r[j + 1 :]))
    return {"depth": float(depth[j] / bound[j]), "s_dip": float(s[j]), "s_h": _peak_position(s, r, k)}


def rate_hump(s, counts, deriv, s_min, s_max, block=1, n_boot=200, seed=1, tail_fraction=0.0) -> dict:
    """The hump of -d ln N_c/ds* after the plateau, with block-bootstrap errors over snapshots.

    s (G,) in h*; counts, deriv (S, G): per-snapshot N_c(s*) and smoothed dN_c/ds*. The rate of
    the mean curve r = -<dN_c/ds*> / <N_c> is searched on [s_min, s_end], s_end where <N_c> first
    falls to max(TAIL_CLUSTERS, tail_fraction <N_c(0)>) (linear interpolation; or s_max): beyond
    it the last few merges of the snapshots make the rate of the mean noisy, and at 2 the vertices
    are one merge from a single cluster.
    Valley and hump by `rate_valley`; a hump that rises to the end of the window is placed at
    s_end. Errors: the larger of the standard deviation over block-bootstrap replicates (each with
    its own s_end; for s_h over the replicates that have a valley) and the noise floor of the two
    halves of the run (`half_run_error`). Returns depth, s_h, s_dip, s_end, the errors (and their
    `_boot_err`, `_half_err` parts) and the fraction of replicates with a valley.
    """
    s, counts, deriv = np.asarray(s, float), np.asarray(counts, float), np.asarray(deriv, float)
    nan = math.nan
    out = {"depth": nan, "depth_err": nan, "s_h": nan, "s_h_err": nan, "s_dip": nan, "s_end": nan}
    out["with_valley"] = nan
    window = (s >= s_min) & (s <= s_max)
    if counts.shape[0] == 0 or window.sum() < 3:
        return out

    def hump(idx):
        mean = counts[idx].mean(axis=0)
        tail = max(TAIL_CLUSTERS, tail_fraction * float(mean[0]))
        sel, s_end = window.copy(), float(s[window][-1])
        merged = np.flatnonzero(window & (mean <= tail))
        if merged.size:
            i = merged[0]
            sel &= s <= s[i]
            if i > 0 and mean[i - 1] > tail:  # where <N_c> crosses the tail count, interpolated
                s_end = float(s[i - 1] + (s[i] - s[i - 1]) * (mean[i - 1] - tail) / (mean[i - 1] - mean[i]))
            else:
                s_end = float(s[i])
        if sel.sum() < 3:
            return {"depth": 0.0, "s_dip": math.nan, "s_h": math.nan, "s_end": s_end}
        s_w = s[sel]
        found = rate_valley(s_w, -deriv[idx][:, sel].mean(axis=0) / counts[idx][:, sel].mean(axis=0))
        if found["s_h"] >= s_w[-1]:  # the hump runs to the end of the decay: it ends at s_end
            found["s_h"] = s_end
        return found | {"s_end": s_end}

    n = counts.shape[0]
    out.update(hump(np.arange(n)))
    if n < 2:
        return out
    rng = np.random.default_rng(seed)
    reps = [hump(i) for i in block_bootstrap(n, block, n_boot, rng)]
    depth = np.array([r["depth"] for r in reps])
    s_h = np.array([r["s_h"] for r in reps])
    out["depth_boot_err"] = float(np.nanstd(depth, ddof=1))
    with_valley = np.isfinite(s_h)
    out["with_valley"] = float(with_valley.mean())
    out["s_h_boot_err"] = float(np.std(s_h[with_valley], ddof=1)) if with_valley.sum() >= 2 else nan
    halves = [hump(np.arange(n // 2)), hump(np.arange(n // 2, 2 * (n // 2)))]
    for name in ("depth", "s_h"):
        out[f"{name}_half_err"] = half_run_error(halves[0][name], halves[1][name])
        boot = out[f"{name}_boot_err"]
        out[f"{name}_err"] = (
            max(boot, out[f"{name}_half_err"]) if math.isfinite(out[f"{name}_half_err"]) else boot
        )
    return out


def half_run_error(first: float, second: float) -> float:
    """The noise floor of a run's statistic from its two halves: |f(first) - f(second)| / 2.

    A half has half the snapshots, so f(half) varies twice as much as f(run) and the difference of
    the halves four times as much; unlike the block bootstrap it keeps correlations longer than a
    block (one degree of freedom: it widens an error, `rate_hump`, never replaces it). NaN when
    either half has no value.
    In the unit of the statistic."""
    if not (math.isfinite(first) and math.isfinite(second)):
        return math.nan
    return abs(first - second) / 2
