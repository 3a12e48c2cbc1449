"""A stored strain segment: the segment's samples and attributes, its snapshots held as reductions.

A segment file of a run holds its own time series and its snapshots (pair data, about 0.5 MB a
snapshot at N = 2000). The store keeps the time series and counts the snapshots
(`store_held_snapshots`): their reductions are the run's clusters, coarse and potential files. The
join of a run's segments (forcespace.simulate.dataset.join_segments) counts the held snapshots as
the segment's own, so that a segment made after an import continues the stored ones; the joined
sim.nc records how many of its snapshots only the store's reductions hold.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

HELD = "store_held_snapshots"


def held_snapshots(ds: xr.Dataset) -> int:
    """Snapshots of segment `ds` that the file does not hold (0 for a segment as simulated). `ds` a
    segment's sim.nc (docs/contracts.md "sim.nc"), as the store keeps it."""
    return int(ds.attrs.get(HELD, 0))


def held_in_run(segments) -> int:
    """Snapshots of the joined run that only the store holds: the held ones of every segment, less
    a held closing snapshot that the next segment (continued, not carried) takes again. `segments`: the
    datasets of one run's segments in order, each as docs/contracts.md "sim.nc" gives it."""
    held = 0
    for k, ds in enumerate(segments):
        following = segments[k + 1] if k + 1 < len(segments) else None
        continued = following is not None and not int(following.attrs.get("segment_carried", 0))
        if held_snapshots(ds):
            held += held_snapshots(ds) - int(continued and int(ds.attrs.get("segment_end_snapshot", 0)))
    return held


def _without_snapshots(ds: xr.Dataset) -> xr.Dataset:
    """`ds` with no snapshot left, counted in HELD; the file's encoding (chunk sizes of the
    snapshots' dimensions) dropped, as it does not fit empty dimensions."""
    held = ds.sizes.get("snapshot", 0) + held_snapshots(ds)
    out = ds.isel(snapshot=slice(0, 0), interaction=slice(0, 0)).copy()
    for var in out.variables.values():
        var.encoding = {}
    out.attrs[HELD] = held
    return out


def stored_segment(ds: xr.Dataset) -> xr.Dataset:
    """Segment `ds` as the store keeps it: every variable but the snapshots' (none left), its
    attributes, and the count of the snapshots it held. `ds` as docs/contracts.md "sim.nc" gives it."""
    return _without_snapshots(ds)


def time_series(ds: xr.Dataset) -> xr.Dataset:
    """A run's sim.nc as the store keeps it: its time series and attributes, no snapshots (the
    rheology and the shear-rate PDFs read the time series only). `ds` as docs/contracts.md "sim.nc" gives
    it."""
    return _without_snapshots(ds)


def file_snapshots(ds: xr.Dataset) -> tuple[int, np.ndarray]:
    """(how many snapshots the file had, the indices among those of the ones it holds): a file the
    store thinned (keep_snapshots) stands for all it had. `ds` a per-snapshot file (docs/contracts.md
    "sim.nc", "tiles.nc"); counts and indices dimensionless, the indices (held,)."""
    had = int(ds.attrs.get("store_snapshots_of", ds.sizes.get("snapshot", 0)))
    return had, np.atleast_1d(
        np.asarray(ds.attrs.get("store_kept_snapshots", np.arange(had)), dtype=np.int64)
    )


def keep_snapshots(ds: xr.Dataset, kept: list[int]) -> xr.Dataset:
    """`ds` (a sim.nc or tiles.nc) with only the snapshots `kept` (indices, negative from the end)
    and their ragged blocks: each `{dim}_count` on `snapshot` counts the rows of dimension `dim`
    that belong to each snapshot (interaction in a sim.nc, vertex and edge in a tiles.nc). The variables as
    docs/contracts.md "sim.nc" and "tiles.nc" give them."""
    n = ds.sizes.get("snapshot", 0)
    kept = sorted({k % n for k in kept}) if n else []
    rows = {}
    for name, var in ds.variables.items():
        dim = name[: -len("_count")] if name.endswith("_count") else None
        if var.dims == ("snapshot",) and dim in ds.dims:
            offsets = np.concatenate([[0], np.cumsum(var.values.astype(np.int64))])
            rows[dim] = np.concatenate([np.arange(offsets[k], offsets[k + 1]) for k in kept] or [[]]).astype(
                int
            )
    out = ds.isel(snapshot=kept, **rows).copy()
    for var in out.variables.values():
        var.encoding = {}
    # the snapshots that are left, by their index in the file as first written (a file thinned before
    # is thinned again in those terms)
    had, held = file_snapshots(ds)
    out.attrs.update(store_kept_snapshots=held[kept].astype(np.int64), store_snapshots_of=had)
    return out


def drawn_in_file(ds: xr.Dataset, drawn, last: bool) -> list[int]:
    """The indices in a run's per-snapshot file `ds` (a segment's sim.nc or tiles.nc, or the run's
    own) of the run's snapshots `drawn` (indices into the joined run, negative from its end): a
    non-negative one from the file's first snapshot's index in the run (`snapshot_offsets`), a
    negative one only in the run's last segment (`last`), where the joined run ends; a file the
    store thinned counted as all it had (file_snapshots). `ds` as docs/contracts.md "sim.nc" or
    "tiles.nc" gives it; indices dimensionless."""
    (had, held), first = file_snapshots(ds), snapshot_offsets(ds)
    ahead = {k - first for k in drawn if 0 <= k - first < had}
    behind = {k % had for k in drawn if k < 0 and last and -k <= had}
    return [int(i) for i in np.flatnonzero(np.isin(held, list(ahead | behind)))]


def matching_snapshot(ds: xr.Dataset, k: int, other: xr.Dataset, path) -> int:
    """The index in `other` of snapshot `k` of `ds` (negative from the end), found by its strain:
    two per-snapshot files of one run (docs/contracts.md "sim.nc", "tiles.nc", "coarse.nc") may hold
    different snapshots of it when the store kept only some. Refuses, naming `path` (other's file),
    a snapshot `other` does not hold. Strains dimensionless; the index counts from 0."""
    from forcespace.errors import ContractError

    strain = float(ds["snapshot_strain"].values[k])
    found = np.flatnonzero(np.isclose(other["snapshot_strain"].values, strain, rtol=0, atol=1e-9))
    if not len(found):
        raise ContractError(
            path, "snapshot_strain", f"holds no snapshot at strain {strain:g} (the store kept others)"
        )
    return int(found[0])


#: the attributes of a segment that its per-snapshot reductions (tiles, clusters, coarse counts)
#: carry, so that they join as the segments do (forcespace.simulate.dataset.join_segments)
SEGMENT_KEYS = ("segment_snapshots_before", "segment_end_snapshot", "segment_carried", "segment_end_strain")


def segment_attrs(attrs) -> dict:
    """The SEGMENT_KEYS of a segment file's attributes (none for a run made at once)."""
    return {key: attrs[key] for key in SEGMENT_KEYS if key in attrs}


def joined_counts(segments, paths) -> list[int]:
    """How many of each segment's snapshots (from its first) the joined run keeps, from the
    segments' attributes and snapshot counts: a segment's closing snapshot is left out when the
    next segment computed on (not carried), as join_segments does. `segments`: per-snapshot files
    of one run's segments in order (datasets with a `snapshot` dimension and SEGMENT_KEYS); a
    segment that does not continue the snapshots before it is refused, naming its file (the
    first may start anywhere: the segments before it may be the store's). The segments as docs/contracts.md
    "tiles.nc" or "clusters.nc" gives them; the counts are dimensionless, one a segment."""
    kept, total = [], snapshot_offsets(segments[0]) if segments else 0
    for k, (ds, path) in enumerate(zip(segments, paths, strict=True)):
        had, local = file_snapshots(ds)  # a file the store thinned stands for all it had
        carried = int(ds.attrs.get("segment_carried", 0))
        if "segment_snapshots_before" in ds.attrs and not carried:
            before = int(ds.attrs["segment_snapshots_before"])
            if before != total:
                from forcespace.errors import ContractError

                raise ContractError(
                    path, None, f"continues a run of {before} snapshots, but the segments before it hold "
                    f"{total}: not the next segment",
                )  # fmt: skip
        following = segments[k + 1] if k + 1 < len(segments) else None
        continued = following is not None and not int(following.attrs.get("segment_carried", 0))
        n = had - int(continued and int(ds.attrs.get("segment_end_snapshot", 0)))
        kept.append(int(np.count_nonzero(local < n)))
        total += n
    return kept


def snapshot_offsets(ds) -> int:
    """The run's index of a segment's first snapshot (0 for a run made at once): the seed of every
    per-snapshot random stream (coarse-graining, the null model) counts snapshots in the run. `ds` a
    segment's file (docs/contracts.md "sim.nc", "tiles.nc") or its attributes."""
    return int(ds.attrs.get("segment_snapshots_before", 0))


def join_snapshots(segments, paths) -> xr.Dataset:
    """One run's per-snapshot file (tiles.nc, clusters.nc of the segments' snapshots) from its
    segments' files in order: every variable on `snapshot` or on a ragged dimension (counted per
    snapshot by `{dim}_count`) end to end, each segment's snapshots that the joined run keeps
    (`joined_counts`); every other variable and the attributes from the last, without the
    segment's own (SEGMENT_KEYS). The joined file as docs/contracts.md "tiles.nc" or "clusters.nc" gives
    it."""
    kept = joined_counts(segments, paths)
    parts = [_first_snapshots(ds, n) for ds, n in zip(segments, kept, strict=True)]
    last = parts[-1]
    ragged = {"snapshot"} | {
        name[: -len("_count")]
        for name in last.variables
        if name.endswith("_count") and name[:-6] in last.dims
    }
    data = {}
    for name, var in last.variables.items():
        if name in last.dims:
            continue
        if var.dims and var.dims[0] in ragged:
            values = np.concatenate([part[name].values for part in parts])
            data[name] = xr.Variable(var.dims, values.astype(var.dtype), var.attrs)
        else:
            data[name] = xr.Variable(var.dims, var.values, var.attrs)
    coords = {name: last[name] for name in last.coords if name in last.dims}
    out = xr.Dataset(data, coords=coords)
    out.attrs.update({k: v for k, v in last.attrs.items() if k not in SEGMENT_KEYS})
    out.attrs["segments"] = len(segments)
    return out


def _first_snapshots(ds: xr.Dataset, n: int) -> xr.Dataset:
    """`ds` with its first `n` snapshots and their ragged rows (`{dim}_count` per snapshot)."""
    rows = {}
    for name, var in ds.variables.items():
        dim = name[: -len("_count")] if name.endswith("_count") else None
        if var.dims[:1] == ("snapshot",) and dim in ds.dims:
            rows[dim] = slice(0, int(np.asarray(var.values[:n], np.int64).sum()))
    return ds.isel(snapshot=slice(0, n), **rows)
