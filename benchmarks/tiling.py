"""Force tiling: time per snapshot against N, with its errors.

    python benchmarks/tiling.py [--quick]

Synthetic networks (tests/test_tiling.py): random periodic points with radii 1 and 1.4, forces
the differences of known random face heights plus imposed lattice jumps, a random body-force
gradient added; the error is the largest deviation of the recovered heights (up to one constant)
and lattice from the imposed ones, relative to the height scale. The imported LF_DEM sample
(N = 500) adds the closure and lattice-against-virial residuals of real data. Times are medians
over snapshots (repeats) of `tile_snapshot`, with the weighted Delaunay step apart.
Writes benchmarks/out/tiling.csv.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # tests.support.networks: the synthetic networks the tests use

from forcespace.delaunay import lees_edwards_cell, periodic_weighted_delaunay  # noqa: E402
from forcespace.tiling.tiles import tile_snapshot  # noqa: E402


def synthetic_rows(n, repeats):
    from tests.support.networks import net_sum, random_network

    rows = []
    for seed in range(repeats):
        net, h, gamma, _ = random_network(n=n, seed=100 + seed)
        rng = np.random.default_rng(seed)
        q = rng.normal(size=(n, 2)) * 3.0
        loaded = dict(net, force=net["force"] + q[net["pair_i"]] - q[net["pair_j"]])
        body = -net_sum(n, loaded["pair_i"], loaded["pair_j"], loaded["force"])
        t0 = time.perf_counter()
        periodic_weighted_delaunay(
            net["position"], lees_edwards_cell(net["box"], net["shift"]), net["radius"]
        )
        t_tri = time.perf_counter() - t0
        t0 = time.perf_counter()
        til = tile_snapshot(**loaded, body_force=body)
        t_all = time.perf_counter() - t0
        reps = np.unique(til.void_of_face, return_index=True)[1]
        scale = np.abs(h).max() + np.abs(gamma).max()
        err_h = np.ptp(til.height - h[reps], axis=0).max() / scale
        err_l = np.abs(til.lattice - gamma).max() / scale
        rows.append((t_all, t_tri, max(err_h, err_l), til.closure_residual, til.lattice_residual, 0.0))
    return rows


def lfdem_rows():
    sample = Path(__file__).resolve().parents[2] / "shared/samples/lfdem"
    tag = "D2N500VF0.78Bidi1.4_0.5Square_1_dst2dsnap_stress2r_shear.dat.gz"
    if not (sample / f"par_{tag}").exists():
        return []
    from forcespace.simulate.dataset import n_snapshots, snapshot
    from forcespace.simulate.lfdem.importer import import_lfdem

    ds = import_lfdem(*(sample / f"{kind}_{tag}" for kind in ("data", "par", "int")))
    radius = ds["radius"].values
    rows = []
    for k in range(n_snapshots(ds)):
        s = snapshot(ds, k)
        t0 = time.perf_counter()
        periodic_weighted_delaunay(s.position, lees_edwards_cell(s.box, s.lees_edwards_shift), radius)
        t_tri = time.perf_counter() - t0
        t0 = time.perf_counter()
        til = tile_snapshot(s.position, radius, s.box, s.lees_edwards_shift, s.pair_i, s.pair_j, s.separation,
                            s.pair_force, s.body_force)  # fmt: skip
        t_all = time.perf_counter() - t0
        rows.append(
            (t_all, t_tri, np.nan, til.closure_residual, til.lattice_residual, til.unplaced_force_fraction)
        )
    return rows


def summarise(name, n, rows):
    a = np.array(rows, dtype=float)
    return {
        "data": name,
        "n": n,
        "snapshots": len(a),
        "seconds_per_snapshot": float(np.median(a[:, 0])),
        "delaunay_seconds": float(np.median(a[:, 1])),
        "max_height_lattice_error": float(np.nanmax(a[:, 2])) if np.isfinite(a[:, 2]).any() else float("nan"),
        "max_closure_residual": float(a[:, 3].max()),
        "max_lattice_residual": float(a[:, 4].max()),
        "max_unplaced_fraction": float(a[:, 5].max()),
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, no N = 8000")
    args = parser.parse_args(argv)
    repeats = 2 if args.quick else 5
    sizes = [500, 2000] if args.quick else [500, 2000, 8000]
    table = [summarise("synthetic", n, synthetic_rows(n, repeats)) for n in sizes]
    real = lfdem_rows()
    if real:
        table.insert(1, summarise("LF_DEM sample", 500, real))
    print(f"{'data':<14} {'N':>5} {'snaps':>5} {'s/snapshot':>10} {'Delaunay s':>10} {'height err':>10} "
          f"{'closure':>9} {'lattice':>9} {'unplaced':>9}")  # fmt: skip
    for r in table:
        print(
            f"{r['data']:<14} {r['n']:>5} {r['snapshots']:>5} {r['seconds_per_snapshot']:>10.3f} "
            f"{r['delaunay_seconds']:>10.3f} {r['max_height_lattice_error']:>10.1e} "
            f"{r['max_closure_residual']:>9.1e} {r['max_lattice_residual']:>9.1e} "
            f"{r['max_unplaced_fraction']:>9.1e}"
        )
    out = ROOT / "benchmarks" / "out"
    out.mkdir(exist_ok=True)
    with open(out / "tiling.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(table[0]))
        writer.writeheader()
        writer.writerows(table)
    ok = all(r["max_closure_residual"] < 1e-11 and r["max_lattice_residual"] < 1e-10 for r in table)
    print("closure at round-off and lattice = virial to 1e-10:", "met" if ok else "NOT met")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
