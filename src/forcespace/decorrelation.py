"""Decorrelation strain of a claim input: how much strain makes one independent sample of it.

A series sampled every `interval` of strain has the integrated autocorrelation time
tau_int = 1/2 + sum_k rho_k (samples; 1/2 for independent samples), so a mean over a strain T rests
on T / (2 tau_int interval) independent samples. The decorrelation strain is tau_int * interval:
for an exponential correlation exp(-gamma / gamma_c) sampled densely it tends to gamma_c, and a
sample interval well below it adds no information (docs/physics.md "Averages and errors").

Two estimators, one per kind of input:

- `integrated_time`: a scalar per sample or snapshot (eta_r, the moments of the rate PDF, N_c(s*)
  at the hump). Sokal's automatic window (`forcespace.rheology.averages`) with the Madras-Sokal
  error var(tau_int) = 2 (2 M + 1) tau_int^2 / n for a window of M lags over n samples.
- `batch_inefficiency`: a statistic that only a fit over many snapshots gives (c2, the window mean of
  V*). Fitted on consecutive batches, each with an error that treats its snapshots as independent
  (the stage's bootstrap over snapshots), the ratio s = var(batch values) / mean(batch error^2) is
  the statistical inefficiency 2 tau_int of the snapshots; its error is that of a variance over
  B batches, s sqrt(2 / (B - 1)). Valid when a batch is longer than the correlation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from forcespace.rheology.averages import autocorrelation


@dataclass(frozen=True)
class Decorrelation:
    """Integrated autocorrelation time (samples) with its error, and the samples it rests on."""

    tau: float
    err: float
    window: int  # lags summed (M)
    n: int

    def strain(self, interval: float) -> tuple[float, float]:
        """The decorrelation strain tau_int * interval and its error."""
        return self.tau * interval, self.err * interval


def integrated_time(x, window_factor: float = 6.0) -> Decorrelation:
    """tau_int of a 1D series with Sokal's window (smallest M >= window_factor tau_int(M)) and the
    Madras-Sokal error. When the series is shorter than its own window, the full sum is returned
    with an infinite error: the series cannot measure its correlation. `x` (n,) in any unit; tau_int and
    its error in samples (dimensionless), the window in lags."""
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or len(x) < 4 or not np.all(np.isfinite(x)):
        raise ValueError(f"integrated_time needs a finite 1D series of >= 4 values, got shape {x.shape}")
    rho = autocorrelation(x)
    tau = 0.5 + np.cumsum(rho[1:])
    lags = np.arange(1, len(rho))
    ok = lags >= window_factor * tau
    n = len(x)
    if not ok.any():
        return Decorrelation(float(max(0.5, tau[-1])), math.inf, n - 1, n)
    m = int(np.argmax(ok))
    t = float(max(0.5, tau[m]))
    return Decorrelation(t, t * math.sqrt(2.0 * (2 * lags[m] + 1) / n), int(lags[m]), n)


def batch_inefficiency(values, errors) -> tuple[float, float]:
    """Statistical inefficiency s = 2 tau_int of the snapshots, from a statistic fitted on B
    consecutive batches: var(values) / mean(errors^2), errors being the batch errors computed as
    for independent snapshots. Returns (s, its error s sqrt(2 / (B - 1))). `values` and `errors` (B,) in
    the statistic's own unit; s and its error dimensionless (in snapshots)."""
    v = np.asarray(values, dtype=float)
    e = np.asarray(errors, dtype=float)
    good = np.isfinite(v) & np.isfinite(e) & (e > 0)
    if good.sum() < 3:
        raise ValueError(
            f"batch_inefficiency needs >= 3 batches with finite values and errors, got {int(good.sum())}"
        )
    v, e = v[good], e[good]
    s = float(np.var(v, ddof=1) / np.mean(e**2))
    return s, s * math.sqrt(2.0 / (len(v) - 1))
