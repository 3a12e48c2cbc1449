"""Flow curves: time averages of every run after its transient, collected into flowcurve.nc.

One entry per state point (dimension `state`, sorted by phi then sigma): eta_r = (sigma/sigma0) /
<gammadot/gammadot0> with the time average of the shear rate (stress control: the time average of the
instantaneous viscosity differs from it by the fluctuations of 1/gammadot), computed exactly from the
strain and time columns as total strain / total time; N1, pressure, frictional fraction and the
measured shear stress, each with a block-averaged standard error. One block length per run, the
longest any of its averaged quantities needs, is stated with the autocorrelation time.

Runs flagged `jammed`, with fewer than `min_blocks` blocks after the transient, or with non-finite
samples are kept but flagged in `status` (a bit mask); the mean-field fit leaves them out. A run
stopped by a wall-time or step budget is `truncated`: its averages use the strain it has, with the
block errors that strain gives, and it is fitted like any other run when it has enough blocks. The
one state of every point is `run_state` (flowing, jammed, truncated, too few samples, non-finite;
docs/contracts.md).
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from forcespace.errors import ContractError
from forcespace.rheology.averages import (
    block_average,
    block_length_for,
    integrated_autocorrelation_time,
    sample_weights,
)
from forcespace.schema import default
from forcespace.simulate.dataset import contact_summary, run_flags
from forcespace.statepoint import state_key

#: time series averaged per run: name in sim.nc -> (units, long name)
AVERAGED = {
    "shear_rate": ("gammadot0", "time-averaged shear rate"),
    "stress_xy": ("sigma0", "time-averaged measured shear stress"),
    "normal_stress_difference_1": ("sigma0", "time-averaged first normal stress difference N1"),
    "pressure": ("sigma0", "time-averaged particle pressure"),
    "frictional_fraction": ("1", "time-averaged fraction of frictional contacts"),
}

STATUS_OK, STATUS_JAMMED, STATUS_FEW_SAMPLES, STATUS_NONFINITE, STATUS_TRUNCATED = 0, 1, 2, 4, 8
#: the production's largest overlap exceeds the contact model's target (sim.nc overlap_above_target):
#: a flag beside the run state, which it leaves as it is
STATUS_OVERLAP = 16
STATUS_MASKS = [1, 2, 4, 8, 16]
STATUS_MEANINGS = "jammed too_few_samples non_finite_samples truncated overlap_above_target"

#: the run's contact stiffness and production overlaps, copied from sim.nc: name -> (units, long name)
CONTACT = {
    "kn": ("F0/a", "normal spring constant of the production part (tuned: the frozen value)"),
    "production_max_overlap": ("a", "largest overlap after the simulation's transient"),
    "production_mean_overlap": ("a", "mean overlap of the pairs in contact after the simulation's transient"),
}

#: the one state of a point, from its status bits in this order of precedence
RUN_STATES = ("flowing", "jammed", "truncated", "too_few_samples", "non_finite")
RUN_STATE_MEANINGS = " ".join(RUN_STATES)


def run_state(status: int) -> int:
    """Index into RUN_STATES of a status bit mask: jammed, then non-finite, too few samples and
    truncated (a truncated run with enough samples is still fitted, and says it was cut short).

    `status` is one entry of flowcurve.nc's status (state,), dimensionless; returns an int.
    """
    if status & STATUS_JAMMED:
        return RUN_STATES.index("jammed")
    if status & STATUS_NONFINITE:
        return RUN_STATES.index("non_finite")
    if status & STATUS_FEW_SAMPLES:
        return RUN_STATES.index("too_few_samples")
    if status & STATUS_TRUNCATED:
        return RUN_STATES.index("truncated")
    return RUN_STATES.index("flowing")


def run_state_variable(status) -> tuple:
    """The `run_state[state]` variable (dims, values, attrs) of a sequence of status bit masks.

    status (state,) ints; the values are (state,) int8, units "1" (dimensionless).
    """
    values = np.array([run_state(int(v)) for v in status], dtype=np.int8)
    attrs = {
        "units": "1",
        "flag_values": list(range(len(RUN_STATES))),
        "flag_meanings": RUN_STATE_MEANINGS,
        "long_name": "state of the run: one label per point",
    }
    return ("state",), values, attrs


def sampled_series(ds: xr.Dataset, transient_strain: float, path="sim.nc") -> dict:
    """Time series of one run after `transient_strain`, with the time weight of each sample.

    `ds` is a sim.nc (docs/contracts.md "sim.nc"); transient_strain dimensionless. Returns arrays (n,) of the
    kept samples: the AVERAGED series in their sim.nc units (shear rate gammadot0, stresses sigma0, frictional
    fraction dimensionless), strain dimensionless and time in 1/gammadot0.
    """
    if not transient_strain >= 0:
        raise ContractError(path, "strain", f"transient_strain must be >= 0, got {transient_strain}")
    strain = ds["strain"].values
    keep = strain > transient_strain
    out = {name: ds[name].values[keep].astype(float) for name in AVERAGED}
    out["strain"] = strain[keep]
    out["time"] = ds["time"].values[keep].astype(float)
    return out


def state_point(attrs, path="sim.nc") -> tuple[float, float]:
    """(phi, sigma) of a run's attributes, checked, as its state key (forcespace.statepoint: a
    step-up run's phi carries round-off that must not split its phi level).

    `attrs` of a sim.nc (docs/contracts.md "sim.nc"): phi dimensionless, sigma in sigma0.
    """
    phi, sigma = float(attrs["phi"]), float(attrs["sigma"])
    if not (0 < phi < 1 and sigma > 0 and math.isfinite(sigma)):
        raise ContractError(path, None, f"attributes phi = {phi!r}, sigma = {sigma!r} are not a state point")
    return state_key(phi, sigma)


def state_point_averages(
    ds: xr.Dataset,
    transient_strain: float,
    min_blocks: int = default("rheology.min_blocks"),
    tau_factor: float = 5.0,
    weighting: str = default("rheology.weighting"),
    path="sim.nc",
) -> dict:
    """Averages with errors of one run; `status` flags runs the fit must not use.

    `weighting` = "time" weights each sample by the time it stands for (`sample_weights`: true time
    averages), "sample" weights them equally (strain averages when samples are equally spaced in strain).

    `ds` is a sim.nc (docs/contracts.md "sim.nc"); returns one row of flowcurve.nc as a dict, each
    value in its unit there (docs/contracts.md "flowcurve.nc"): floats, with ints for the status and
    the counts and a string for the stop reason.
    """
    if weighting not in ("time", "sample"):
        raise ContractError(path, None, f"weighting must be 'time' or 'sample', got {weighting!r}")
    phi, sigma = state_point(ds.attrs, path)
    series = sampled_series(ds, transient_strain, path)
    n = len(series["strain"])
    jammed, truncated = run_flags(ds.attrs)
    status = (STATUS_JAMMED if jammed else STATUS_OK) | (STATUS_TRUNCATED if truncated else STATUS_OK)
    out = {"phi": phi, "sigma": sigma, "n_samples": n, "status": status}
    out["stop_reason"] = str(ds.attrs.get("stop_reason", ""))
    contact = contact_summary(ds.attrs)
    out.update({name: contact[name] for name in CONTACT})
    out["status"] |= STATUS_OVERLAP if contact["overlap_above_target"] else STATUS_OK
    out["sampled_strain"] = float(series["strain"][-1] - series["strain"][0]) if n > 1 else 0.0
    finite = n > 0 and all(np.all(np.isfinite(series[k])) for k in (*AVERAGED, "time"))
    nan_result = {name: math.nan for name in AVERAGED} | {f"{name}_err": math.nan for name in AVERAGED}
    if not finite:  # nothing to average: no samples after the transient, or NaN/inf among them
        out["status"] |= STATUS_NONFINITE if n > 0 else STATUS_FEW_SAMPLES
        empty = {
            "block_length": 0,
            "n_blocks": 0,
            "tau_int": math.nan,
            "block_strain": 0.0,
            "weighting_rule": "",
        }
        return out | nan_result | empty
    weights, rule = sample_weights(series["strain"], series["time"], series["shear_rate"])
    if weighting == "sample" or weights.sum() <= 0:
        weights, rule = np.ones(n), "equal"
    out["weighting_rule"] = rule
    tau = max(integrated_autocorrelation_time(series[name]) for name in AVERAGED)
    b = block_length_for(tau, tau_factor)
    for name in AVERAGED:
        avg = block_average(series[name], weights, block_length=b)
        out[name], out[f"{name}_err"] = avg.mean, avg.err
    d_strain, d_time = np.diff(series["strain"]), np.diff(series["time"])
    if weighting == "time" and n > 2 and np.all(d_time > 0) and np.all(d_strain >= 0):
        # <gammadot>_t is exactly strain gained / time taken, however the samples are spaced and whatever
        # gammadot did between them: average the interval rates d_strain/d_time with weights d_time
        avg = block_average(d_strain / d_time, d_time, block_length=b)
        out["shear_rate"], out["shear_rate_err"] = avg.mean, avg.err
        out["weighting_rule"] += "; shear rate from strain and time increments"
    nb = n // b
    if nb < min_blocks:
        out["status"] |= STATUS_FEW_SAMPLES
    out.update(block_length=b, n_blocks=nb, tau_int=tau)
    out["block_strain"] = out["sampled_strain"] * b / n if n else 0.0
    return out
