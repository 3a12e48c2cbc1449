"""clusters.nc: cluster counts N_c(s) of particle centres (real space) and height vertices (force
space) from one periodic MST per snapshot (paper Sec. IV; contract in docs/contracts.md)."""

from __future__ import annotations

import time

import numpy as np
import xarray as xr

from forcespace.clusters.counts import curve_means, mean_curves, snapshot_curves
from forcespace.errors import ContractError
from forcespace.io import global_attrs, open_dataset
from forcespace.tiling.dataset import tile_block
from forcespace.units import HEIGHT_UNIT

#: the curves of clusters.nc and their grid dimension (each with an _err beside it)
CURVES = {
    "n_clusters_real": "s_real",
    "dn_clusters_real_ds": "s_real",
    "n_clusters_force": "s_force",
    "dn_clusters_force_ds": "s_force",
}


def cluster_lengths(sim, tiles, source=("sim.nc", "tiles.nc")):
    """Per-snapshot sorted MST lengths in real space (a; S arrays of (N - 1,)) and force space
    (h*; S arrays of (V - 1,)), and the force-space point counts V (S,), of a sim and a tiles
    dataset (docs/contracts.md "sim.nc", "tiles.nc")."""
    # the tree's numba and Qhull here only: a run's join reads the lengths and needs neither
    from forcespace.clusters.mst import mst_lengths
    from forcespace.delaunay import lees_edwards_cell

    ns = sim.sizes["snapshot"]
    if tiles.sizes["snapshot"] != ns or not np.allclose(
        tiles["snapshot_strain"].values, sim["snapshot_strain"].values
    ):
        raise ContractError(source[1], "snapshot_strain", f"does not match the snapshots of {source[0]}")
    real, force, n_force = [], [], []
    for k in range(ns):
        cell = lees_edwards_cell(sim["box"].values[k], sim["lees_edwards_shift"].values[k])
        real.append(mst_lengths(sim["position"].values[k], cell))
        heights, lattice = tile_block(tiles, k)
        if len(heights) > 1 and not abs(np.linalg.det(lattice)) > 0:
            raise ContractError(source[1], "lattice", f"snapshot {k}: degenerate lattice {lattice.tolist()}")
        force.append(mst_lengths(heights, lattice) if len(heights) > 1 else np.zeros(0))
        n_force.append(len(heights))
    return real, force, np.array(n_force)


def _ragged_lengths(space, lengths, units) -> dict:
    """Per-snapshot sorted MST lengths as a ragged array (`{space}_edge_count` per snapshot), from
    which every snapshot's N_c(s) is exact (the claims resample snapshots, docs/claims.md)."""
    counts = np.array([len(w) for w in lengths], dtype=np.int64)
    flat = np.concatenate(lengths) if len(lengths) else np.zeros(0)
    return {
        f"{space}_edge_count": (
            "snapshot",
            counts,
            {
                "units": "1",
                "sample_dimension": f"{space}_edge",
                "long_name": f"MST edges per snapshot ({space})",
            },
        ),
        f"mst_length_{space}": (
            f"{space}_edge",
            np.asarray(flat, dtype=float),
            {"units": units, "long_name": f"sorted MST lengths of each snapshot, {space} space"},
        ),
    }


def build_clusters_dataset(
    sim, tiles, s_real, s_force, smoothing_real, smoothing_force, parameters, history, source
) -> xr.Dataset:
    """clusters.nc of one run (docs/contracts.md "clusters.nc"): N_c(s) and dN_c/ds on the grids
    s_real (a) and s_force (h*), with standard errors over snapshots; dN_c/ds is the derivative of
    N_c convolved with a Gaussian of standard deviation smoothing_real (a) or smoothing_force
    (h*)."""
    t0 = time.perf_counter()
    real, force, n_force = cluster_lengths(sim, tiles, source)
    ds = clusters_from_lengths(
        real, force, n_force, sim["snapshot_strain"].values, sim.attrs, s_real, s_force,
        smoothing_real, smoothing_force, parameters, history,
    )  # fmt: skip
    ds.attrs["seconds"] = time.perf_counter() - t0
    return ds


def clusters_from_lengths(
    real, force, n_force, strains, sim_attrs, s_real, s_force, smoothing_real, smoothing_force,
    parameters, history,
) -> xr.Dataset:  # fmt: skip
    """clusters.nc (docs/contracts.md "clusters.nc") from the per-snapshot sorted MST lengths
    (`cluster_lengths`): the curves are the snapshots' means, so a run's file follows from its
    segments' lengths alone (`join_clusters`)."""
    t0 = time.perf_counter()
    n = int(sim_attrs["N"])
    cr = mean_curves(real, [n] * len(real), s_real, smoothing_real)
    cf = mean_curves(force, n_force, s_force, smoothing_force)
    snapshots = {**_ragged_lengths("real", real, "a"), **_ragged_lengths("force", force, HEIGHT_UNIT)}
    return _clusters_dataset(
        cr, cf, snapshots, n_force, strains, sim_attrs, s_real, s_force, smoothing_real,
        smoothing_force, parameters, history, time.perf_counter() - t0,
    )  # fmt: skip


def _clusters_dataset(
    cr, cf, snapshots, n_force, strains, sim_attrs, s_real, s_force, smoothing_real, smoothing_force,
    parameters, history, dt,
) -> xr.Dataset:  # fmt: skip
    """clusters.nc from its mean curves (`counts.curve_means`) and its per-snapshot variables."""
    n = int(sim_attrs["N"])
    note = "mean over snapshots; _err = standard error over snapshots (NaN for a single snapshot)"
    deriv = "derivative of N_c convolved with a Gaussian of standard deviation smoothing_{real,force}"
    ds = xr.Dataset(
        {
            "n_clusters_real": (
                "s_real",
                cr["n_clusters"],
                {"units": "1", "long_name": "N_c(s), centres", "note": note},
            ),
            "n_clusters_real_err": ("s_real", cr["n_clusters_err"], {"units": "1"}),
            "dn_clusters_real_ds": ("s_real", cr["dn_ds"], {"units": "1/a", "long_name": deriv}),
            "dn_clusters_real_ds_err": ("s_real", cr["dn_ds_err"], {"units": "1/a"}),
            "n_clusters_force": (
                "s_force",
                cf["n_clusters"],
                {"units": "1", "long_name": "N_c(s*), height vertices", "note": note},
            ),
            "n_clusters_force_err": ("s_force", cf["n_clusters_err"], {"units": "1"}),
            "dn_clusters_force_ds": (
                "s_force",
                cf["dn_ds"],
                {"units": f"1/({HEIGHT_UNIT})", "long_name": deriv},
            ),
            "dn_clusters_force_ds_err": ("s_force", cf["dn_ds_err"], {"units": f"1/({HEIGHT_UNIT})"}),
            "n_points_force": (
                "snapshot",
                n_force,
                {"units": "1", "long_name": "height vertices per snapshot"},
            ),
            "snapshot_strain": ("snapshot", np.asarray(strains, float), {"units": "1"}),
            **snapshots,
        },
        coords={
            "s_real": ("s_real", s_real, {"units": "a", "long_name": "probing radius, real space"}),
            "s_force": (
                "s_force",
                s_force,
                {"units": HEIGHT_UNIT, "long_name": "probing radius s*"},
            ),
        },
    )
    ds.attrs.update(
        global_attrs(
            "forcespace cluster counts N_c(s)",
            parameters,
            sim_attrs.get("seed"),
            history,
        )
    )
    ds.attrs.update(
        phi=float(sim_attrs["phi"]),
        sigma=float(sim_attrs["sigma"]),
        N=n,
        smoothing_real=smoothing_real,
        smoothing_force=smoothing_force,
        n_snapshots=len(strains),
        seconds=dt,
        derivative=deriv,
    )
    return ds


def snapshot_lengths(ds, space):
    """The per-snapshot sorted MST lengths of a clusters.nc in `space` ('real', a, or 'force', h*):
    one array a snapshot, (N - 1,) in real space and (V - 1,) in force space (docs/contracts.md
    "clusters.nc")."""
    from forcespace.io import ragged_offsets

    offsets = ragged_offsets(ds[f"{space}_edge_count"].values)
    flat = ds[f"mst_length_{space}"].values
    return [flat[offsets[k] : offsets[k + 1]] for k in range(len(offsets) - 1)]


#: the spaces of a clusters.nc: its grid and the unit of s
GRIDS = {"real": ("s_real", "a"), "force": ("s_force", HEIGHT_UNIT)}
#: the dtype of the per-snapshot dN_c/ds of a clusters.nc held as curves: the derivative of every
#: snapshot is a float64 curve that zlib cannot shrink (6 kB a snapshot at N = 2000), as float32 it
#: shrinks to a quarter; N_c(s) stays exact (integers)
CURVE_DERIVATIVE = np.float32


def has_lengths(ds) -> bool:
    """Whether a clusters.nc holds its snapshots' MST lengths (else it holds their curves;
    docs/contracts.md "clusters.nc")."""
    return all(f"mst_length_{space}" in ds for space in GRIDS)


def snapshot_grid_curves(ds, space):
    """Per-snapshot N_c(s) (S, G) and smoothed dN_c/ds (S, G), in 1/a or 1/h*, of a clusters.nc on
    its grid in `space`, at its own smoothing: from the MST lengths, or as held (`as_curves`)."""
    if not has_lengths(ds):
        return (
            ds[f"n_clusters_{space}_snapshot"].values.astype(np.int64),
            ds[f"dn_clusters_{space}_ds_snapshot"].values,
        )
    s, width = ds[GRIDS[space][0]].values, float(ds.attrs[f"smoothing_{space}"])
    n = [int(ds.attrs["N"])] * ds.sizes["snapshot"] if space == "real" else ds["n_points_force"].values
    return snapshot_curves(snapshot_lengths(ds, space), n, s, width)


def as_curves(ds) -> xr.Dataset:
    """A clusters.nc (docs/contracts.md "clusters.nc") with its snapshots held as curves on its
    grids instead of MST lengths (the study store's form): per snapshot N_c(s) (integers, exact),
    dN_c/ds (CURVE_DERIVATIVE) and the sum of the real-space MST lengths (the claims' dilation
    distance); the mean curves as they are."""
    if not has_lengths(ds):
        return ds
    out = ds.drop_vars(["mst_length_real", "mst_length_force"])
    for space, (grid, unit) in GRIDS.items():
        counts, deriv = snapshot_grid_curves(ds, space)
        what = f"of each snapshot, {space} space"
        out[f"n_clusters_{space}_snapshot"] = (
            ("snapshot", grid),
            counts.astype(np.int32),
            {"units": "1", "long_name": f"N_c(s) {what}"},
        )
        out[f"dn_clusters_{space}_ds_snapshot"] = (
            ("snapshot", grid),
            deriv.astype(CURVE_DERIVATIVE),
            {"units": f"1/({unit})", "long_name": f"smoothed dN_c/ds {what}"},
        )
    sums = [float(np.sum(w)) for w in snapshot_lengths(ds, "real")]
    out["mst_length_real_sum"] = (
        "snapshot",
        np.array(sums, float),
        {"units": "a", "long_name": "sum of the MST lengths of each snapshot, real space"},
    )
    for var in out.variables.values():
        var.encoding = {}
    return out


#: real-space dN_c/ds per snapshot, and what a stored segment keeps of it instead (store-3): the
#: mean and the sum of squared deviations over its snapshots but the closing one, and that one
REAL_DERIVATIVE = "dn_clusters_real_ds_snapshot"
HEAD_MEAN, HEAD_M2, CLOSING = (f"dn_clusters_real_ds_{part}" for part in ("head_mean", "head_m2", "closing"))
REAL_MOMENTS = (HEAD_MEAN, HEAD_M2, CLOSING)


def moments(x) -> tuple[int, np.ndarray, np.ndarray]:
    """(count, mean (G,), sum of squared deviations (G,)) over the first axis of x (S, G), in the
    unit of x and its square."""
    x = np.asarray(x, float)
    if len(x) == 0:
        return 0, np.full(x.shape[1:], np.nan), np.zeros(x.shape[1:])
    mean = x.mean(axis=0)
    return len(x), mean, ((x - mean) ** 2).sum(axis=0)


def pooled(parts) -> tuple[int, np.ndarray, np.ndarray]:
    """The moments of the union of disjoint sets from each one's (`moments`: count, mean (G,),
    sum of squared deviations (G,), in the unit of the values and its square; Chan et al.'s pairwise
    update: no sum of squares of large numbers is differenced)."""
    parts = [p for p in parts if p[0] > 0]
    if not parts:
        raise ValueError("no snapshots to pool")
    k, mean, m2 = parts[0]
    for kb, mb, m2b in parts[1:]:
        delta, total = mb - mean, k + kb
        mean, m2, k = mean + delta * kb / total, m2 + m2b + delta**2 * k * kb / total, total
    return k, mean, m2


def mean_curve(k, mean, m2) -> dict:
    """`clusters.counts.curve_means`'s dn_ds and dn_ds_err (G,), from the moments k, mean (G,),
    m2 (G,) of dN_c/ds (1/a or 1/h*): the mean and its standard error (NaN for one snapshot)."""
    err = np.sqrt(m2 / (k - 1) / k) if k > 1 else np.full(np.shape(mean), np.nan)
    return {"dn_ds": mean if k else np.full(np.shape(mean), np.nan), "dn_ds_err": err}


def real_moments(ds: xr.Dataset, n: int) -> tuple[int, np.ndarray, np.ndarray]:
    """The moments (count, mean (s_real,), sum of squared deviations (s_real,); 1/a, 1/a^2) of
    real-space dN_c/ds over the first `n` snapshots of a segment's clusters.nc: from its
    snapshots' curves, or from the stored moments (n is all of them or all but the last)."""
    if HEAD_MEAN not in ds:
        return moments(snapshot_grid_curves(ds, "real")[1][:n])
    total = ds.sizes.get("snapshot", 0)
    head = (max(total - 1, 0), ds[HEAD_MEAN].values.astype(float), ds[HEAD_M2].values.astype(float))
    if n == total - 1 or n == 0:
        return head if n else moments(np.zeros((0, ds.sizes["s_real"])))
    if n != total:
        raise ValueError(f"a stored segment gives the moments of {total} or {total - 1} snapshots, not {n}")
    closing = (1, ds[CLOSING].values.astype(float), np.zeros(ds.sizes["s_real"]))
    return pooled([head, closing])


def real_curve_means(ds: xr.Dataset, deriv: dict) -> dict:
    """`clusters.counts.curve_means` in real space of a file whose dN_c/ds mean curve is `deriv`
    (`mean_curve`; (s_real,) arrays in 1/a): N_c(s) (s_real,) from its snapshots."""
    counts = ds["n_clusters_real_snapshot"].values.astype(float)
    return curve_means(counts, np.zeros_like(counts)) | deriv


def without_real_derivative(segments, paths):
    """A run's segments' clusters files (docs/contracts.md "clusters.nc"), held as curves, for its
    join (`join_clusters`): when any is a stored segment (store-3,
    `REAL_MOMENTS` for real-space dN_c/ds), every segment without the per-snapshot real-space
    dN_c/ds and its moments, and the run's mean curve of it over the snapshots the join keeps;
    else the segments as they are and None."""
    from forcespace.store.segments import joined_counts

    if not any(HEAD_MEAN in ds for ds in segments):
        return segments, None
    parts = [real_moments(ds, n) for ds, n in zip(segments, joined_counts(segments, paths), strict=True)]
    curve = mean_curve(*pooled(parts)) if any(p[0] for p in parts) else mean_curve(*parts[0])
    drop = [REAL_DERIVATIVE, *REAL_MOMENTS]
    return [ds.drop_vars([v for v in drop if v in ds]) for ds in segments], curve


def join_clusters(segments, paths, parameters, history) -> xr.Dataset:
    """clusters.nc of a run (docs/contracts.md "clusters.nc") from its segments' (each the
    clusters.nc of one segment's snapshots): the snapshots the joined run keeps
    (forcespace.store.segments.join_snapshots) and the curves averaged over them, as the run's
    file made from its joined sim.nc and tiles.nc. When a segment holds curves (`as_curves`, a
    segment from the study store), the run's file holds curves too."""
    from forcespace.store.segments import join_snapshots

    grids = [(ds["s_real"].values, ds["s_force"].values) for ds in segments]
    smoothing = {(float(ds.attrs["smoothing_real"]), float(ds.attrs["smoothing_force"])) for ds in segments}
    for (r, f), path in zip(grids, paths, strict=True):
        if not (np.array_equal(r, grids[0][0]) and np.array_equal(f, grids[0][1])) or len(smoothing) > 1:
            raise ContractError(path, "s_real", f"grids or smoothing differ from those of {paths[0]}")
    held = not all(has_lengths(ds) for ds in segments)
    # a stored segment holds real-space dN_c/ds as moments: the run's mean curve is theirs, pooled
    parts, real_deriv = without_real_derivative(
        [as_curves(ds) for ds in segments] if held else segments, paths
    )
    run = join_snapshots(parts, paths)
    t0 = time.perf_counter()
    if held:
        means = [
            curve_means(*(a.astype(float) for a in snapshot_grid_curves(run, space)))
            if real_deriv is None or space == "force"
            else real_curve_means(run, real_deriv)
            for space in GRIDS
        ]
        kept = [f"{s}_edge_count" for s in GRIDS] + [
            f"{p}_{s}{q}_snapshot" for s in GRIDS for p, q in (("n_clusters", ""), ("dn_clusters", "_ds"))
        ]
        snapshots = {name: run[name].variable for name in [*kept, "mst_length_real_sum"] if name in run}
        ds = _clusters_dataset(
            *means, snapshots, run["n_points_force"].values, run["snapshot_strain"].values, run.attrs,
            grids[0][0], grids[0][1], *smoothing.pop(), parameters, history, 0.0,
        )  # fmt: skip
    else:
        ds = clusters_from_lengths(
            snapshot_lengths(run, "real"), snapshot_lengths(run, "force"), run["n_points_force"].values,
            run["snapshot_strain"].values, run.attrs, grids[0][0], grids[0][1], *smoothing.pop(),
            parameters, history,
        )  # fmt: skip
    ds.attrs["seconds"] = time.perf_counter() - t0 + sum(float(s.attrs.get("seconds", 0)) for s in segments)
    ds.attrs["segments"] = len(segments)
    return ds


def read_clusters(path):
    """Open and validate a clusters.nc (docs/contracts.md "clusters.nc": its variables, dimensions
    and units; curves are NaN when the run stored no snapshot)."""
    ds = open_dataset(path, {"s_real": ("s_real",), "s_force": ("s_force",)}, attrs=("phi", "sigma", "N"))
    for name, dim in [(f"{v}{e}", d) for v, d in CURVES.items() for e in ("", "_err")]:
        if name not in ds:
            raise ContractError(path, name, "is missing")
        if ds[name].dims != (dim,):
            raise ContractError(path, name, f"has dims {ds[name].dims}, expected ({dim!r},)")
    return ds


CURVES = {
    "n_clusters_real": "s_real",
    "dn_clusters_real_ds": "s_real",
    "n_clusters_force": "s_force",
    "dn_clusters_force_ds": "s_force",
}
