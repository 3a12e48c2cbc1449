"""A segment's per-snapshot reductions as the store keeps them (store-3): what the claims, the
figures and the run's job read, in its compact form.

- clusters/seg{k} (kind curves): per snapshot N_c(s) on the grids (integers), dN_c/ds* at the
  file's smoothing (float32), the sum of the real-space MST lengths (`clusters.dataset.as_curves`);
  the mean curves over the segment's snapshots are not kept but made again on import from those.
  The claims read per-snapshot N_c(s), dN_c/ds* and the mean MST length, nothing else of the MST.
  Real-space dN_c/ds is read by its mean curve only (store-3): kept as the mean and the sum of
  squared deviations over the segment's snapshots but its closing one, and that closing one (float32
  as dN_c/ds* is; a run's join keeps a segment's snapshots but its closing one, or all of them).
- coarse/seg{k} (kind counts): every pair and point count per l_bin, without the kept vertices,
  which only Fig. 8 draws (its run keeps them, kind whole); g*, V* and the fit read the counts.
- a step-up start that is not also its run's continuation start (kind start_state): what a step-up
  start reads of it (`simulate.initial_file.read_end_state`), its radii, positions and box with
  every attribute; the time series and the solver's state that a continuation of its own run would
  read are another end state's.
"""

from __future__ import annotations

import json

import numpy as np
import xarray as xr

from forcespace.clusters.dataset import (
    CLOSING,
    HEAD_M2,
    HEAD_MEAN,
    REAL_DERIVATIVE,
    mean_curve,
    moments,
    real_curve_means,
    real_moments,
)

#: the mean curves of a clusters.nc, made again from its per-snapshot curves on import
MEAN_CURVES = {space: [f"n_clusters_{space}", f"dn_clusters_{space}_ds"] for space in ("real", "force")}


def curves_of(ds: xr.Dataset) -> xr.Dataset:
    """A segment's clusters.nc as the store keeps it: its snapshots as curves, no mean curves. `ds` as
    docs/contracts.md "clusters.nc" gives it; N_c(s) of each snapshot on its grid of s (in a, or in h* in
    force space); the kind `curves` of the store."""
    from forcespace.clusters.dataset import CURVE_DERIVATIVE, as_curves, snapshot_grid_curves

    out = as_curves(ds)
    names = [f"{name}{e}" for names in MEAN_CURVES.values() for name in names for e in ("", "_err")]
    attrs = {name: {k: _plain(v) for k, v in out[name].attrs.items()} for name in names}
    out = out.drop_vars(names)
    if REAL_DERIVATIVE in out:
        deriv = snapshot_grid_curves(ds, "real")[1].astype(float)  # the file's own, not float32
        attrs[REAL_DERIVATIVE] = {k: _plain(v) for k, v in out[REAL_DERIVATIVE].attrs.items()}
        out = out.drop_vars(REAL_DERIVATIVE)
        k, mean, m2 = moments(deriv[:-1])
        closing = deriv[-1] if len(deriv) else np.full(out.sizes["s_real"], np.nan)
        # at the precision the store keeps every dN_c/ds in (float32): a mean curve of one sign
        # comes back within its rounding; the standard error, read by no claim, within the
        # rounding of the deviations' squares
        units = attrs[REAL_DERIVATIVE]["units"]
        for name, values, unit in (
            (HEAD_MEAN, mean, units),
            (HEAD_M2, m2, f"({units})^2"),
            (CLOSING, closing, units),
        ):
            out[name] = ("s_real", values.astype(CURVE_DERIVATIVE), {"units": unit})
    out.attrs[MEAN_ATTRS] = json.dumps(attrs, sort_keys=True)  # given back to the curves on import
    return out


#: the attribute of a stored clusters.nc that holds its mean curves' attributes (JSON)
MEAN_ATTRS = "store_mean_curve_attrs"


def _plain(value):
    return value.item() if hasattr(value, "item") else value


def with_mean_curves(ds: xr.Dataset) -> xr.Dataset:
    """A stored segment's clusters.nc with its mean curves made again from its snapshots' curves
    (`clusters.counts.curve_means`, the mean and standard error over snapshots). The mean curves as
    docs/contracts.md "clusters.nc" gives them (N_c dimensionless, s in a or h*)."""
    from forcespace.clusters.counts import curve_means
    from forcespace.clusters.dataset import snapshot_grid_curves

    out = ds.copy()
    attrs = json.loads(out.attrs.pop(MEAN_ATTRS, "{}"))
    for space, (n_name, d_name) in MEAN_CURVES.items():
        grid = f"s_{space}"
        if space == "real" and HEAD_MEAN in ds:  # store-3: dN_c/ds from its moments
            means = real_curve_means(ds, mean_curve(*real_moments(ds, ds.sizes["snapshot"])))
        else:
            means = curve_means(*(a.astype(float) for a in snapshot_grid_curves(ds, space)))
        for name, key in ((n_name, "n_clusters"), (d_name, "dn_ds")):
            if name == d_name and space == "real" and HEAD_MEAN in ds:  # a segment stored again
                units = attrs.get(REAL_DERIVATIVE, {}).get("units") or ds[HEAD_MEAN].attrs["units"]
            else:
                units = ds[f"{name}_snapshot"].attrs["units"]
            for e in ("", "_err"):
                out[f"{name}{e}"] = (grid, means[f"{key}{e}"], attrs.get(f"{name}{e}", {"units": units}))
    return out


def counts_of(ds: xr.Dataset) -> xr.Dataset:
    """A segment's coarse_segment.nc as the store keeps it: every count, no kept vertices. `ds` as
    docs/contracts.md "coarse_segment.nc" gives it; the dimension `point` emptied."""
    from forcespace.potential.dataset import HELD_POINTS

    out = ds.isel(point=slice(0, 0)).copy()
    for var in out.variables.values():
        var.encoding = {}
    out.attrs[HELD_POINTS] = 1
    return out


#: what a step-up start reads of the lower stress's end state (simulate.initial_file.read_end_state)
START_STATE = ("radius", "ckpt_position", "ckpt_box")


def start_state_of(ds: xr.Dataset) -> xr.Dataset:
    """An end state as the store keeps it when it is read only as a step-up start: START_STATE and
    the attributes. `ds` as docs/contracts.md "sim.nc" gives it; START_STATE: radius (particle,) and
    ckpt_position (particle, xy) and ckpt_box (xy,) in a."""
    out = ds[list(START_STATE)].copy()
    for var in out.variables.values():
        var.encoding = {}
    return out
