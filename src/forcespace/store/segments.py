"""A stored strain segment: the segment's samples and attributes, its snapshots held as reductions.

A segment file of a run holds its own time series and its snapshots (pair data, about 0.5 MB a
snapshot at N = 2000). The store keeps the time series and counts the snapshots
(`store_held_snapshots`): their reductions are the run's clusters, coarse and potential files. The
join of a run's segments (forcespace.simulate.simfile.join_segments) counts the held snapshots as
the segment's own, so that a segment made after an import continues the stored ones; the joined
sim.nc records how many of its snapshots only the store's reductions hold.
"""

from __future__ import annotations

import xarray as xr

HELD = "store_held_snapshots"


def held_snapshots(ds: xr.Dataset) -> int:
    """Snapshots of segment `ds` that the file does not hold (0 for a segment as simulated)."""
    return int(ds.attrs.get(HELD, 0))


def held_in_run(segments) -> int:
    """Snapshots of the joined run that only the store holds: the held ones of every segment, less
    a held closing snapshot that the next segment (continued, not carried) takes again."""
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
    attributes, and the count of the snapshots it held."""
    return _without_snapshots(ds)


def time_series(ds: xr.Dataset) -> xr.Dataset:
    """A run's sim.nc as the store keeps it: its time series and attributes, no snapshots (the
    rheology and the shear-rate PDFs read the time series only)."""
    return _without_snapshots(ds)


def keep_snapshots(ds: xr.Dataset, kept: list[int]) -> xr.Dataset:
    """`ds` (a sim.nc or tiles.nc) with only the snapshots `kept` (indices, negative from the end)
    and their ragged blocks: each `{dim}_count` on `snapshot` counts the rows of dimension `dim`
    that belong to each snapshot (interaction in a sim.nc, vertex and edge in a tiles.nc)."""
    import numpy as np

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
    # the snapshots of the file that are left, by their index in it
    out.attrs.update(store_kept_snapshots=np.array(kept, dtype=np.int64), store_snapshots_of=n)
    return out
