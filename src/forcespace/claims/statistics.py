"""Claim statistics as small functions on arrays, each returning its value with a standard error.

Every function here is pure (arrays in, numbers out) so that each can be checked on synthetic data
with a known answer (tests/test_claims.py); `forcespace.claims.paper` applies them to the files.
"""

from __future__ import annotations

import math

import numpy as np

# --------------------------------------------------------------------------- (b) strain-rate PDFs


def non_gaussianity(skewness, skewness_err, excess_kurtosis, excess_kurtosis_err):
    """d = sqrt(S^2 + K^2 / 4) and its error, elementwise.

    d^2 is the Jarque-Bera combination per sample (JB = n d^2 / 6 weights S and K by their
    normal-theory variances 6/n and 24/n): 0 for a Gaussian, sqrt(13) = 3.61 for an exponential
    (S = 2, K = 6). The error is sqrt(S_err^2 + K_err^2 / 4), the bound of the propagated error
    (|dd/dS| <= 1, |dd/dK| <= 1/2), which stays valid at d = 0 where first-order propagation breaks.
    The four inputs of one shape, e.g. (state,), all dimensionless; d and its error of that shape,
    dimensionless."""
    s, se, k, ke = (
        np.asarray(a, dtype=float) for a in (skewness, skewness_err, excess_kurtosis, excess_kurtosis_err)
    )
    return np.sqrt(s**2 + k**2 / 4), np.sqrt(se**2 + ke**2 / 4)


def mean_with_error(values, errors) -> tuple[float, float]:
    """Plain mean of independent values and its propagated standard error. `values`, `errors` (n,) in one
    unit; the mean and its error in that unit."""
    v, e = np.asarray(values, dtype=float), np.asarray(errors, dtype=float)
    if v.size == 0:
        return math.nan, math.nan
    return float(v.mean()), float(math.sqrt(np.sum(e**2)) / v.size)


# --------------------------------------------------------------------------- trends


def weighted_line(x, y, err) -> dict:
    """Weighted straight line y = mean + slope (x - x_w), x_w the weighted mean of x.

    Centring at x_w makes `mean` the weighted mean of y and uncorrelated with `slope`. Errors from
    `err` (weights 1/err^2), multiplied by sqrt(chi2_reduced) when that exceeds 1 with more than two
    points (scatter beyond the errors widens them, never narrows them). NaN without two distinct x.
    `x`, `y`, `err` (n,), y and err in one unit; slope in y's unit per x's unit (x = ln sigma,
    dimensionless, in the claims), mean in y's."""
    x, y, e = (np.asarray(a, dtype=float) for a in (x, y, err))
    ok = np.isfinite(x) & np.isfinite(y) & np.isfinite(e) & (e > 0)
    x, y, e = x[ok], y[ok], e[ok]
    out = {
        "slope": math.nan,
        "slope_err": math.nan,
        "mean": math.nan,
        "mean_err": math.nan,
        "chi2_reduced": math.nan,
        "n": int(x.size),
    }
    if x.size < 2 or np.ptp(x) == 0:
        return out
    w = 1 / e**2
    xc = x - np.sum(w * x) / w.sum()
    mean = float(np.sum(w * y) / w.sum())
    sxx = float(np.sum(w * xc**2))
    slope = float(np.sum(w * xc * y) / sxx)
    scale = 1.0
    if x.size > 2:
        chi2 = float(np.sum(w * (y - mean - slope * xc) ** 2)) / (x.size - 2)
        out["chi2_reduced"] = chi2
        scale = max(1.0, math.sqrt(chi2))
    out.update(slope=slope, slope_err=scale / math.sqrt(sxx), mean=mean, mean_err=scale / math.sqrt(w.sum()))
    return out


def relative_slope(line: dict) -> tuple[float, float]:
    """slope / |mean| of a `weighted_line` and its error (slope and mean are uncorrelated there). In the
    unit of 1/x: dimensionless where x = ln sigma, as in the claims."""
    b, be, a, ae = line["slope"], line["slope_err"], line["mean"], line["mean_err"]
    if not (math.isfinite(a) and a != 0):
        return math.nan, math.nan
    return b / abs(a), math.sqrt((be / a) ** 2 + (b * ae / a**2) ** 2)


def relative_difference(a, a_err, b, b_err) -> tuple[float, float]:
    """(a - b) / |b| and its first-order error (a and b independent); NaN when b is 0. a and b in one unit;
    the result dimensionless."""
    if not (math.isfinite(b) and b != 0):
        return math.nan, math.nan
    return (a - b) / abs(b), math.hypot(a_err / b, a * b_err / b**2)


# --------------------------------------------------------------------------- (e) V* beside its null


def window_mean(h, y, err, h_lo, h_hi) -> tuple[float, float, int]:
    """Inverse-variance weighted mean of y over the bins lo <= h <= hi, its error and the bin count.

    The bins of V* - V*_null share the snapshots they come from, so their errors are correlated;
    the error returned is the bound for fully correlated bins, sum(w e) / sum(w) (it is never
    smaller than the error of a weighted mean of correlated values, and reduces to the common error
    when all are equal). NaN with no usable bin.
    `h` (bins,) and the window in one unit (h* for V*), `y` and `err` (bins,) in another; the mean and its
    error in y's unit."""
    h, y, e = (np.asarray(a, dtype=float) for a in (h, y, err))
    ok = np.isfinite(y) & np.isfinite(e) & (e > 0) & (h >= h_lo) & (h <= h_hi)
    if not ok.any():
        return math.nan, math.nan, 0
    w = 1 / e[ok] ** 2
    return float(np.sum(w * y[ok]) / w.sum()), float(np.sum(w * e[ok]) / w.sum()), int(ok.sum())


# --------------------------------------------------------------------------- (f) c2 of one model


def with_systematic(value: float, stat_err: float, alternatives) -> tuple[float, float]:
    """(systematic, total) error of a value whose alternatives (other model choices) differ from it:
    systematic = the largest |alternative - value| over the finite alternatives (0 without any),
    total = statistical and systematic in quadrature. `alternatives` (k,) in the value's unit; both errors
    in that unit."""
    alt = np.asarray([a for a in alternatives if math.isfinite(a)], dtype=float)
    sys = float(np.max(np.abs(alt - value))) if alt.size else 0.0
    return sys, math.hypot(stat_err, sys)


# --------------------------------------------------------------------------- (g) clustering temperature


def clustering_temperature(temperatures, peak, threshold) -> float:
    """T_cl: where the S(q) pre-peak falls through the classifier threshold on heating.

    temperatures (m,) ascending; peak (m,) the pre-peak of S(q) at each (clustered above the
    threshold). Linear interpolation between the two temperatures bracketing the first crossing
    from above to below; NaN when the peak never crosses (clustered or non-clustered everywhere:
    T_cl lies outside the grid).
    Temperatures and T_cl in eps_well; the pre-peak and the threshold dimensionless."""
    t, p = np.asarray(temperatures, float), np.asarray(peak, float) - float(threshold)
    # a temperature without a pre-peak (a bisection's grid point not run at this density, or a run
    # not settled by its cap) brackets nothing: the crossing is between the runs on either side
    keep = np.isfinite(p)
    order = np.argsort(t[keep])
    t, p = t[keep][order], p[keep][order]
    for k in range(len(t) - 1):
        if np.isfinite(p[k]) and np.isfinite(p[k + 1]) and p[k] > 0 >= p[k + 1]:
            return float(t[k] + (t[k + 1] - t[k]) * p[k] / (p[k] - p[k + 1]))
    return math.nan


def replica_mean(values) -> tuple[float, float, int]:
    """Mean of replica values (seeds), its standard error between them, and how many are finite;
    the error is NaN for fewer than two replicas. `values` (seed,) in one unit; the mean and its error in
    that unit."""
    v = np.asarray([x for x in values if math.isfinite(x)], dtype=float)
    if v.size == 0:
        return math.nan, math.nan, 0
    err = float(v.std(ddof=1) / math.sqrt(v.size)) if v.size > 1 else math.nan
    return float(v.mean()), err, int(v.size)
