"""The potential stage's files, contracts in docs/contracts.md: coarse.nc (`build_coarse_dataset`,
`read_coarse`), a segment's coarse_segment.nc (`build_segment_dataset`, `read_segment`) and
potential.nc (`build_potential_dataset`, `write_potential`, `read_potential`), and the height
vertices of a tiles.nc or coarse.nc as the stage reads them (`read_points`). The coarse-graining
is `forcespace.potential.coarse`, the segments' reductions `forcespace.potential.segments`, the fit
`forcespace.potential.fit`; another stage (md, the claims) reads potential.nc through
`read_potential` alone.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

import numpy as np
import xarray as xr

from forcespace import fitstatus
from forcespace.errors import ContractError
from forcespace.io import check_ragged, global_attrs, open_dataset, ragged_offsets, write_dataset
from forcespace.potential.model import MODEL
from forcespace.store.segments import segment_attrs
from forcespace.units import HEIGHT_UNIT

if TYPE_CHECKING:
    from forcespace.potential.fit import FitResult

# --------------------------------------------------------------------------- coarse.nc


def read_points(path, count_var: str = "vertex_count", sample_dim: str = "vertex"):
    """(dataset, list of (n_k, 2) heights, (S, 2, 2) lattices) from tiles.nc or coarse.nc.

    Heights and lattices in h* (docs/contracts.md "tiles.nc", docs/contracts.md "coarse.nc").
    """
    ds = open_dataset(
        path,
        {
            count_var: ("snapshot",),
            "height": (sample_dim, "xy"),
            "lattice": ("snapshot", "lattice_vector", "xy"),
            "snapshot_strain": ("snapshot",),
        },
        attrs=("phi", "sigma"),
    )
    check_ragged(ds, path, count_var, sample_dim)
    lattices = ds["lattice"].values.astype(float)
    areas = np.abs(np.linalg.det(lattices)) if len(lattices) else np.zeros(0)
    bad = np.flatnonzero(~(areas > 0))
    if bad.size:
        k = int(bad[0])
        raise ContractError(path, "lattice", f"snapshot {k} has a degenerate cell {lattices[k].tolist()}")
    offsets = ragged_offsets(ds[count_var].values)
    height = ds["height"].values.astype(float)
    points = [height[offsets[k] : offsets[k + 1]] for k in range(len(offsets) - 1)]
    return ds, points, lattices


def read_coarse(path):
    """(dataset, list of (n_k, 2) kept heights, (S, 2, 2) lattices) of a coarse.nc (docs/contracts.md
    "coarse.nc"), in h*; the l_bin attribute checked."""
    ds, points, lattices = read_points(path, "point_count", "point")
    if "l_bin" not in ds.attrs:
        raise ContractError(path, None, "global attribute 'l_bin' is missing")
    return ds, points, lattices


def build_coarse_dataset(kept, points, lattices, strains, l_bin, attrs, parameters, seed, history):
    """coarse.nc: the kept heights per snapshot (ragged `point`) and their source indices.

    Variables, dimensions and units: docs/contracts.md "coarse.nc".
    """
    counts = np.array([len(k) for k in kept], dtype=np.int64)
    height = (
        np.concatenate([p[k] for p, k in zip(points, kept, strict=True)]) if len(kept) else np.zeros((0, 2))
    )
    source = np.concatenate(kept) if len(kept) else np.zeros(0, np.int64)
    ds = xr.Dataset(
        {
            "point_count": (
                "snapshot",
                counts,
                {
                    "units": "1",
                    "sample_dimension": "point",
                    "long_name": "coarse-grained vertices per snapshot",
                },
            ),
            "height": (
                ("point", "xy"),
                height.reshape(-1, 2),
                {"units": HEIGHT_UNIT, "long_name": "height h* of the kept vertices (as in tiles.nc)"},
            ),
            "source_vertex": (
                "point",
                source.astype(np.int64),
                {"units": "1", "long_name": "index of the kept vertex within its snapshot of tiles.nc"},
            ),
            "lattice": (
                ("snapshot", "lattice_vector", "xy"),
                np.asarray(lattices, float).reshape(-1, 2, 2),
                {"units": HEIGHT_UNIT, "long_name": "periodic cell vectors of the tiling (rows)"},
            ),
            "snapshot_strain": ("snapshot", np.asarray(strains, float), {"units": "1"}),
        }
    )
    ds.attrs.update(global_attrs("forcespace coarse-grained height vertices", parameters, seed, history))
    ds.attrs.update({k: v for k, v in attrs.items()})
    ds.attrs["l_bin"] = float(l_bin)
    ds.attrs["l_bin_units"] = HEIGHT_UNIT
    return ds


# --------------------------------------------------------------------------- coarse_segment.nc

CONTRACT = "coarse-segment-1"
#: the settings a segment's counts were made with: the run's job refuses segments that differ
SETTINGS = ("seed", "h_max", "n_bins", "null_seed", "null_realizations")
#: a segment whose kept vertices the study store did not keep (their counts it did): g*, V* and
#: the fit need the counts only; the run's coarse.nc then holds the other segments' snapshots
HELD_POINTS = "store_held_points"


def build_segment_dataset(ds, points, lattices, l_bins, pairs_raw, per_l, settings, tiles, history, t0):
    """coarse_segment.nc (`forcespace.potential.segments.segment_reductions`): of the segment's
    tiles.nc `ds` (read from `tiles`) the heights `points` and cells `lattices` per snapshot,
    the pair counts `pairs_raw` [snapshot, h] of all vertices, and per l_bin of `l_bins` a pair
    (kept indices per snapshot, `pipeline.SnapshotCounts`) in `per_l`; `settings` are SETTINGS'
    values, `t0` the perf_counter when the work began (attribute seconds).

    Variables, dimensions and units: docs/contracts.md "coarse_segment.nc".
    """
    n_snap, n_l, n_r = len(points), len(l_bins), int(settings["null_realizations"])
    n_bins = int(settings["n_bins"])

    def stack(name, shape):
        if not n_snap:
            return np.zeros((0, n_l, *shape), np.int64)
        return np.stack([getattr(c, name) for _, c in per_l], axis=1).reshape(n_snap, n_l, *shape)

    # kept vertices ragged by (snapshot, l_bin), snapshot-major, so that a snapshot's rows are one block
    order = [(k, j) for k in range(n_snap) for j in range(n_l)]
    source = [per_l[j][0][k] for k, j in order]
    height = np.concatenate([points[k][per_l[j][0][k]] for k, j in order]) if order else np.zeros((0, 2))
    out = xr.Dataset(
        {
            "snapshot_strain": ("snapshot", ds["snapshot_strain"].values.astype(float), {"units": "1"}),
            "lattice": (
                ("snapshot", "lattice_vector", "xy"),
                np.asarray(lattices, float).reshape(-1, 2, 2),
                {"units": HEIGHT_UNIT, "long_name": "periodic cell vectors of the tiling (rows)"},
            ),
            "vertex_count": ("snapshot", np.array([len(p) for p in points], np.int64), {"units": "1"}),
            "pairs_raw": (
                ("snapshot", "h"),
                pairs_raw.astype(np.int32),
                {"units": "1", "long_name": "pairs per bin of g*(h) of all vertices"},
            ),
            "point_count": (
                ("snapshot", "l_bin"),
                np.array([len(i) for i in source], np.int64).reshape(n_snap, n_l),
                {
                    "units": "1",
                    "sample_dimension": "point",
                    "long_name": "kept vertices per snapshot and l_bin",
                },
            ),
            "height": (("point", "xy"), height.reshape(-1, 2), {"units": HEIGHT_UNIT}),
            "source_vertex": (
                "point",
                np.concatenate(source).astype(np.int32) if source else np.zeros(0, np.int32),
                {"units": "1", "long_name": "index of the kept vertex within its snapshot of tiles.nc"},
            ),
            "pairs": (
                ("snapshot", "l_bin", "h"),
                stack("pairs", (n_bins,)).astype(np.int32),
                {"units": "1", "long_name": "pairs per bin of g*(h) of the kept vertices"},
            ),
            "pairs_null": (
                ("snapshot", "l_bin", "h"),
                stack("pairs_null", (n_bins,)).astype(np.int32),
                {"units": "1", "long_name": "pairs per bin of the null model, summed over its realizations"},
            ),
            "null_size": (
                ("snapshot", "l_bin", "realization"),
                stack("sizes_null", (n_r,)).astype(np.int32),
                {"units": "1", "long_name": "points of each realization of the null model"},
            ),
        },
        coords={"l_bin": ("l_bin", np.asarray(l_bins, float), {"units": HEIGHT_UNIT})},
    )
    parameters = {"tiles": str(tiles), "l_bin": list(map(float, l_bins)), **settings}
    title = "forcespace per-snapshot reductions of the potential stage"
    out.attrs.update(global_attrs(title, parameters, settings["seed"], history))
    out.attrs.update({k: ds.attrs[k] for k in ("phi", "sigma", "N", "height_scale") if k in ds.attrs})
    out.attrs.update(settings, contract=CONTRACT, source=str(tiles), seconds=time.perf_counter() - t0)
    out.attrs.update(segment_attrs(ds.attrs))
    return out


def read_segment(path) -> xr.Dataset:
    """Open and validate a coarse_segment.nc; errors name the file and the variable.

    Variables, dimensions and units: docs/contracts.md "coarse_segment.nc".
    """
    required = {
        "snapshot_strain": ("snapshot",),
        "lattice": ("snapshot", "lattice_vector", "xy"),
        "vertex_count": ("snapshot",),
        "pairs_raw": ("snapshot", "h"),
        "point_count": ("snapshot", "l_bin"),
        "height": ("point", "xy"),
        "pairs": ("snapshot", "l_bin", "h"),
        "pairs_null": ("snapshot", "l_bin", "h"),
        "null_size": ("snapshot", "l_bin", "realization"),
    }
    ds = open_dataset(path, required, attrs=("phi", "sigma", "N", "contract", *SETTINGS))
    if ds.attrs["contract"] != CONTRACT:
        raise ContractError(path, None, f"attribute contract is {ds.attrs['contract']!r}, not {CONTRACT!r}")
    held = int(ds.attrs.get(HELD_POINTS, 0))
    if held and ds.sizes.get("point", 0):
        raise ContractError(path, "height", f"holds points, but attribute {HELD_POINTS} says the store does")
    if not held and int(ds["point_count"].values.sum()) != ds.sizes.get("point", 0):
        raise ContractError(
            path, "point_count", f"sums to {int(ds['point_count'].values.sum())}, not the points"
        )
    return ds


# --------------------------------------------------------------------------- potential.nc


def v_from_g(g, g_err):
    """V* = -ln g* and its error g_err / g (first order); NaN where g <= 0.

    g and g_err of any shape, e.g. (h,), dimensionless; returns V* and its error of that shape, dimensionless.
    """
    g = np.asarray(g, dtype=float)
    g_err = np.asarray(g_err, dtype=float)
    ok = g > 0
    V = np.full(g.shape, np.nan)
    V_err = np.full(g.shape, np.nan)
    V[ok] = -np.log(g[ok])
    V_err[ok] = g_err[ok] / g[ok]
    return V, V_err


#: long_name of fit_parameters
FORMULA = f"V = {MODEL.formula}"


def _var(dims, values, units, long_name, **attrs):
    return (dims, np.asarray(values, dtype=float), {"units": units, "long_name": long_name, **attrs})


def build_potential_dataset(
    h,
    g,
    g_err,
    g_raw,
    g_raw_err,
    fit: FitResult,
    fourier: dict,
    attrs: dict,
    parameters: dict,
    seed,
    history: str,
    pair_counts=None,
    pair_counts_raw=None,
    x_scaled=None,
    full_fit: FitResult | None = None,
) -> xr.Dataset:
    """Assemble potential.nc. `fourier` is the dict of `forcespace.potential.fourier.analyse`; the scaled fit
    V/eps is tabulated on x = h/s (`x_scaled`, default 0.85 to 4).

    Variables, dimensions and units: docs/contracts.md "potential.nc".
    """
    V, V_err = v_from_g(g, g_err)
    x_scaled = np.linspace(0.85, 4.0, 316) if x_scaled is None else np.asarray(x_scaled, dtype=float)
    hv = {"units": HEIGHT_UNIT, "long_name": "height-vertex separation h*"}
    inv, area = f"1/({HEIGHT_UNIT})", f"({HEIGHT_UNIT})^2"
    coef = f"({HEIGHT_UNIT})^(2+power)"
    f = fourier
    data = {
        "g": _var("h", g, "1", "g*(h) of the coarse-grained vertices"),
        "g_err": _var("h", g_err, "1", "bootstrap (over snapshots) standard error of g"),
        "V": _var("h", V, "1", "V*(h) = -ln g*(h)", comment="NaN where g = 0"),
        "V_err": _var("h", V_err, "1", "standard error of V (g_err / g)", comment="NaN where g = 0"),
        "g_raw": _var("h", g_raw, "1", "g*(h) of all height vertices (not coarse-grained)"),
        "g_raw_err": _var("h", g_raw_err, "1", "bootstrap standard error of g_raw"),
        "V_fit": _var("h", MODEL.V(h, *fit.params), "1", "fitted V(h), the model of attribute fit_model"),
        "fit_parameters": _var(
            "parameter", fit.params, "mixed", FORMULA, parameter_units=str(MODEL.unit_map)
        ),
        "fit_parameters_err": _var("parameter", fit.errors, "mixed", "standard errors of fit_parameters"),
        "fit_covariance": _var(("parameter", "parameter_b"), fit.covariance, "mixed", "fit covariance"),
        "V_q": _var("q", f["V_q"], area, "2D radial transform 2 pi int h V(h) J0(q h) dh of the fit"),
        "V_q_err": _var("q", f["V_q_err"], area, "error of V_q propagated from the fit covariance"),
        "lowq_coefficients": _var("power", f["lowq"], coef, "c0 + c2 q^2 + c4 q^4 fitted at low q"),
        "lowq_coefficients_err": _var("power", f["lowq_err"], coef, "propagated from the fit covariance"),
        "lowq_moments": _var("power", f["moments"], coef, "moment values 2 pi M1, -(pi/2) M3, (pi/32) M5"),
        "lowq_stability": _var(("lowq_range", "power"), f["stability"], coef, "low-q fit, other q ranges"),
        "lowq_range_q_max": _var("lowq_range", f["stability_q_max"], inv, "upper q of each low-q fit range"),
        "q_min": _var((), f["q_min"], inv, "q at the minimum of V_q"),
        "q_min_err": _var((), f["q_min_err"], inv, "error of q_min propagated from the fit covariance"),
        "V_scaled": _var("x", MODEL.scaled(x_scaled, fit.params), "1", "scaled fit V(x s) / eps"),
    }
    if full_fit is not None:  # the LJ + Gaussian fit beside the chosen model: the bump's amplitude
        data["full_fit_parameters"] = _var("parameter", full_fit.params, "mixed", FORMULA)
        data["full_fit_parameters_err"] = _var("parameter", full_fit.errors, "mixed", "standard errors")
    if pair_counts is not None:
        data["pair_count"] = (
            "h",
            np.asarray(pair_counts, np.int64),
            {"units": "1", "long_name": "unordered pairs per bin, all snapshots"},
        )
    if pair_counts_raw is not None:
        data["pair_count_raw"] = ("h", np.asarray(pair_counts_raw, np.int64), {"units": "1"})
    ds = xr.Dataset(
        data,
        coords={
            "h": ("h", np.asarray(h, float), hv),
            "parameter": ("parameter", list(MODEL.names), {"units": "1"}),
            "parameter_b": ("parameter_b", list(MODEL.names), {"units": "1"}),
            "power": ("power", np.array([0, 2, 4]), {"units": "1"}),
            "q": ("q", np.asarray(f["q"], float), {"units": inv, "long_name": "wave number q_h"}),
            "x": ("x", x_scaled, {"units": "1", "long_name": "scaled separation h / s"}),
        },
    )
    ds.attrs.update(global_attrs("forcespace effective force-space potential", parameters, seed, history))
    ds.attrs.update(
        fit_chi2_reduced=float(fit.chi2_reduced),
        fit_dof=int(fit.dof),
        fit_h_min=float(fit.h_min),
        fit_h_max=float(fit.h_max),
        fit_active_bounds=",".join(fit.extra.get("active_bounds", [])) or "none",
        fit_bump_delta_chi2=float((full_fit or fit).extra.get("bump_delta_chi2", np.nan)),
        fit_bump_delta_chi2_comment="chi^2(LJ alone) - chi^2(LJ + Gaussian) on the fit points; without a "
        "bump it is of order chi^2_3 (larger, as h0 and w are free: look-elsewhere)",
        q_fit_max=float(fourier["q_fit_max"]),
        q_min_found=int(fourier["q_min_found"]),
        q_min_comment="q_min_found = 1: V_q has its minimum inside (0, q_max); 0: at q = 0 (q_min = 0, "
        "V_q rises from q = 0) or at q_max",
        fourier_core=fourier["core"],
        fourier_cut=float(fourier["cut"]),
    )
    for key, value in attrs.items():
        ds.attrs[key] = value
    return ds


def write_potential(ds: xr.Dataset, path):
    """Write the potential.nc dataset `ds` (docs/contracts.md "potential.nc") to `path`."""
    return write_dataset(ds, path)


def read_potential(path) -> xr.Dataset:
    """Open potential.nc and check its contract: V may hold NaN where g = 0, the fit values are NaN
    only when attribute fit_status is 'failed' (`--on-fit-failure note`), h0 and w in the well-only model.

    Variables, dimensions and units: docs/contracts.md "potential.nc".
    """
    ds = open_dataset(
        path,
        {
            "h": ("h",),
            "g": ("h",),
            "g_err": ("h",),
            "parameter": ("parameter",),
            "q": ("q",),
        },
        attrs=("phi", "sigma", "l_bin", "fit_chi2_reduced", "fit_h_min", "fit_h_max"),
    )
    # the fit and what follows from it are finite unless fit_status says the fit failed
    failed = str(ds.attrs.get("fit_status", "ok")) == fitstatus.FAILED
    # the well-only model (fit_model = "lj", A = 0) leaves h0 and w undefined (NaN)
    well_only = str(ds.attrs.get("fit_model", MODEL.full)) == MODEL.well
    undefined = {"fit_parameters": [3, 4], "fit_parameters_err": [3, 4]} if well_only else {}
    fit_vars = {
        "fit_parameters": ("parameter",),
        "fit_parameters_err": ("parameter",),
        "fit_covariance": ("parameter", "parameter_b"),
        "V_q": ("q",),
        "lowq_coefficients": ("power",),
    }
    for name, dims in fit_vars.items():
        if name not in ds.variables:
            raise ContractError(path, name, "is missing")
        if tuple(ds[name].dims) != dims:
            raise ContractError(path, name, f"has dims {ds[name].dims}, expected {dims}")
        values = np.delete(ds[name].values, undefined.get(name, []), axis=0)
        if not failed and not np.all(np.isfinite(values)):
            status = ds.attrs.get("fit_status", "ok")
            raise ContractError(path, name, f"contains non-finite values (and fit_status is {status!r})")
    names = [str(p) for p in ds["parameter"].values]
    if names != list(MODEL.names):
        raise ContractError(path, "parameter", f"is {names}, expected {list(MODEL.names)}")
    return ds
