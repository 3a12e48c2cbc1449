"""Time averages of correlated series with block-averaged errors (docs/physics.md "Averages and errors").

The block length is chosen from the integrated autocorrelation time tau_int (in samples), estimated
with Sokal's automatic window: tau_int(M) = 1/2 + sum_{k=1..M} rho_k with the smallest M >= c tau_int(M).
Blocks of b = ceil(tau_factor * tau_int) samples are then averaged; the variance of the mean is the
scatter of the block means divided by the number of blocks.

Block means of finite length underestimate the variance of the mean by the relative amount
sum_k k rho_k / (tau_int b) (neighbouring blocks are correlated; the leading term in 1/b). For an
exponential autocorrelation (AR(1)) sum_k k rho_k = tau_int^2 - 1/4, so we divide the block variance by
kappa = 1 - (tau_int - 1/(4 tau_int)) / b. With the default b = 5 tau_int that is about 0.8: without it
errors would be about 10 % low. The relative uncertainty of the error itself is 1/sqrt(2 (n_blocks - 1)).

Samples may carry weights (the time each represents, `sample_weights`): averages are then weighted means,
and the block error is that of the ratio estimator sum(W_b X_b) / sum(W_b) over block weights W_b.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BlockAverage:
    """Mean of a series with its block-averaged standard error."""

    mean: float
    err: float  # standard error of the mean (NaN when fewer than 2 blocks)
    err_err: float  # uncertainty of `err` (chi-square statistics of the block scatter)
    block_length: int  # samples per block
    n_blocks: int
    tau_int: float  # integrated autocorrelation time (samples)


def autocorrelation(x) -> np.ndarray:
    """Normalised autocorrelation rho_k, k = 0..n-1, of a 1D series (FFT, mean removed).

    A constant series has no defined correlation: rho = [1, 0, 0, ...] is returned.

    x (n,) in any units; returns rho (n,), dimensionless.
    """
    x = np.asarray(x, dtype=float)
    n = len(x)
    if n == 0:
        raise ValueError("autocorrelation of an empty series")
    d = x - x.mean()
    var = float(np.dot(d, d))
    if var <= 1e-300 * max(1.0, float(np.abs(x).max()) ** 2) * n:
        rho = np.zeros(n)
        rho[0] = 1.0
        return rho
    size = 1 << (2 * n - 1).bit_length()
    spec = np.fft.rfft(d, size)
    acov = np.fft.irfft(spec * np.conj(spec), size)[:n]
    return acov / acov[0]


def integrated_autocorrelation_time(x, window_factor: float = 6.0) -> float:
    """tau_int = 1/2 + sum_{k=1..M} rho_k (samples) with Sokal's window: smallest M >= c tau_int(M).

    tau_int = 1/2 for uncorrelated samples, so the statistical inefficiency is 2 tau_int.

    x (n,) in any units; returns tau_int in samples (a float, >= 1/2).
    """
    rho = autocorrelation(x)
    tau = 0.5 + np.cumsum(rho[1:])
    m = np.arange(1, len(rho))
    ok = m >= window_factor * tau
    if not ok.any():  # series shorter than its correlation: the best available is the full sum
        return float(max(0.5, tau[-1])) if len(tau) else 0.5
    return float(max(0.5, tau[np.argmax(ok)]))


def block_length_for(tau_int: float, tau_factor: float = 5.0) -> int:
    """Block length (samples) from the autocorrelation time: ceil(tau_factor * tau_int).

    tau_int in samples of a series (n,); returns an int number of samples (units of the sample index).
    """
    if not tau_factor >= 2:
        raise ValueError(f"tau_factor must be >= 2 (blocks longer than the correlation), got {tau_factor}")
    return max(1, math.ceil(tau_factor * tau_int))


def block_average(
    x,
    weights=None,
    block_length: int | None = None,
    tau_factor: float = 5.0,
    window_factor: float = 6.0,
) -> BlockAverage:
    """(Weighted) mean of `x` with its block-averaged standard error.

    `block_length` (samples) defaults to ceil(tau_factor * tau_int). The mean uses every sample; the
    oldest samples that do not fill a whole block are left out of the error estimate only.

    x (n,) in any units and weights (n,) >= 0 in any units (default equal); mean and err are in the units
    of x, block_length and tau_int in samples.
    """
    x = np.asarray(x, dtype=float)
    n = len(x)
    if n == 0:
        raise ValueError("block average of an empty series")
    if not np.all(np.isfinite(x)):
        raise ValueError("block average of a series with non-finite values")
    w = np.ones(n) if weights is None else np.asarray(weights, dtype=float)
    if w.shape != x.shape or np.any(w < 0) or not np.all(np.isfinite(w)) or w.sum() <= 0:
        raise ValueError("weights must be finite, non-negative, not all zero and shaped like x")
    tau = integrated_autocorrelation_time(x, window_factor)
    b = block_length_for(tau, tau_factor) if block_length is None else int(block_length)
    if b < 1:
        raise ValueError(f"block_length must be >= 1, got {block_length}")
    nb = n // b
    if nb < 2:
        mean = float(np.dot(w, x) / w.sum())
        return BlockAverage(mean, math.nan, math.nan, b, nb, tau)
    start = n - nb * b
    xb = x[start:].reshape(nb, b)
    wb = w[start:].reshape(nb, b)
    big_w = wb.sum(axis=1)
    if np.any(big_w <= 0):
        raise ValueError("a block carries zero total weight")
    means = (wb * xb).sum(axis=1) / big_w
    block_mean = float(np.dot(big_w, means) / big_w.sum())
    # ratio-estimator variance; equals s^2 / n_blocks for equal block weights
    var = nb / (nb - 1) * float(np.sum(big_w**2 * (means - block_mean) ** 2)) / float(big_w.sum()) ** 2
    kappa = max(0.5, 1.0 - (tau - 1.0 / (4.0 * tau)) / b)
    # the error is that of the blocked samples' mean: scaled to all samples by their weight
    err = math.sqrt(var / kappa * float(big_w.sum()) / float(w.sum()))
    mean = float(np.dot(w, x) / w.sum())
    return BlockAverage(mean, err, err / math.sqrt(2.0 * (nb - 1)), b, nb, tau)


def ar1_mean_standard_error(n: int, rho: float, sigma: float) -> float:
    """Exact standard error of the mean of n samples of a stationary AR(1) series.

    x_t = rho x_{t-1} + e_t with stationary standard deviation `sigma`:
    var = sigma^2/n [(1 + rho)/(1 - rho) - 2 rho (1 - rho^n) / (n (1 - rho)^2)].

    For a series (n,) with rho dimensionless and sigma in the series' units; returns the error in those units.
    """
    var = sigma**2 / n * ((1 + rho) / (1 - rho) - 2 * rho * (1 - rho**n) / (n * (1 - rho) ** 2))
    return math.sqrt(var)


def time_weights(time) -> np.ndarray:
    """Time interval around each sample (trapezoid rule on the sample times): (t_{i+1} - t_{i-1}) / 2.

    time (n,) in 1/gammadot0; returns weights (n,) in 1/gammadot0 (a single sample gets weight 1).
    """
    t = np.asarray(time, dtype=float)
    if len(t) == 1:
        return np.ones(1)
    dt = np.diff(t)
    if np.any(dt < 0) or not np.all(np.isfinite(dt)):
        raise ValueError("sample times must be finite and non-decreasing")
    w = np.zeros(len(t))
    w[:-1] += dt / 2
    w[1:] += dt / 2
    return w


def sample_weights(strain, time, shear_rate, rtol: float = 1e-6) -> tuple[np.ndarray, str]:
    """Weights that turn sample means into time averages, and the rule used.

    - samples equally spaced in strain (the simulator and LF_DEM write every fixed strain interval): each
      sample stands for the strain interval d_gamma, i.e. for the time d_gamma / gammadot_i, so w_i =
      1 / gammadot_i. Then the weighted mean of gammadot is the harmonic mean, which is the exact time
      average (total strain / total time) even when gammadot fluctuates within a sampling interval;
      trapezoid weights from the sample times would not be, since they are uncorrelated with the
      instantaneous values then;
    - equally spaced in time: equal weights;
    - otherwise: trapezoid weights on the sample times.
    A non-positive shear rate (a jammed stretch) makes 1/gammadot undefined: trapezoid weights then.

    strain (n,) dimensionless, time (n,) in 1/gammadot0 and shear_rate (n,) in gammadot0; returns weights (n,)
    (1/gammadot0, or dimensionless when equal) and the rule as a string.
    """
    strain, time, gd = (np.asarray(a, dtype=float) for a in (strain, time, shear_rate))
    n = len(strain)
    if n < 3:
        return np.ones(n), "equal (fewer than 3 samples)"
    d_strain, d_time = np.diff(strain), np.diff(time)
    if np.ptp(d_strain) <= rtol * abs(d_strain.mean()) and np.all(gd > 0) and d_strain.mean() > 0:
        return 1.0 / gd, "1/shear_rate (samples equally spaced in strain)"
    if np.ptp(d_time) <= rtol * abs(d_time.mean()) and d_time.mean() > 0:
        return np.ones(n), "equal (samples equally spaced in time)"
    return time_weights(time), "trapezoid on sample times"
