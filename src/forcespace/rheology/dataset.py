"""The rheology stage's files, contracts in docs/contracts.md: flowcurve.nc
(`build_flowcurve_dataset`, `read_flowcurve`), shear_rate_pdf.nc (`build_pdf_dataset`, `read_pdf`)
and meanfield.nc with the flow-state diagram (`meanfield_file`, `read_meanfield`). The averages
are `forcespace.rheology.flowcurve`, the PDFs `forcespace.rheology.pdf`, the mean-field fit and
the diagram `forcespace.rheology.statediagram`; another stage reads these files through the readers
here alone.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from forcespace.errors import ContractError, UserError
from forcespace.io import global_attrs, open_dataset, require_dims
from forcespace.rheology.averages import sample_weights
from forcespace.rheology.flowcurve import (
    AVERAGED,
    CONTACT,
    STATUS_FEW_SAMPLES,
    STATUS_JAMMED,
    STATUS_MASKS,
    STATUS_MEANINGS,
    STATUS_NONFINITE,
    STATUS_TRUNCATED,
    run_state_variable,
    sampled_series,
    state_point,
    state_point_averages,
)
from forcespace.rheology.pdf import shear_rate_distribution
from forcespace.schema import default
from forcespace.simulate.dataset import read_timeseries, run_flags

# --------------------------------------------------------------------------- flowcurve.nc


def build_flowcurve_dataset(
    sim_paths: Sequence,
    transient_strain: float,
    min_blocks: int = default("rheology.min_blocks"),
    tau_factor: float = 5.0,
    weighting: str = default("rheology.weighting"),
    history: str = "forcespace flowcurve",
) -> xr.Dataset:
    """Collect every run of `sim_paths` into the flowcurve dataset (one entry per state point).

    Variables, dimensions and units: docs/contracts.md "flowcurve.nc".
    """
    if not sim_paths:
        raise ContractError("flowcurve.nc", None, "no sim.nc files given")
    rows, sources = [], []
    for path in sim_paths:
        ds = read_timeseries(path)
        rows.append(state_point_averages(ds, transient_strain, min_blocks, tau_factor, weighting, path))
        sources.append(str(path))
    order = sorted(range(len(rows)), key=lambda i: (rows[i]["phi"], rows[i]["sigma"]))
    rows, sources = [rows[i] for i in order], [sources[i] for i in order]
    seen = {}
    for row, src in zip(rows, sources, strict=True):
        key = (row["phi"], row["sigma"])
        if key in seen:
            raise ContractError(src, None, f"state point phi={key[0]}, sigma={key[1]} also in {seen[key]}")
        seen[key] = src
    col = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    dims = ("state",)
    data = {
        "phi": (dims, col["phi"], {"units": "1", "long_name": "area fraction"}),
        "sigma": (dims, col["sigma"], {"units": "sigma0", "long_name": "imposed shear stress"}),
    }
    with np.errstate(divide="ignore", invalid="ignore"):
        eta = col["sigma"] / col["shear_rate"]
        eta_err = eta * col["shear_rate_err"] / col["shear_rate"]
    data["viscosity"] = (dims, eta, {"units": "eta0", "long_name": "relative viscosity sigma/<gammadot>"})
    data["viscosity_err"] = (dims, eta_err, {"units": "eta0", "long_name": "standard error of viscosity"})
    for name, (units, long_name) in AVERAGED.items():
        data[name] = (dims, col[name], {"units": units, "long_name": long_name})
        data[f"{name}_err"] = (
            dims,
            col[f"{name}_err"],
            {"units": units, "long_name": "block standard error"},
        )
    for name, (units, long_name) in CONTACT.items():
        data[name] = (dims, col[name], {"units": units, "long_name": long_name})
    data["n_samples"] = (dims, col["n_samples"].astype(np.int64), {"units": "1", "long_name": "samples used"})
    data["sampled_strain"] = (
        dims,
        col["sampled_strain"],
        {"units": "1", "long_name": "strain averaged over"},
    )
    data["tau_int"] = (
        dims,
        col["tau_int"],
        {"units": "sample", "long_name": "largest integrated autocorrelation time of the averaged series"},
    )
    data["block_length"] = (dims, col["block_length"].astype(np.int64), {"units": "sample"})
    data["block_strain"] = (dims, col["block_strain"], {"units": "1", "long_name": "strain per block"})
    data["n_blocks"] = (
        dims,
        col["n_blocks"].astype(np.int64),
        {"units": "1", "long_name": "blocks behind the block errors (below min_blocks: too few samples)"},
    )
    data["jammed"] = (dims, (col["status"] & STATUS_JAMMED).astype(np.int8), {"units": "1"})
    data["status"] = (
        dims,
        col["status"].astype(np.int32),
        {"units": "1", "flag_masks": STATUS_MASKS, "flag_meanings": STATUS_MEANINGS},
    )
    data["run_state"] = run_state_variable(col["status"])
    data["stop_reason"] = (dims, np.array(col["stop_reason"], dtype=object), {"units": "1"})
    data["source"] = (dims, np.array(sources, dtype=object), {"units": "1", "long_name": "sim.nc file"})
    data["weighting_rule"] = (dims, np.array(col["weighting_rule"], dtype=object), {"units": "1"})
    parameters = {
        "transient_strain": transient_strain,
        "min_blocks": min_blocks,
        "block_tau_factor": tau_factor,
        "weighting": weighting,
    }
    out = xr.Dataset(data)
    out.attrs.update(global_attrs("forcespace flow curves", parameters, None, history))
    out.attrs["block_length_rule"] = (
        f"block length = ceil({tau_factor} * tau_int) samples, tau_int from Sokal's window (c = 6), "
        "error corrected for block-to-block correlation (exponential autocorrelation)"
    )
    out.attrs["averaging"] = f"{weighting}-weighted averages after strain {transient_strain}"
    return out


def read_flowcurve(path) -> xr.Dataset:
    """Open and validate a flowcurve.nc; eta_r may be NaN only where `status` flags the point.

    Variables, dimensions and units: docs/contracts.md "flowcurve.nc".
    """
    required = {name: ("state",) for name in ("phi", "sigma", "status", "jammed", "n_samples")}
    ds = open_dataset(Path(path), required)
    return require_dims(ds, path, {name: ("state",) for name in ("viscosity", "viscosity_err")})


# --------------------------------------------------------------------------- shear_rate_pdf.nc


def build_pdf_dataset(
    sim_paths: Sequence,
    transient_strain: float,
    edges,
    n_boot: int = 1000,
    seed: int = 0,
    tau_factor: float = 5.0,
    weighting: str = default("rheology.pdf_weighting"),
    min_samples: int = default("rheology.pdf_min_samples"),
    history: str = "forcespace shear-rate-pdf",
) -> xr.Dataset:
    """shear_rate_pdf.nc for every run: one entry per state point (`state`), PDFs on `bin`.

    Variables, dimensions and units: docs/contracts.md "shear_rate_pdf.nc".
    """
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
    where the status flags the state).

    Variables, dimensions and units: docs/contracts.md "shear_rate_pdf.nc".
    """
    names = ("phi", "sigma", "status", "skewness", "skewness_err", "excess_kurtosis", "excess_kurtosis_err")
    return require_dims(open_dataset(path), path, {name: ("state",) for name in names})


# --------------------------------------------------------------------------- meanfield.nc


def meanfield_file(variables, levels, s_curve, parameters, history, attrs) -> xr.Dataset:
    """meanfield.nc's dataset: the variables on their coordinates, the global attributes (the
    stage's parameters) and then the fits' attributes `attrs`.

    Variables, dimensions and units: docs/contracts.md "meanfield.nc".
    """
    # the fit's module imports scipy.optimize, which only the meanfield job needs: imported here
    from forcespace.rheology import meanfield as mf

    coords = {
        "parameter": list(mf.PARAMETERS),
        "parameter_b": list(mf.PARAMETERS),
        "phi_level": ("phi_level", levels, {"units": "1"}),
        "sigma_curve": ("sigma_curve", s_curve, {"units": "sigma0"}),
    }
    out = xr.Dataset(variables, coords=coords)
    out.attrs.update(
        global_attrs("forcespace mean-field fit and flow-state diagram", parameters, None, history)
    )
    out.attrs.update(attrs)
    return out


def read_meanfield(path) -> xr.Dataset:
    """meanfield.nc: beta per phi level, phi_C and the beta = 1 onset with errors, the fit status
    (NaN where a fit failed: the fit status says why).

    Variables, dimensions and units: docs/contracts.md "meanfield.nc".
    """
    level = ("phi_level",)
    scalars = ("phi_C", "phi_C_err", "phi_dst_onset", "phi_dst_onset_err")
    variables = {"phi_level": level, "beta": level, "beta_err": level, **{name: () for name in scalars}}
    return require_dims(open_dataset(path, attrs=("fit_status",)), path, variables)
