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
import xarray as xr

from forcespace.errors import UserError
from forcespace.io import global_attrs, open_dataset
from forcespace.rheology.averages import (
    block_average,
    block_length_for,
    integrated_autocorrelation_time,
    sample_weights,
)
from forcespace.rheology.flowcurve import (
    STATUS_FEW_SAMPLES,
    STATUS_JAMMED,
    STATUS_MASKS,
    STATUS_MEANINGS,
    STATUS_NONFINITE,
    STATUS_TRUNCATED,
    require_dims,
    run_state_variable,
    sampled_series,
    state_point,
)
from forcespace.simulate.dataset import read_timeseries, run_flags


def weighted_moments(x, w=None) -> tuple[float, float, float, float]:
    """Weighted mean, standard deviation, skewness and excess kurtosis (moment estimators)."""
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
    bootstrap). block is clipped to [1, n]."""
    block = int(min(max(block, 1), n))
    starts = rng.integers(0, n - block + 1, size=(n_boot, -(-n // block)))
    return (starts[:, :, None] + np.arange(block)).reshape(n_boot, -1)[:, :n]


def block_bootstrap_moments(x, w=None, block_length=1, n_boot=1000, seed=0, chunk=64):
    """Moving-block bootstrap replicates of (std, skewness, excess kurtosis): arrays of length n_boot."""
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
    """PDF of the standardised shear rate with counting errors, moments with block-bootstrap errors."""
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


def build_pdf_dataset(
    sim_paths: Sequence,
    transient_strain: float,
    edges,
    n_boot: int = 1000,
    seed: int = 0,
    tau_factor: float = 5.0,
    weighting: str = "sample",
    min_samples: int = 20,
    history: str = "forcespace shear-rate-pdf",
) -> xr.Dataset:
    """shear_rate_pdf.nc for every run: one entry per state point (`state`), PDFs on `bin`."""
    if not sim_paths:
        raise UserError("shear-rate-pdf: no sim.nc files given")
    if weighting not in ("time", "sample"):
        raise UserError(f"weighting must be 'time' or 'sample', got {weighting!r}")
    edges = np.asarray(edges, float)
    if edges.ndim != 1 or len(edges) < 2 or np.any(np.diff(edges) <= 0):
        raise UserError("PDF bin edges must be increasing")
    runs = sorted(((read_timeseries(p), p) for p in sim_paths), key=lambda r: state_point(r[0].attrs, r[1]))
    rows = []
    for k, (ds, path) in enumerate(runs):
        series = sampled_series(ds, transient_strain, path)
        gd = series["shear_rate"]
        jammed, truncated = run_flags(ds.attrs)
        status = (STATUS_JAMMED if jammed else 0) | (STATUS_TRUNCATED if truncated else 0)
        phi, sigma = state_point(ds.attrs, path)
        row = {"phi": phi, "sigma": sigma, "n_samples": len(gd)}
        if not np.all(np.isfinite(gd)) or not np.all(np.isfinite(series["time"])):
            status |= STATUS_NONFINITE
        if len(gd) < min_samples:
            status |= STATUS_FEW_SAMPLES
        if status & (STATUS_NONFINITE | STATUS_FEW_SAMPLES) or len(gd) < 3:
            nan = np.full(len(edges) - 1, np.nan)
            row |= {"pdf": nan, "pdf_err": nan}
        else:
            w = sample_weights(series["strain"], series["time"], gd)[0] if weighting == "time" else None
            row |= shear_rate_distribution(gd, w, edges, n_boot, seed + k, tau_factor)
        row["status"] = status
        row["source"] = str(path)
        rows.append(row)

    def col(name):
        return np.array([r.get(name, math.nan) for r in rows])

    centres = 0.5 * (edges[1:] + edges[:-1])
    state, binned = ("state",), ("state", "bin")
    data = {
        "phi": (state, col("phi"), {"units": "1"}),
        "sigma": (state, col("sigma"), {"units": "sigma0"}),
        "pdf": (binned, np.stack([r["pdf"] for r in rows]), {"units": "1", "long_name": "PDF of u"}),
        "pdf_err": (binned, np.stack([r["pdf_err"] for r in rows]), {"units": "1", "long_name": "count err"}),
        "gaussian_pdf": (("bin",), np.exp(-(centres**2) / 2) / math.sqrt(2 * math.pi), {"units": "1"}),
        "bin_edges": (("bin_edge",), edges, {"units": "1"}),
        "shear_rate_mean": (state, col("mean"), {"units": "gammadot0"}),
        "shear_rate_mean_err": (state, col("mean_err"), {"units": "gammadot0", "long_name": "block error"}),
        "shear_rate_std": (state, col("std"), {"units": "gammadot0"}),
        "shear_rate_std_err": (state, col("std_err"), {"units": "gammadot0", "long_name": "bootstrap error"}),
        "fraction_outside": (state, col("fraction_outside"), {"units": "1", "long_name": "outside bins"}),
        "tau_int": (state, col("tau_int"), {"units": "sample"}),
        "block_length": (state, col("block_length"), {"units": "sample", "long_name": "bootstrap block"}),
        "n_samples": (state, col("n_samples").astype(np.int64), {"units": "1"}),
        "status": (
            state,
            col("status").astype(np.int32),
            {"units": "1", "flag_masks": STATUS_MASKS, "flag_meanings": STATUS_MEANINGS},
        ),
        "run_state": run_state_variable([r["status"] for r in rows]),
        "source": (state, np.array([r["source"] for r in rows], dtype=object), {"units": "1"}),
    }
    for name in ("skewness", "excess_kurtosis"):
        data[name] = (state, col(name), {"units": "1"})
        data[f"{name}_err"] = (
            state,
            col(f"{name}_err"),
            {"units": "1", "long_name": "block-bootstrap error"},
        )
    coords = {"bin": ("bin", centres, {"units": "1", "long_name": "u = (gammadot - <gammadot>) / std"})}
    out = xr.Dataset(data, coords=coords)
    parameters = {
        "transient_strain": transient_strain,
        "bin_edges": edges,
        "bootstrap_samples": n_boot,
        "bootstrap_seed": seed,
        "block_tau_factor": tau_factor,
        "weighting": weighting,
        "min_samples": min_samples,
    }
    out.attrs.update(global_attrs("forcespace strain-rate distributions", parameters, seed, history))
    out.attrs["errors"] = (
        "pdf_err: counting errors with n_eff = n / (2 tau_int); skewness/kurtosis: moving-block bootstrap, "
        "block = ceil(block_tau_factor * tau_int) samples, "
        "state point j in (phi, sigma) order seeded seed + j"
    )
    return out


def read_pdf(path) -> xr.Dataset:
    """shear_rate_pdf.nc: per state skewness and excess kurtosis with bootstrap errors, status (NaN
    where the status flags the state)."""
    names = ("phi", "sigma", "status", "skewness", "skewness_err", "excess_kurtosis", "excess_kurtosis_err")
    return require_dims(open_dataset(path), path, {name: ("state",) for name in names})
