"""Strain-rate distributions (paper Sec. II B, Fig. 3): PDFs of u = (gammadot - <gammadot>) / std.

Per state point: the PDF of u on fixed bins with counting errors, skewness and excess kurtosis with
block-bootstrap errors. Samples are correlated in time, so
- counting errors use the effective sample count n / (2 tau_int) (tau_int of the shear-rate series):
  err_k = sqrt(sum_{i in k} w_i^2 * 2 tau_int) / (W Delta), W the total weight, Delta the bin width;
- the bootstrap resamples moving blocks of b = ceil(tau_factor * tau_int) samples (Kuensch 1989), so a
  replicate keeps the correlations within a block. Calibration (400 replicas of n = 4000 samples): the
  bootstrap errors of skewness / excess kurtosis are 1 % / 8 % below the replica scatter for iid
  Gaussian samples and 8 % / 11 % below it for AR(1) with rho = 0.8 (the known small-sample downward
  bias of bootstrap errors of higher moments); treat them as accurate to about 10 %.
With weighting "sample" (default) the PDF is that of the recorded samples, as one histograms a simulator's
output rows (written every fixed strain interval, so a distribution over strain); with "time" each sample
is weighted by the time it stands for (`averages.sample_weights`), giving the fraction of time spent at u.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from forcespace.errors import UserError
from forcespace.rheology.averages import (
    block_average,
    block_length_for,
    integrated_autocorrelation_time,
)


def weighted_moments(x, w=None) -> tuple[float, float, float, float]:
    """Weighted mean, standard deviation, skewness and excess kurtosis (moment estimators).

    x (n,) in any units, w (n,) weights (default equal); mean and std in the units of x, skewness and excess
    kurtosis dimensionless.
    """
    x = np.asarray(x, float)
    w = np.ones_like(x) if w is None else np.asarray(w, float)
    total = w.sum()
    mean = float(np.dot(w, x) / total)
    d = x - mean
    m2 = float(np.dot(w, d**2) / total)
    if m2 <= 0:
        return mean, 0.0, math.nan, math.nan
    m3, m4 = float(np.dot(w, d**3) / total), float(np.dot(w, d**4) / total)
    return mean, math.sqrt(m2), m3 / m2**1.5, m4 / m2**2 - 3.0


def _moments_batch(x, w):
    """Standard deviation, skewness and excess kurtosis of each row of x (weights w), per replicate."""
    total = w.sum(axis=1, keepdims=True)
    mean = (w * x).sum(axis=1, keepdims=True) / total
    d = x - mean
    m2 = (w * d**2).sum(axis=1) / total[:, 0]
    m3 = (w * d**3).sum(axis=1) / total[:, 0]
    m4 = (w * d**4).sum(axis=1) / total[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.sqrt(m2), m3 / m2**1.5, m4 / m2**2 - 3.0


def block_bootstrap(n: int, block: int, n_boot: int, rng: np.random.Generator) -> np.ndarray:
    """(n_boot, n) indices of moving-block bootstrap replicates of n ordered samples: blocks of
    `block` consecutive indices from uniform starts, concatenated and cut to n (block 1: the plain
    bootstrap). block is clipped to [1, n].

    Indices are sample numbers (units of the sample index).
    """
    block = int(min(max(block, 1), n))
    starts = rng.integers(0, n - block + 1, size=(n_boot, -(-n // block)))
    return (starts[:, :, None] + np.arange(block)).reshape(n_boot, -1)[:, :n]


def block_bootstrap_moments(x, w=None, block_length=1, n_boot=1000, seed=0, chunk=64):
    """Moving-block bootstrap replicates of (std, skewness, excess kurtosis): arrays of length n_boot.

    x (n,) in any units, w (n,) weights; std (n_boot,) in the units of x, skewness and kurtosis (n_boot,)
    dimensionless.
    """
    x = np.asarray(x, float)
    n = len(x)
    w = np.ones(n) if w is None else np.asarray(w, float)
    rng = np.random.default_rng(seed)
    std, skew, kurt = np.empty(n_boot), np.empty(n_boot), np.empty(n_boot)
    for start in range(0, n_boot, chunk):
        m = min(chunk, n_boot - start)
        idx = block_bootstrap(n, block_length, m, rng)
        std[start : start + m], skew[start : start + m], kurt[start : start + m] = _moments_batch(
            x[idx], w[idx]
        )
    return std, skew, kurt


def shear_rate_distribution(
    shear_rate, weights=None, edges=None, n_boot=1000, seed=0, tau_factor=5.0
) -> dict:
    """PDF of the standardised shear rate with counting errors, moments with block-bootstrap errors.

    shear_rate (n,) in gammadot0, weights (n,), edges (bins + 1,) of u (dimensionless); pdf and pdf_err
    (bins,) per unit u, mean, std and their errors in gammadot0, moments dimensionless, tau_int and
    block_length in samples.
    """
    x = np.asarray(shear_rate, float)
    if len(x) < 3 or not np.all(np.isfinite(x)):
        raise ValueError(f"need at least 3 finite shear-rate samples, got {len(x)}")
    w = np.ones_like(x) if weights is None else np.asarray(weights, float)
    edges = np.linspace(-5, 5, 41) if edges is None else np.asarray(edges, float)
    mean, std, skew, kurt = weighted_moments(x, w)
    tau = integrated_autocorrelation_time(x)
    b = block_length_for(tau, tau_factor)
    out = {
        "mean": mean,
        "std": std,
        "skewness": skew,
        "excess_kurtosis": kurt,
        "tau_int": tau,
        "block_length": b,
    }
    width = np.diff(edges)
    if std == 0:
        nan = np.full(len(width), np.nan)
        return (
            out
            | {"pdf": nan, "pdf_err": nan, "fraction_outside": math.nan}
            | dict.fromkeys(("skewness_err", "excess_kurtosis_err"), math.nan)
        )
    u = (x - mean) / std
    total = w.sum()
    counts, _ = np.histogram(u, edges, weights=w)
    counts2, _ = np.histogram(u, edges, weights=w**2)
    out["pdf"] = counts / (total * width)
    out["pdf_err"] = np.sqrt(counts2 * 2 * tau) / (total * width)
    out["fraction_outside"] = float(1 - counts.sum() / total)
    sd_rep, s_rep, k_rep = block_bootstrap_moments(x, w, b, n_boot, seed)
    out["std_err"] = float(np.nanstd(sd_rep, ddof=1))
    out["mean_err"] = block_average(x, w, block_length=b).err
    out["skewness_err"] = float(np.nanstd(s_rep, ddof=1))
    out["excess_kurtosis_err"] = float(np.nanstd(k_rep, ddof=1))
    return out


def resolve_phi(requested: Sequence[float], available: Sequence[float], fallback: str = "nearest"):
    """Map the configured packing fractions onto those simulated.

    Returns (resolved list, notes). `fallback` = "nearest" takes the closest simulated phi (noted; on a
    tie the lower one);
    "error" raises UserError naming the key, the value and the available ones.

    requested (k,) and available (m,) packing fractions, dimensionless; returns a list of floats and a list of
    notes.
    """
    if fallback not in ("nearest", "error"):
        raise UserError(f"rheology.pdf_phi_fallback must be 'nearest' or 'error', got {fallback!r}")
    available = np.unique(np.asarray(available, float))
    if available.size == 0:
        raise UserError("no simulated packing fractions to choose the strain-rate PDFs from")
    out, notes = [], []
    for phi in requested:
        k = int(np.argmin(np.abs(available - phi)))
        if abs(available[k] - phi) > 1e-9:
            if fallback == "error":
                raise UserError(
                    f"rheology.pdf_phi: phi = {phi:g} is not simulated; available: "
                    + ", ".join(f"{a:g}" for a in available)
                )
            notes.append(f"phi = {phi:g} not simulated, using the nearest, {available[k]:g}")
        if available[k] not in out:
            out.append(float(available[k]))
    return out, notes
