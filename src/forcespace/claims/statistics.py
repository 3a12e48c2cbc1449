"""Claim statistics as small functions on arrays, each returning its value with a standard error.

Every function here is pure (arrays in, numbers out) so that each can be checked on synthetic data
with a known answer (tests/test_claims.py); `forcespace.claims.paper` applies them to the files.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import optimize

from forcespace.potential.model import MODEL

# --------------------------------------------------------------------------- (b) strain-rate PDFs


def non_gaussianity(skewness, skewness_err, excess_kurtosis, excess_kurtosis_err):
    """d = sqrt(S^2 + K^2 / 4) and its error, elementwise.

    d^2 is the Jarque-Bera combination per sample (JB = n d^2 / 6 weights S and K by their
    normal-theory variances 6/n and 24/n): 0 for a Gaussian, sqrt(13) = 3.61 for an exponential
    (S = 2, K = 6). The error is sqrt(S_err^2 + K_err^2 / 4), the bound of the propagated error
    (|dd/dS| <= 1, |dd/dK| <= 1/2), which stays valid at d = 0 where first-order propagation breaks.
    """
    s, se, k, ke = (
        np.asarray(a, dtype=float) for a in (skewness, skewness_err, excess_kurtosis, excess_kurtosis_err)
    )
    return np.sqrt(s**2 + k**2 / 4), np.sqrt(se**2 + ke**2 / 4)


def mean_with_error(values, errors) -> tuple[float, float]:
    """Plain mean of independent values and its propagated standard error."""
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
    """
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
    """slope / |mean| of a `weighted_line` and its error (slope and mean are uncorrelated there)."""
    b, be, a, ae = line["slope"], line["slope_err"], line["mean"], line["mean_err"]
    if not (math.isfinite(a) and a != 0):
        return math.nan, math.nan
    return b / abs(a), math.sqrt((be / a) ** 2 + (b * ae / a**2) ** 2)


# --------------------------------------------------------------------------- (c) real-space N_c


def curve_distance(y_a, err_a, y_b, err_b) -> tuple[float, float, int]:
    """Largest |y_a - y_b| over a common grid, its error there, and where (index).

    A Kolmogorov-like distance between two mean curves; noise can only raise it, so "smaller than
    a tolerance" is a conservative test. NaN where either curve is NaN is skipped.
    """
    ya, ea, yb, eb = (np.asarray(a, dtype=float) for a in (y_a, err_a, y_b, err_b))
    diff = np.abs(ya - yb)
    if not np.any(np.isfinite(diff)):
        return math.nan, math.nan, -1
    i = int(np.nanargmax(diff))
    return float(diff[i]), float(math.hypot(ea[i], eb[i])), i


# --------------------------------------------------------------------------- (d) force-space plateau


def log_decay_rate(n, dn_ds, n_err, dn_ds_err):
    """r(s) = -d ln N_c / ds = -(dN_c/ds) / N_c and its first-order error."""
    n, d, ne, de = (np.asarray(a, dtype=float) for a in (n, dn_ds, n_err, dn_ds_err))
    with np.errstate(divide="ignore", invalid="ignore"):
        r = -d / n
        r_err = np.sqrt((de / n) ** 2 + (d * ne / n**2) ** 2)
    return r, r_err


def plateau_run(s, rate, threshold) -> tuple[float, float, float]:
    """Longest run of the grid s where rate < threshold, with rate >= threshold on both sides.

    The bounds exclude the saturated tail (N_c near 1, rate 0 to the end of the window) and a flat
    start: a plateau lies between a faster decay and a later one, the paper's three regimes.
    Returns (length, start, end); length = points in the run times the grid spacing, 0 when none.
    """
    s, rate = np.asarray(s, dtype=float), np.asarray(rate, dtype=float)
    below = rate < threshold
    above = rate >= threshold  # NaN counts as neither
    best = (0.0, math.nan, math.nan)
    ds = float(np.mean(np.diff(s))) if s.size > 1 else 0.0
    k = 0
    while k < s.size:
        if not below[k]:
            k += 1
            continue
        j = k
        while j + 1 < s.size and below[j + 1]:
            j += 1
        if k > 0 and above[k - 1] and j + 1 < s.size and above[j + 1]:
            length = (j - k + 1) * ds
            if length > best[0]:
                best = (length, float(s[k]), float(s[j]))
        k = j + 1
    return best


#: the plateau window ends where the mean cluster count has fallen to this: one merge from done
TAIL_CLUSTERS = 2.0


def plateau_length(s, n, dn_ds, n_err, dn_ds_err, s_min, s_max, rate_fraction) -> dict:
    """Plateau of N_c(s*) in the window [s_min, s_max] and its error.

    The plateau is where N_c decays at less than `rate_fraction` times its mean logarithmic rate
    ln[N_c(s_min) / N_c(s_end)] / (s_end - s_min) (`plateau_run`), so the measure does not depend on
    the number of vertices. The window ends at s_end, where N_c first reaches TAIL_CLUSTERS (or at
    s_max): beyond it the vertices have merged into one cluster, and a saturated tail would make the
    reference rate depend on how far the grid extends. Error: half the spread of the lengths with
    the rate moved by its error coherently (r - r_err, r + r_err: the curve is a mean over
    snapshots, so its errors are correlated along s), combined with the grid quantisation
    ds / sqrt(12).
    """
    s, n, d, ne, de = (np.asarray(a, dtype=float) for a in (s, n, dn_ds, n_err, dn_ds_err))
    sel = (s >= s_min) & (s <= s_max)
    out = {
        "length": math.nan,
        "length_err": math.nan,
        "start": math.nan,
        "end": math.nan,
        "threshold": math.nan,
    }
    if sel.sum() < 3 or not np.all(np.isfinite(n[sel])) or not np.all(n[sel] > 0):
        return out
    s, n, d, ne, de = s[sel], n[sel], d[sel], ne[sel], de[sel]
    merged = np.flatnonzero(n <= TAIL_CLUSTERS)
    if merged.size and merged[0] >= 2:
        end = merged[0] + 1
        s, n, d, ne, de = s[:end], n[:end], d[:end], ne[:end], de[:end]
    elif merged.size:  # merged at the window's start: nothing decays inside it
        return out | {"length": 0.0, "length_err": 0.0}
    mean_rate = math.log(n[0] / n[-1]) / (s[-1] - s[0])
    threshold = rate_fraction * mean_rate
    r, r_err = log_decay_rate(n, d, ne, de)
    r_err = np.where(np.isfinite(r_err), r_err, 0.0)
    length, start, end = plateau_run(s, r, threshold)
    longer = plateau_run(s, r - r_err, threshold)[0]
    shorter = plateau_run(s, r + r_err, threshold)[0]
    ds = float(np.mean(np.diff(s)))
    err = math.hypot(abs(longer - shorter) / 2, ds / math.sqrt(12))
    out.update(length=length, length_err=err, start=start, end=end, threshold=threshold)
    return out


# --------------------------------------------------------------------------- (e) shoulder of V*


def _fit_well(h, V, V_err, p0):
    """The LJ well alone (`MODEL.well_V`, A = 0) fitted to (h, V +- V_err): (eps, s)."""
    res = optimize.least_squares(
        lambda p: (MODEL.well_V(h, p[0], p[1]) - V) / V_err,
        p0,
        bounds=([1e-6, 1e-3], [np.inf, np.inf]),
        method="trf",
        x_scale="jac",
    )
    return res.x


def shoulder_excess(h, V, V_err, fit_h_min, fit_h_max, window, n_boot=200, seed=1) -> dict:
    """Model-free shoulder: mean of V* - V_well over the window, V_well the LJ well fitted outside it.

    The well-only fit uses the points of [fit_h_min, fit_h_max] outside `window` = (h_lo, h_hi), so a
    shoulder cannot pull the baseline up; the excess is the inverse-variance weighted mean of
    V - V_well over the window's bins. Error: parametric bootstrap, V redrawn as V + V_err * N(0, 1)
    bin by bin (V_err is the snapshot-bootstrap error of potential.nc), the well refitted and the
    excess recomputed each time; the standard deviation of the replicates.
    """
    h, V, e = (np.asarray(a, dtype=float) for a in (h, V, V_err))
    good = np.isfinite(V) & np.isfinite(e) & (e > 0) & (h >= fit_h_min) & (h <= fit_h_max)
    inside = good & (h >= window[0]) & (h <= window[1])
    outside = good & ~inside
    out = {
        "excess": math.nan,
        "excess_err": math.nan,
        "eps": math.nan,
        "s": math.nan,
        "n_window": int(inside.sum()),
        "n_fit": int(outside.sum()),
    }
    if inside.sum() < 1 or outside.sum() < 4:
        return out
    ho, eo, hi, ei = h[outside], e[outside], h[inside], e[inside]
    k = int(np.argmin(V[outside]))
    p0 = np.array([max(-V[outside][k], 0.1), ho[k] / 2 ** (1 / 6)])
    w = 1 / ei**2

    def excess(v_out, v_in):
        eps, s = _fit_well(ho, v_out, eo, p0)
        return float(np.sum(w * (v_in - MODEL.well_V(hi, eps, s))) / w.sum()), eps, s

    value, eps, s = excess(V[outside], V[inside])
    rng = np.random.default_rng(seed)
    reps = [
        excess(V[outside] + eo * rng.standard_normal(eo.size), V[inside] + ei * rng.standard_normal(ei.size))[
            0
        ]
        for _ in range(n_boot)
    ]
    out.update(excess=value, excess_err=float(np.std(reps, ddof=1)), eps=float(eps), s=float(s))
    return out


# --------------------------------------------------------------------------- (g) MD state diagrams


def fragile_labels(label, slow_label, s_q_peak, s_q_peak_err, s_q_threshold, n_sigmas):
    """Points whose cluster-state label is not settled: the slower anneal changed it, or the S(q)
    pre-peak lies within n_sigmas errors of the classifier's threshold."""
    label, slow = np.asarray(label), np.asarray(slow_label)
    peak, err = np.asarray(s_q_peak, dtype=float), np.asarray(s_q_peak_err, dtype=float)
    anneal_changed = (slow >= 0) & (slow != label)
    with np.errstate(invalid="ignore"):
        borderline = ~(np.abs(peak - s_q_threshold) >= n_sigmas * err)
    return anneal_changed | borderline


def label_changes(labels_a, labels_b, fragile_a, fragile_b) -> dict:
    """Grid points whose label differs between two state diagrams, with bounds from fragile labels.

    `lower`: differing points where both labels are settled; `upper`: every differing point plus
    the equal points where either label is fragile (they might differ). `changed` is the boolean grid.
    """
    a, b = np.asarray(labels_a), np.asarray(labels_b)
    fa, fb = np.asarray(fragile_a, bool), np.asarray(fragile_b, bool)
    if a.shape != b.shape:
        raise ValueError(f"label grids have shapes {a.shape} and {b.shape}")
    changed = a != b
    fragile = fa | fb
    return {
        "changed": changed,
        "n_changed": int(changed.sum()),
        "lower": int(np.sum(changed & ~fragile)),
        "upper": int(changed.sum() + np.sum(~changed & fragile)),
    }
