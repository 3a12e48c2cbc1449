"""The `sim.nc` contract (docs/contracts.md "sim.nc"): one state point of a suspension simulation.

Written by the simulator and by the LF_DEM importer, read by every downstream stage.
Conventions: x is the flow direction, y the gradient direction (LF_DEM's z); `separation` is the
minimum-image vector from i to j (Lees-Edwards); every pair force is the force on i from j;
`gap` is the surface gap h = |r_ij| - a_i - a_j (negative in contact), in a; `body_force` is the
one-body drag on each particle, so that body_force_i + sum_j f_ij = 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np
import xarray as xr

from forcespace.io import (
    ContractError,
    check_ragged,
    global_attrs,
    open_dataset,
    ragged_block,
)
from forcespace.store.segments import HELD, held_in_run, held_snapshots

#: sim-2 adds the attribute `truncated` (in sim-1 files a budget stop also set `jammed` = 1) and the
#: time series `mean_overlap` (LATER_TIMESERIES); sim-3 the time series `kn` (the stiffness in use)
#: and the attributes `kn_initial`, `production_max_overlap`, `production_mean_overlap` and
#: `overlap_above_target` (contact_summary reads them, NaN and 0 in older files and LF_DEM imports)
CONTRACT_VERSION = "sim-3"

#: stop reasons of a run that ran out of its budget: truncated, never jammed
BUDGET_STOPS = ("step budget", "wall-time budget")


def run_flags(attrs) -> tuple[bool, bool]:
    """(jammed, truncated) of a run from its global attributes.

    `jammed` is physics only: the shear rate collapsed. A run stopped by a wall-time or step budget
    is truncated; sim-1 files flagged it jammed too, and their `stop_reason` tells the two apart.

    `attrs` of a sim.nc (docs/contracts.md "sim.nc").
    """
    reason = str(attrs.get("stop_reason", ""))
    truncated = bool(int(attrs.get("truncated", 0))) or reason in BUDGET_STOPS
    jammed = bool(int(attrs.get("jammed", 0))) and reason not in BUDGET_STOPS
    return jammed, truncated


#: time series on `sample`: name -> (units, description)
TIMESERIES = {
    "strain": ("1", "cumulated shear strain"),
    "time": ("1/gammadot0", "time"),
    "shear_rate": ("gammadot0", "shear rate gammadot/gammadot0"),
    "stress_xy": ("sigma0", "total shear stress"),
    "stress_xy_hydro": ("sigma0", "hydrodynamic shear stress (solvent included)"),
    "stress_xy_repulsive": ("sigma0", "repulsive shear stress"),
    "stress_xy_contact": ("sigma0", "contact shear stress"),
    "normal_stress_difference_1": ("sigma0", "N1 = sigma_xx - sigma_yy"),
    "pressure": ("sigma0", "particle pressure -(sigma_xx + sigma_yy)/2"),
    "viscosity": ("eta0", "relative viscosity eta_r"),
    "frictional_fraction": ("1", "fraction of interactions in frictional contact"),
    "max_overlap": ("a", "largest overlap -min(gap)"),
    "mean_overlap": ("a", "mean overlap -gap of the pairs in contact (0 without contacts)"),
    "kn": ("F0/a", "normal spring constant in use (the tuned rule adapts it in the transient)"),
}

#: time series added after sim-1 (sim-2): readers of older files (and of LF_DEM imports, which do
#: not record them) get them as NaN, so that every reader can rely on TIMESERIES
LATER_TIMESERIES = ("mean_overlap", "kn")


def contact_summary(attrs) -> dict:
    """The run's stiffness and production overlaps from its attributes (sim-3; NaN, flag 0, before):
    kn (F0/a; a tuned run's frozen value), production_max_overlap, production_mean_overlap (a) and
    overlap_above_target.

    `attrs` of a sim.nc (docs/contracts.md "sim.nc").
    """
    get = lambda key: float(attrs.get(key, np.nan))  # noqa: E731
    return {
        "kn": get("kn"),
        "production_max_overlap": get("production_max_overlap"),
        "production_mean_overlap": get("production_mean_overlap"),
        "overlap_above_target": int(attrs.get("overlap_above_target", 0)),
    }


def fill_later_timeseries(ds: xr.Dataset) -> xr.Dataset:
    """Add the LATER_TIMESERIES a file lacks, as NaN with a note (in place; returns ds); a file
    before sim-3 ran with one kn throughout, its attribute `kn`.

    The series (sample,) of docs/contracts.md "sim.nc".
    """
    for name in LATER_TIMESERIES:
        if name not in ds.variables:
            units, long_name = TIMESERIES[name]
            fill = float(ds.attrs["kn"]) if name == "kn" and "kn" in ds.attrs else np.nan
            values = np.full(ds.sizes.get("sample", 0), fill)
            ds[name] = xr.Variable(
                ("sample",), values, {"units": units, "long_name": f"{long_name}; not recorded in this file"}
            )
    return ds


#: per-snapshot arrays: name -> (dims after `snapshot`, units)
SNAPSHOT = {
    "snapshot_strain": ((), "1"),
    "box": (("xy",), "a"),
    "lees_edwards_shift": ((), "a"),
    "position": (("particle", "xy"), "a"),
    "body_force": (("particle", "xy"), "F0"),
}

#: per-interaction (ragged) arrays: name -> (dims after `interaction`, units)
INTERACTION = {
    "pair_i": ((), "1"),
    "pair_j": ((), "1"),
    "separation": (("xy",), "a"),
    "gap": ((), "a"),
    "force_lubrication": (("xy",), "F0"),
    "force_repulsive": (("xy",), "F0"),
    "force_contact": (("xy",), "F0"),
    "contact_state": ((), "1"),
}


@dataclass
class Snapshot:
    """One configuration with its forces. Arrays in the units of the contract."""

    strain: float
    box: np.ndarray  # (2,) Lx, Ly
    lees_edwards_shift: float
    position: np.ndarray  # (N, 2)
    body_force: np.ndarray  # (N, 2)
    pair_i: np.ndarray  # (M,)
    pair_j: np.ndarray  # (M,)
    separation: np.ndarray  # (M, 2)
    gap: np.ndarray  # (M,)
    force_lubrication: np.ndarray  # (M, 2)
    force_repulsive: np.ndarray  # (M, 2)
    force_contact: np.ndarray  # (M, 2)
    contact_state: np.ndarray  # (M,)

    @property
    def pair_force(self) -> np.ndarray:
        """Total pairwise force on i from j (F0)."""
        return self.force_lubrication + self.force_repulsive + self.force_contact

    def force_balance_residual(self) -> np.ndarray:
        """body_force + sum of pair forces on each particle, (N, 2); zero in balance."""
        res = self.body_force.copy()
        f = self.pair_force
        np.add.at(res, self.pair_i, f)
        np.add.at(res, self.pair_j, -f)
        return res


def build_sim_dataset(
    timeseries: dict,
    snapshots: list[Snapshot],
    radius: np.ndarray,
    attrs: dict,
    parameters: dict,
    seed: int | None,
    history: str,
    title: str = "forcespace suspension simulation",
) -> xr.Dataset:
    """Assemble a contract-conforming dataset. `attrs` must hold phi, sigma, N and jammed.

    radius (N,) in a, each time series (sample,); variables, dimensions and units: docs/contracts.md "sim.nc".
    """
    for key in ("phi", "sigma", "N", "jammed"):
        if key not in attrs:
            raise ContractError("sim.nc", None, f"attribute {key!r} is missing")
    data = {}
    n_sample = len(timeseries["strain"])
    for name, (units, long_name) in TIMESERIES.items():
        if name not in timeseries:
            if name not in LATER_TIMESERIES:
                raise ContractError("sim.nc", name, "time series is missing")
            long_name = f"{long_name}; not recorded in this file"  # e.g. an LF_DEM import
        values = np.asarray(timeseries.get(name, np.full(n_sample, np.nan)), dtype=float)
        if values.shape != (n_sample,):
            raise ContractError("sim.nc", name, f"has shape {values.shape}, expected ({n_sample},)")
        data[name] = xr.Variable(("sample",), values, {"units": units, "long_name": long_name})
    data["radius"] = xr.Variable(("particle",), np.asarray(radius, float), {"units": "a"})
    for name, (dims, units) in SNAPSHOT.items():
        values = np.array([np.asarray(getattr(s, name.removeprefix("snapshot_")), float) for s in snapshots])
        if not snapshots:
            values = np.zeros((0,) + tuple({"xy": 2, "particle": len(radius)}[d] for d in dims))
        data[name] = xr.Variable(("snapshot",) + dims, values, {"units": units})
    counts = np.array([len(s.pair_i) for s in snapshots], dtype=np.int64)
    data["interaction_count"] = xr.Variable(
        ("snapshot",), counts, {"units": "1", "sample_dimension": "interaction"}
    )
    for name, (dims, units) in INTERACTION.items():
        blocks = [np.asarray(getattr(s, name)) for s in snapshots]
        dtype = np.int32 if name in ("pair_i", "pair_j", "contact_state") else float
        shape = (0,) + (2,) * len(dims)
        values = np.concatenate(blocks).astype(dtype) if blocks else np.zeros(shape, dtype)
        extra = (
            {"flag_values": [0, 1, 2], "flag_meanings": "none sticking sliding"}
            if name == "contact_state"
            else {}
        )
        data[name] = xr.Variable(("interaction",) + dims, values, {"units": units, **extra})
    ds = xr.Dataset(data)
    ds.attrs.update(global_attrs(title, parameters, seed, history))
    ds.attrs["contract"] = CONTRACT_VERSION
    for key, value in attrs.items():
        ds.attrs[key] = int(value) if isinstance(value, (bool, np.bool_)) else value
    return ds


def read_sim(path) -> xr.Dataset:
    """Open and validate a sim.nc; errors name the file and the variable.

    Variables, dimensions and units: docs/contracts.md "sim.nc".
    """
    required = {name: ("sample",) for name in TIMESERIES}
    required.update({name: ("snapshot",) + dims for name, (dims, _) in SNAPSHOT.items()})
    required.update({name: ("interaction",) + dims for name, (dims, _) in INTERACTION.items()})
    required["radius"] = ("particle",)
    required["interaction_count"] = ("snapshot",)
    # time series may hold NaN only where a run was flagged; forces never may
    ds = open_dataset(
        path, {k: v for k, v in required.items() if k not in TIMESERIES}, attrs=("phi", "sigma", "N")
    )
    for name in TIMESERIES:
        if name not in ds.variables and name not in LATER_TIMESERIES:
            raise ContractError(path, name, "is missing")
    fill_later_timeseries(ds)
    check_ragged(ds, path, "interaction_count", "interaction")
    n = ds.sizes["particle"]
    if int(ds.attrs["N"]) != n:
        raise ContractError(path, "radius", f"has {n} particles but attribute N = {ds.attrs['N']}")
    for name in ("pair_i", "pair_j"):
        v = ds[name].values
        if v.size and (v.min() < 0 or v.max() >= n):
            raise ContractError(path, name, f"indices outside [0, {n})")
    return ds


def read_timeseries(path) -> xr.Dataset:
    """The time series and attributes of a sim.nc, without its snapshots (which can be large).

    What the rheology reads of a run; errors name the file and the variable, as `read_sim`'s do.

    Variables, dimensions and units: docs/contracts.md "sim.nc".
    """
    path = Path(path)
    if not path.exists():
        raise ContractError(path, None, "file does not exist")
    try:
        with xr.open_dataset(path, engine="netcdf4") as handle:
            present = [name for name in TIMESERIES if name in handle.variables]
            for name in TIMESERIES:
                if name not in handle.variables and name not in LATER_TIMESERIES:
                    raise ContractError(path, name, "is missing")
            for name in present:
                if handle[name].dims != ("sample",):
                    raise ContractError(path, name, f"has dims {handle[name].dims}, expected ('sample',)")
            for key in ("phi", "sigma", "N"):
                if key not in handle.attrs:
                    raise ContractError(path, None, f"global attribute {key!r} is missing")
            ds = fill_later_timeseries(handle[present].load())
            ds.attrs = dict(handle.attrs)
    except ContractError:
        raise
    except (OSError, ValueError) as err:
        raise ContractError(path, None, f"not a readable netCDF file ({err})") from err
    return ds


def snapshot(ds: xr.Dataset, k: int) -> Snapshot:
    """Snapshot `k` (negative counts from the end) of a sim dataset.

    Its arrays (`Snapshot`): position and body_force (N, 2), the pairs' separation and forces (M, 2), in a and
    F0 (docs/contracts.md "sim.nc").
    """
    names = list(INTERACTION)
    block = ragged_block(ds, "interaction_count", k, names)
    kw = {f.name: None for f in fields(Snapshot)}
    kw.update(block)
    kw["strain"] = float(ds["snapshot_strain"].values[k])
    for name in ("box", "lees_edwards_shift", "position", "body_force"):
        kw[name] = ds[name].values[k]
    kw["lees_edwards_shift"] = float(kw["lees_edwards_shift"])
    return Snapshot(**kw)


def n_snapshots(ds: xr.Dataset) -> int:
    """Number of snapshots of a sim dataset: the length of its dimension `snapshot` (docs/contracts.md
    "sim.nc")."""
    return int(ds.sizes["snapshot"])


#: the attributes of a segment file that describe the segment, not the run (a joined run has none)
SEGMENT_ATTRS = (
    "segment_start_strain",
    "segment_end_strain",
    "segment_samples_before",
    "segment_snapshots_before",
    "segment_end_snapshot",
    "segment_carried",
)


def join_segments(segments: list[xr.Dataset], paths=None) -> xr.Dataset:
    """One run from its strain segments in order (each a sim dataset of its own samples and
    snapshots, forcespace.simulate.run): the time series and snapshots end to end, the run's
    attributes from the last segment (they describe the run up to its end). A segment's closing
    snapshot is left out when the next segment computed on: that one takes it again at its first
    step, as one run to the total strain does. Equals, value for value, that run's sim.nc.

    Each segment and the run: docs/contracts.md "sim.nc".
    """
    paths = list(paths) if paths is not None else [f"segment {k}" for k in range(len(segments))]
    if not segments:
        raise ContractError("sim.nc", None, "no segments to join")
    samples, snapshots = 0, 0
    for k, (ds, path) in enumerate(zip(segments, paths, strict=True)):
        if k and not int(ds.attrs.get("segment_carried", 0)):
            expected = (int(ds.attrs["segment_samples_before"]), int(ds.attrs["segment_snapshots_before"]))
            if expected != (samples, snapshots):
                raise ContractError(
                    path, None, f"continues a run of {expected[0]} samples and {expected[1]} snapshots, "
                    f"but the segments before it hold {samples} and {snapshots}: not the next segment",
                )  # fmt: skip
        samples += ds.sizes["sample"]
        # a stored segment (forcespace.store.segments) holds its snapshots as reductions only
        snapshots += ds.sizes["snapshot"] + held_snapshots(ds) - int(ds.attrs.get("segment_end_snapshot", 0))
    parts = []
    for k, ds in enumerate(segments):
        following = segments[k + 1] if k + 1 < len(segments) else None
        continued = following is not None and not int(following.attrs.get("segment_carried", 0))
        if continued and int(ds.attrs.get("segment_end_snapshot", 0)):
            n = ds.sizes["snapshot"] - 1
            kept = int(ds["interaction_count"].values[:n].sum())
            ds = ds.isel(snapshot=slice(0, n), interaction=slice(0, kept))
        parts.append(ds)
    last = segments[-1]
    data = {}
    for name, var in last.variables.items():
        if name in last.dims:
            continue
        dim = var.dims[0] if var.dims else None
        if dim in ("sample", "snapshot", "interaction"):
            values = np.concatenate([part[name].values for part in parts])
            data[name] = xr.Variable(var.dims, values.astype(var.dtype), var.attrs)
        else:
            data[name] = xr.Variable(var.dims, var.values, var.attrs)
    out = xr.Dataset(data)
    out.attrs.update({k: v for k, v in last.attrs.items() if k not in SEGMENT_ATTRS})
    out.attrs["segments"] = len(segments)
    if held_in_run(segments):
        out.attrs[HELD] = held_in_run(segments)
    return out


def read_run(paths) -> xr.Dataset:
    """A run from its segment files (each validated by read_sim), joined (`join_segments`).

    The segments and the run: docs/contracts.md "sim.nc".
    """
    paths = [str(p) for p in paths]
    segments = [read_sim(p) for p in paths]
    try:
        return join_segments(segments, paths)
    finally:
        for ds in segments:
            ds.close()


def segment_ends(strain: float, segment_strain: float) -> list[float]:
    """The end strain of each segment of a run to `strain` in segments of `segment_strain`: the
    multiples of it below `strain`, then `strain` (rounded to 1e-12, so that 3 x 0.1 ends at 0.3).

    Strains are dimensionless; returns (segments,) end strains as a list.
    """
    if not (strain > 0 and segment_strain > 0):
        raise ValueError(f"strain {strain} and segment_strain {segment_strain} must be positive")
    count = max(1, math.ceil(strain / segment_strain - 1e-9))
    return [round(min((k + 1) * segment_strain, strain), 12) for k in range(count)]


#: what segment k + 1 reads of segment k's end state beyond its positions (simulate.checkpoint)
CONTINUATION_STATE = ("ckpt_spring", "ckpt_pair_i", "ckpt_pair_j", "ckpt_na_disp")


def rerun_blocker(results, key: str, ends: list[float]) -> str | None:
    """Why the segments planned for run `key` (end strains `ends`) cannot run from what `results`
    holds, or None. A segment reruns when its stored end strain differs from the planned one (a
    strain below the stored run's, or another segment length), and a missing one runs; either
    continues from the segment before's end state, which must hold the whole state
    (CONTINUATION_STATE). The study store keeps it whole only where a continuation starts (the last
    full segment): a study imported from the store can grow but cannot be cut. Reads headers only.

    `results` is a results folder whose sim/seg{k}/{key}.nc are the segments (docs/contracts.md
    "sim.nc"); ends (segments,) are dimensionless strains.
    """
    import netCDF4

    results = Path(results)
    for k, end in enumerate(ends):
        segment = results / f"sim/seg{k}/{key}.nc"
        if segment.is_file():
            with netCDF4.Dataset(segment) as ds:
                stored = float(getattr(ds, "segment_end_strain", end))
            if abs(stored - end) < 1e-9:
                continue
            why = f"segment {k} (stored to strain {stored:g}) would rerun to {end:g}"
        else:
            why = f"segment {k} would run to {end:g}"
        if k == 0:
            return None  # the run's start: no end state read
        previous = results / f"sim/seg{k - 1}/{key}.end.nc"
        if not previous.is_file():
            return None  # segment k - 1 runs first, and keeps its whole end state
        with netCDF4.Dataset(previous) as ds:
            missing = [name for name in CONTINUATION_STATE if name not in ds.variables]
        if not missing:
            return None
        return (
            f"run {key}: {why} from {previous}, an end state without {', '.join(missing)} (the study "
            "store keeps the whole state only where a continuation starts); ask for a strain from "
            "the stored run's end on, with the stored segment length"
        )
    return None
