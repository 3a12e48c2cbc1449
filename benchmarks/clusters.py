"""N_c(s) from one periodic MST against scikit-learn DBSCAN(min_samples=1) at 50 values of s.

    python benchmarks/clusters.py [--quick]

Point sets: uniform random points at the number density of a phi = 0.78 bidisperse suspension
(radii 1 and 1.4) in a Lees-Edwards box sheared by half a box, and height-vertex-like clustered
points in an oblique lattice cell. DBSCAN gets the precomputed minimum-image distance matrix
(built in row blocks; its cost is reported apart). The MST route is timed end to end (Delaunay of
the images, minimum-image lengths, Kruskal, counts at the 50 radii; median of three runs); its
error is the largest count difference against DBSCAN, which must be 0. Writes benchmarks/out/clusters.csv.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

import numpy as np

from forcespace.clusters.counts import cluster_counts
from forcespace.clusters.mst import mst_lengths
from forcespace.delaunay import lees_edwards_cell, periodic_distance


def real_space(n, rng):
    side = np.sqrt(n * np.pi * (1 + 1.4**2) / 2 / 0.78)
    cell = lees_edwards_cell([side, side], side / 2)
    return rng.uniform(0, 1, (n, 2)) @ cell, cell, np.linspace(0.05, 1.6, 50)


def force_space(n, rng):
    side = 0.35 * np.sqrt(n)  # about 7 h* for 400 vertices
    cell = np.array([[side, 0.3 * side], [-0.4 * side, 1.1 * side]])
    centres = rng.uniform(0, 1, (n // 8, 2)) @ cell
    pts = centres[rng.integers(0, len(centres), n)] + rng.normal(
        scale=0.05 * side / np.sqrt(n / 8), size=(n, 2)
    )
    return pts, cell, np.linspace(0.002, 0.6, 50)


def distance_matrix(points, cell, block=500):
    d = np.empty((len(points), len(points)))
    for lo in range(0, len(points), block):
        d[lo : lo + block] = periodic_distance(points[lo : lo + block, None, :], points[None, :, :], cell)
    return d


def run_case(kind, make, n, rng, dbscan):
    points, cell, s = make(n, rng)
    mst_lengths(points[:100], cell)  # compile outside the timing
    times = []
    for _ in range(3):  # median of three: the machine is shared
        t0 = time.perf_counter()
        lengths = mst_lengths(points, cell)
        counts = cluster_counts(lengths, n, s)
        times.append(time.perf_counter() - t0)
    t_mst = float(np.median(times))
    t0 = time.perf_counter()
    d = distance_matrix(points, cell)
    t_matrix = time.perf_counter() - t0
    model = dbscan(min_samples=1, metric="precomputed")
    t0 = time.perf_counter()
    ref = np.array([model.set_params(eps=float(e)).fit(d).labels_.max() + 1 for e in s])
    t_db = time.perf_counter() - t0
    return {
        "points": kind,
        "n": n,
        "n_s": len(s),
        "mst_s": t_mst,
        "dbscan_s": t_db,
        "matrix_s": t_matrix,
        "speedup": t_db / t_mst,
        "speedup_with_matrix": (t_db + t_matrix) / t_mst,
        "max_count_error": int(np.abs(counts - ref).max()),
        "counts_range": f"{counts.min()}-{counts.max()}",
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="2,000 points only")
    args = parser.parse_args(argv)
    from sklearn.cluster import DBSCAN

    rng = np.random.default_rng(1)
    sizes = [2000] if args.quick else [2000, 8000]
    rows = [run_case(kind, make, n, rng, DBSCAN) for n in sizes for kind, make in
            (("real space", real_space), ("force space", force_space))]  # fmt: skip
    head = f"{'points':<12} {'N':>6} {'n_s':>4} {'MST s':>8} {'DBSCAN s':>9} {'matrix s':>9} "
    print(head + f"{'speedup':>8} {'+matrix':>8} {'max |dN_c|':>10}")
    for r in rows:
        print(
            f"{r['points']:<12} {r['n']:>6} {r['n_s']:>4} {r['mst_s']:>8.3f} {r['dbscan_s']:>9.2f} "
            f"{r['matrix_s']:>9.2f} {r['speedup']:>8.0f} {r['speedup_with_matrix']:>8.0f} "
            f"{r['max_count_error']:>10}"
        )
    out = Path(__file__).resolve().parent / "out"
    out.mkdir(exist_ok=True)
    with open(out / "clusters.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    ok = all(r["max_count_error"] == 0 and r["speedup"] >= 30 for r in rows)
    print("target (identical counts, >= 30x faster than DBSCAN at 50 s):", "met" if ok else "NOT met")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
