"""Command line of the clusters stage: clusters (paper Sec. IV, Figs. 6, 7)."""

from __future__ import annotations

import sys
import time

import numpy as np

from forcespace.units import HEIGHT_UNIT


def add_clusters_arguments(parser):
    parser.add_argument("sim", help="input sim.nc (particle centres, Lees-Edwards box)")
    parser.add_argument("tiles", help="input tiles.nc of the same run (height vertices, lattice)")
    parser.add_argument("--out", required=True, help="output clusters.nc")
    parser.add_argument(
        "--s-real",
        nargs=3,
        type=float,
        default=[0.0, 4.0, 401],
        metavar=("MIN", "MAX", "COUNT"),
        help="grid of probing radii in real space, a (default 0 4 401)",
    )
    parser.add_argument(
        "--s-force",
        nargs=3,
        type=float,
        default=[0.0, 3.0, 601],
        metavar=("MIN", "MAX", "COUNT"),
        help="grid of probing radii in force space, h* (default 0 3 601)",
    )
    parser.add_argument(
        "--smoothing-real",
        type=float,
        default=0.03,
        help="Gaussian standard deviation for dN_c/ds in real space, a (default 0.03)",
    )
    parser.add_argument(
        "--smoothing-force",
        type=float,
        default=0.05,
        help="Gaussian standard deviation for dN_c/ds* in force space, h* (default 0.05)",
    )


def _grid(values, name):
    from forcespace.errors import UserError

    lo, hi, count = values
    if not (
        np.isfinite(lo) and np.isfinite(hi) and lo >= 0 and hi > lo and count >= 2 and count == int(count)
    ):
        raise UserError(f"--{name}: need 0 <= MIN < MAX and an integer COUNT >= 2, got {values}")
    return np.linspace(lo, hi, int(count))


def cluster_lengths(sim, tiles, source=("sim.nc", "tiles.nc")):
    """Per-snapshot sorted MST lengths in real space (a) and force space (h*), and point counts."""
    from forcespace.clusters.mst import mst_lengths
    from forcespace.delaunay import lees_edwards_cell
    from forcespace.errors import ContractError
    from forcespace.tiling.tiles import tile_block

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


def run_clusters(args) -> int:
    """Cluster counts N_c(s) in real space (particle centres) and force space (height vertices).

    N_c(s) = N - #(MST edges <= s) for every s from one periodic minimum spanning tree per snapshot
    (exactly DBSCAN with min_samples = 1), averaged over snapshots with standard errors, on the grids
    s_real (a) and s_force (h*), with dN_c/ds: the derivative of N_c convolved with a Gaussian of the
    stated standard deviation. Writes clusters.nc (docs/contracts.md "clusters.nc").
    """
    import xarray as xr

    from forcespace.clusters.mst import mean_curves
    from forcespace.errors import UserError
    from forcespace.io import check_writable, global_attrs, write_dataset
    from forcespace.simulate.simfile import read_sim
    from forcespace.tiling.tiles import read_tiles

    s_real, s_force = _grid(args.s_real, "s-real"), _grid(args.s_force, "s-force")
    for name in ("smoothing_real", "smoothing_force"):
        if not getattr(args, name) > 0:
            raise UserError(f"--{name.replace('_', '-')} must be > 0, got {getattr(args, name)}")
    check_writable(args.out)
    sim, tiles = read_sim(args.sim), read_tiles(args.tiles)
    t0 = time.perf_counter()
    real, force, n_force = cluster_lengths(sim, tiles, (args.sim, args.tiles))
    n = int(sim.attrs["N"])
    cr = mean_curves(real, [n] * len(real), s_real, args.smoothing_real)
    cf = mean_curves(force, n_force, s_force, args.smoothing_force)
    dt = time.perf_counter() - t0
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
            "snapshot_strain": ("snapshot", sim["snapshot_strain"].values, {"units": "1"}),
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
    params = {
        "sim": str(args.sim),
        "tiles": str(args.tiles),
        "s_real": list(args.s_real),
        "s_force": list(args.s_force),
        "smoothing_real": args.smoothing_real,
        "smoothing_force": args.smoothing_force,
    }
    ds.attrs.update(
        global_attrs(
            "forcespace cluster counts N_c(s)",
            params,
            sim.attrs.get("seed"),
            "python -m forcespace clusters " + " ".join(sys.argv[2:]),
        )
    )
    ds.attrs.update(
        phi=float(sim.attrs["phi"]),
        sigma=float(sim.attrs["sigma"]),
        N=n,
        smoothing_real=args.smoothing_real,
        smoothing_force=args.smoothing_force,
        n_snapshots=len(real),
        seconds=dt,
        derivative=deriv,
    )
    write_dataset(ds, args.out)
    print(
        f"{len(real)} snapshots, N = {n}, {n_force.mean() if len(n_force) else 0:.0f} vertices on average, "
        f"{dt:.2f} s -> {args.out}"
    )
    return 0


def read_clusters(path):
    """Open and validate a clusters.nc (curves are NaN when the run stored no snapshot)."""
    from forcespace.errors import ContractError
    from forcespace.io import open_dataset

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


COMMANDS = {"clusters": (add_clusters_arguments, run_clusters)}
