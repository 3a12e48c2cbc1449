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
from forcespace.io import ragged_offsets
from forcespace.potential.coarse import coarse_grain, snapshot_rng
from forcespace.potential.correlation import count_pairs
from forcespace.potential.dataset import (
    HELD_POINTS,
    build_coarse_dataset,
    build_segment_dataset,
    read_points,
    read_segment,
)
from forcespace.potential.pipeline import SnapshotCounts, snapshot_counts
from forcespace.store.segments import join_snapshots, joined_counts, snapshot_offsets


def segment_reductions(tiles, l_bins, seed, h_max, n_bins, null_seed, null_realizations, history):
    """coarse_segment.nc of one segment's tiles.nc `tiles`: per snapshot and l_bin the kept vertices
    (`coarse.coarse_grain`, stream (seed, run's snapshot index)) and the pair counts of g*(h) on
    n_bins bins up to h_max (h*) of the kept vertices, of all vertices and of the null model
    (`pipeline.snapshot_counts`).

    Variables, dimensions and units: docs/contracts.md "coarse_segment.nc".
    """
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
    settings = dict(seed=int(seed), h_max=float(h_max), n_bins=int(n_bins), null_seed=int(null_seed),
                    null_realizations=int(null_realizations))  # fmt: skip
    return build_segment_dataset(ds, points, lattices, l_bins, pairs_raw, per_l, settings, tiles, history, t0)


def join_segments(paths, settings: dict) -> xr.Dataset:
    """The run's reductions from its segments' coarse_segment.nc files, in order: the snapshots
    the joined run keeps, end to end. Each segment must have the `settings` (SETTINGS, the run's
    job's) and the same l_bin values, else a ContractError names the file and the value.

    Read and returned in the layout of docs/contracts.md "coarse_segment.nc".
    """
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
    """`SnapshotCounts` of the joined run at its l_bin number j.

    `run` in the layout of docs/contracts.md "coarse_segment.nc"; the counts are (S, n_bins), lattices
    (S, 2, 2) in h*.
    """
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
    """The run's coarse.nc at its l_bin number j (contract as `coarse.coarse_grain_tiles` writes it).

    Variables, dimensions and units: docs/contracts.md "coarse.nc".
    """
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
