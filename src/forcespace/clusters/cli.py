"""Command line of the clusters stage: clusters (paper Sec. IV, Figs. 6, 7)."""

from __future__ import annotations

import sys

import numpy as np

from forcespace.clusters.dataset import build_clusters_dataset
from forcespace.errors import UserError
from forcespace.io import check_writable, command_line, write_dataset
from forcespace.schema import check, default, default_grid
from forcespace.simulate.dataset import read_sim
from forcespace.store.segments import segment_attrs
from forcespace.tiling.dataset import read_tiles


def add_clusters_arguments(parser):
    parser.add_argument("sim", help="input sim.nc (particle centres, Lees-Edwards box)")
    parser.add_argument("tiles", help="input tiles.nc of the same run (height vertices, lattice)")
    parser.add_argument("--out", required=True, help="output clusters.nc")
    parser.add_argument(
        "--s-real",
        nargs=3,
        type=float,
        default=default_grid("clusters.s_real"),
        metavar=("MIN", "MAX", "COUNT"),
        help="grid of probing radii in real space, a (default %(default)s)",
    )
    parser.add_argument(
        "--s-force",
        nargs=3,
        type=float,
        default=default_grid("clusters.s_force"),
        metavar=("MIN", "MAX", "COUNT"),
        help="grid of probing radii in force space, h* (default %(default)s)",
    )
    parser.add_argument(
        "--smoothing-real",
        type=float,
        default=default("clusters.smoothing_real"),
        help="Gaussian standard deviation for dN_c/ds in real space, a (default %(default)s)",
    )
    parser.add_argument(
        "--smoothing-force",
        type=float,
        default=default("clusters.smoothing_force"),
        help="Gaussian standard deviation for dN_c/ds* in force space, h* (default %(default)s)",
    )


def _grid(values, key):
    """The grid of option `--key` (MIN MAX COUNT), each within the schema's range of clusters.<key>."""
    flag = "--" + key.replace("_", "-")
    for part, value in zip(("min", "max", "count"), values, strict=True):
        check(f"clusters.{key}.{part}", value, f"{flag} {part.upper()}")
    lo, hi, count = values
    if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo and count == int(count)):
        raise UserError(f"{flag}: need finite MIN < MAX and an integer COUNT, got {values}")
    return np.linspace(lo, hi, int(count))


def run_clusters(args) -> int:
    """Cluster counts N_c(s) in real space (particle centres) and force space (height vertices).

    N_c(s) = N - #(MST edges <= s) for every s from one periodic minimum spanning tree per snapshot
    (exactly DBSCAN with min_samples = 1), averaged over snapshots with standard errors, on the grids
    s_real (a) and s_force (h*), with dN_c/ds: the derivative of N_c convolved with a Gaussian of the
    stated standard deviation. Writes clusters.nc (docs/contracts.md "clusters.nc").
    """
    s_real, s_force = _grid(args.s_real, "s_real"), _grid(args.s_force, "s_force")
    for name in ("smoothing_real", "smoothing_force"):
        check(f"clusters.{name}", getattr(args, name), "--" + name.replace("_", "-"))
    check_writable(args.out)
    sim, tiles = read_sim(args.sim), read_tiles(args.tiles)
    params = {
        "sim": str(args.sim),
        "tiles": str(args.tiles),
        "s_real": list(args.s_real),
        "s_force": list(args.s_force),
        "smoothing_real": args.smoothing_real,
        "smoothing_force": args.smoothing_force,
    }
    ds = build_clusters_dataset(
        sim,
        tiles,
        s_real,
        s_force,
        args.smoothing_real,
        args.smoothing_force,
        params,
        command_line("clusters", sys.argv[2:]),
        (args.sim, args.tiles),
    )
    # a segment's snapshots join as the segments do (`join-clusters`)
    ds.attrs.update(segment_attrs(sim.attrs))
    write_dataset(ds, args.out)
    n_force = ds["n_points_force"].values
    print(
        f"{ds.attrs['n_snapshots']} snapshots, N = {ds.attrs['N']}, "
        f"{n_force.mean() if len(n_force) else 0:.0f} vertices on average, "
        f"{ds.attrs['seconds']:.2f} s -> {args.out}"
    )
    return 0


def add_join_clusters_arguments(parser):
    parser.add_argument("segments", nargs="+", help="clusters.nc of a run's strain segments, in order")
    parser.add_argument("--out", required=True, help="output clusters.nc of the run")


def run_join_clusters(args) -> int:
    """clusters.nc of a run (docs/contracts.md "clusters.nc") from its segments': their snapshots'
    MST lengths end to end, the curves averaged over them
    (forcespace.clusters.dataset.join_clusters); no snapshot is computed again."""
    from forcespace.clusters.dataset import join_clusters, read_clusters

    check_writable(args.out)
    segments = [read_clusters(p) for p in args.segments]
    ds = join_clusters(
        segments,
        args.segments,
        {"segments": list(args.segments)},
        command_line("join-clusters", sys.argv[2:]),
    )
    write_dataset(ds, args.out)
    print(f"{ds.attrs['n_snapshots']} snapshots of {len(segments)} segments -> {args.out}")
    return 0


COMMANDS = {
    "clusters": (add_clusters_arguments, run_clusters),
    "join-clusters": (add_join_clusters_arguments, run_join_clusters),
}
