"""The potential stage on a run made in strain segments (docs/design.md "A growing run").

Everything of the stage that is per snapshot is done once per snapshot, in its segment's job
(`segment_reductions`, coarse_segment.nc, docs/contracts.md): the coarse-graining at every l_bin,
and the pair counts per bin of g*(h) of the kept vertices, of all vertices and of the null model.
The random streams count snapshots in the run (the segment's first is its `segment_snapshots_before`),
so a segment's reductions are those of the same snapshots of the run made at once. The run's job
(`run_potentials`) joins its segments' reductions and does what needs all snapshots: the bootstrap
of g*, V*, the fit and its transform, for every l_bin, and writes the run's coarse.nc files.
"""

from __future__ import annotations

import time

import numpy as np
import xarray as xr

from forcespace.errors import ContractError
from forcespace.io import global_attrs, open_dataset, ragged_offsets
from forcespace.potential.coarse import coarse_grain, snapshot_rng
from forcespace.potential.correlation import count_pairs
from forcespace.potential.dataset import build_coarse_dataset, read_points
from forcespace.potential.pipeline import SnapshotCounts, snapshot_counts
from forcespace.store.segments import join_snapshots, joined_counts, segment_attrs, snapshot_offsets
from forcespace.units import HEIGHT_UNIT

CONTRACT = "coarse-segment-1"
#: the settings a segment's counts were made with: the run's job refuses segments that differ
SETTINGS = ("seed", "h_max", "n_bins", "null_seed", "null_realizations")
#: a segment whose kept vertices the study store did not keep (their counts it did): g*, V* and
#: the fit need the counts only; the run's coarse.nc then holds the other segments' snapshots
HELD_POINTS = "store_held_points"


def segment_reductions(tiles, l_bins, seed, h_max, n_bins, null_seed, null_realizations, history):
    """coarse_segment.nc of one segment's tiles.nc `tiles`: per snapshot and l_bin the kept vertices
    (`coarse.coarse_grain`, stream (seed, run's snapshot index)) and the pair counts of g*(h) on
    n_bins bins up to h_max (h*) of the kept vertices, of all vertices and of the null model
    (`pipeline.snapshot_counts`)."""
    ds, points, lattices = read_points(tiles)
    first = snapshot_offsets(ds)
    coarse_grain(np.zeros((1, 2)), np.eye(2), 0.5, np.random.default_rng(0))  # load the compiled code
    t0 = time.perf_counter()
    n_snap = len(points)
    pairs_raw = count_pairs([[p] for p in points], lattices, h_max, n_bins)
    per_l = []
    for l_bin in l_bins:
        kept = [coarse_grain(p, lat, l_bin, snapshot_rng(seed, first + k)) for k, (p, lat) in enumerate(
            zip(points, lattices, strict=True))]  # fmt: skip
        counts = snapshot_counts(
            [p[i] for p, i in zip(points, kept, strict=True)], None, lattices, l_bin, h_max, n_bins,
            null_seed, null_realizations, first=first,
        ) if n_snap else None  # fmt: skip
        per_l.append((kept, counts))
    n_l, n_r = len(l_bins), int(null_realizations)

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
    settings = dict(seed=int(seed), h_max=float(h_max), n_bins=int(n_bins), null_seed=int(null_seed),
                    null_realizations=n_r)  # fmt: skip
    out.attrs.update(global_attrs("forcespace per-snapshot reductions of the potential stage", {
        "tiles": str(tiles), "l_bin": list(map(float, l_bins)), **settings}, seed, history))  # fmt: skip
    out.attrs.update({k: ds.attrs[k] for k in ("phi", "sigma", "N", "height_scale") if k in ds.attrs})
    out.attrs.update(settings, contract=CONTRACT, source=str(tiles), seconds=time.perf_counter() - t0)
    out.attrs.update(segment_attrs(ds.attrs))
    return out


def read_segment(path) -> xr.Dataset:
    """Open and validate a coarse_segment.nc; errors name the file and the variable."""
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


def join_segments(paths, settings: dict) -> xr.Dataset:
    """The run's reductions from its segments' coarse_segment.nc files, in order: the snapshots
    the joined run keeps, end to end. Each segment must have the `settings` (SETTINGS, the run's
    job's) and the same l_bin values, else a ContractError names the file and the value."""
    segments = [read_segment(p) for p in paths]
    for ds, path in zip(segments, paths, strict=True):
        for key, value in settings.items():
            if not np.isclose(float(ds.attrs[key]), float(value)):
                raise ContractError(
                    path, None, f"attribute {key} is {ds.attrs[key]}, this run's job has {value}"
                )
        if not np.array_equal(ds["l_bin"].values, segments[0]["l_bin"].values):
            raise ContractError(
                path, "l_bin", f"{ds['l_bin'].values.tolist()} differs from that of {paths[0]}"
            )
    run = join_snapshots(segments, [str(p) for p in paths])
    kept = joined_counts(segments, [str(p) for p in paths])
    held = np.concatenate(
        [np.full(n, bool(int(ds.attrs.get(HELD_POINTS, 0)))) for ds, n in zip(segments, kept, strict=True)]
    )
    run["points_held"] = ("snapshot", held.astype(np.int8), {"units": "1"})
    return run


def run_counts(run: xr.Dataset, j: int) -> SnapshotCounts:
    """`SnapshotCounts` of the joined run at its l_bin number j."""
    return SnapshotCounts(
        l_bin=float(run["l_bin"].values[j]),
        lattices=run["lattice"].values.astype(float),
        pairs=run["pairs"].values[:, j].astype(np.int64),
        sizes=run["point_count"].values[:, j : j + 1].astype(np.int64),
        pairs_raw=run["pairs_raw"].values.astype(np.int64),
        sizes_raw=run["vertex_count"].values.astype(np.int64).reshape(-1, 1),
        pairs_null=run["pairs_null"].values[:, j].astype(np.int64),
        sizes_null=run["null_size"].values[:, j].astype(np.int64),
    )


def run_coarse(run: xr.Dataset, j: int, parameters, history) -> xr.Dataset:
    """The run's coarse.nc at its l_bin number j (contract as `coarse.coarse_grain_tiles` writes it)."""
    # the snapshots whose points the run holds (all but those of a segment from the store)
    have = (
        np.flatnonzero(run["points_held"].values == 0)
        if "points_held" in run
        else np.arange(run.sizes["snapshot"])
    )
    counts = run["point_count"].values[have]
    offsets = ragged_offsets(counts.ravel()).reshape(-1)
    n_snap, n_l = counts.shape
    rows = [np.arange(offsets[k * n_l + j], offsets[k * n_l + j + 1]) for k in range(n_snap)]
    height = run["height"].values
    points = [height[r] for r in rows]
    out = build_coarse_dataset(
        [np.arange(len(r)) for r in rows], points, run["lattice"].values[have],
        run["snapshot_strain"].values[have], float(run["l_bin"].values[j]), {}, parameters,
        int(run.attrs["seed"]), history,
    )  # fmt: skip
    if len(have) < run.sizes["snapshot"]:
        out.attrs["store_held_snapshots"] = run.sizes["snapshot"] - len(have)
    source = np.concatenate([run["source_vertex"].values[r] for r in rows]) if rows else np.zeros(0)
    out["source_vertex"].values = source.astype(np.int64)
    n_in, n_out = int(run["vertex_count"].values[have].sum()), int(counts[:, j].sum())
    out.attrs.update({k: run.attrs[k] for k in ("phi", "sigma", "N", "height_scale") if k in run.attrs})
    out.attrs.update(kept_fraction=n_out / n_in if n_in else 0.0, source=str(run.attrs.get("source", "")))
    out.attrs["l_bin"] = float(run["l_bin"].values[j])
    return out
