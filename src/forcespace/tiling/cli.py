"""Command line of the tiling stage: tile (paper Sec. III, Fig. 4)."""

from __future__ import annotations

import sys
import time

from forcespace.io import check_writable, command_line, write_dataset
from forcespace.schema import check, default


def add_tile_arguments(parser):
    parser.add_argument("sim", help="input sim.nc")
    parser.add_argument("--out", required=True, help="output tiles.nc")
    parser.add_argument(
        "--max-unplaced-force-fraction",
        type=float,
        default=default("tiling.max_unplaced_force_fraction"),
        help="fail when more than this fraction of the pair force (sum of |f|) lies on pairs that are "
        "not network edges (1: never fail, only report)",
    )


def run_tile(args) -> int:
    """Force tilings of every snapshot of a sim.nc (heights raw in F0 and h*, lattice, diagnostics).

    Writes tiles.nc (docs/contracts.md "tiles.nc"): ragged height vertices per snapshot, the two lattice
    vectors, and the closure residual, the lattice against the balanced virial stress times the box
    edges, and the fraction of pair force on pairs that are not edges of the planar (weighted Delaunay)
    network.
    """
    from forcespace.simulate.dataset import read_sim
    from forcespace.store.segments import segment_attrs
    from forcespace.tiling.dataset import build_tiles_dataset
    from forcespace.tiling.tiles import tile_sim

    check(
        "tiling.max_unplaced_force_fraction",
        args.max_unplaced_force_fraction,
        "--max-unplaced-force-fraction",
    )
    check_writable(args.out)
    ds = read_sim(args.sim)
    t0 = time.perf_counter()
    tilings, snaps = tile_sim(ds, args.max_unplaced_force_fraction, source=args.sim)
    dt = time.perf_counter() - t0
    params = {"sim": str(args.sim), "max_unplaced_force_fraction": args.max_unplaced_force_fraction}
    out = build_tiles_dataset(tilings, snaps, ds.attrs, params, command_line("tile", sys.argv[2:]))
    out.attrs["seconds_per_snapshot"] = dt / max(len(snaps), 1)
    # a segment's tilings join as its snapshots do (forcespace.store.segments.join_snapshots)
    out.attrs.update(segment_attrs(ds.attrs))
    write_dataset(out, args.out)
    for name in ("closure_residual", "lattice_residual", "unplaced_force_fraction"):
        v = out[name].values
        print(f"{name}: max {v.max(initial=0):.3g} over {len(v)} snapshots")
    print(f"{len(snaps)} snapshots tiled in {dt:.2f} s -> {args.out}")
    return 0


def add_join_tiles_arguments(parser):
    parser.add_argument("segments", nargs="+", help="tiles.nc of a run's strain segments, in order")
    parser.add_argument("--out", required=True, help="output tiles.nc of the run")


def run_join_tiles(args) -> int:
    """The tiles.nc of a run (docs/contracts.md "tiles.nc") from its segments' (the snapshots the
    joined sim.nc has, in order).

    A segment the store holds only as reductions (an imported placeholder) is left out, as the
    joined sim.nc leaves out its snapshots (store_held_snapshots); of a run whose every segment is
    one, the run's file is a placeholder too."""
    import xarray as xr

    from forcespace.io import PLACEHOLDER, global_attrs, is_placeholder
    from forcespace.store.segments import join_snapshots
    from forcespace.tiling.dataset import read_tiles

    check_writable(args.out)
    paths = [p for p in args.segments if not is_placeholder(p)]
    history = command_line("join-tiles", sys.argv[2:])
    if not paths:  # a stand-in again: a figure that would draw it names the file
        held = f"every segment's tiling ({', '.join(map(str, args.segments))}) is a store placeholder"
        stand_in = xr.Dataset(attrs=global_attrs("forcespace store placeholder", {}, None, history))
        stand_in.attrs[PLACEHOLDER] = f"{held}: the store kept no snapshot of this run"
        write_dataset(stand_in, args.out)
        print(f"join-tiles: {held} -> placeholder {args.out}")
        return 0
    out = join_snapshots([read_tiles(p) for p in paths], paths)
    stamp = global_attrs("", {"segments": paths}, None, history)
    out.attrs.update({k: stamp[k] for k in ("history", "command") if k in stamp})
    write_dataset(out, args.out)
    print(f"{out.sizes['snapshot']} snapshots of {len(paths)} segments -> {args.out}")
    return 0


COMMANDS = {"tile": (add_tile_arguments, run_tile), "join-tiles": (add_join_tiles_arguments, run_join_tiles)}
