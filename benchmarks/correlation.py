"""g(h) of forcespace.potential.correlation against freud's RDF, and the cost of coarse-graining per snapshot.

    python benchmarks/correlation.py [--quick]

1. Pair counts and time at 1,000 to 8,000 points in an oblique (triclinic) periodic cell, both on
   one thread. freud works in float32, so for identical counts the points sit on a grid of 1/8 in
   a 128-wide cell with bins of 1/8: every coordinate, difference and squared distance is exact in
   float32, and no distance falls within round-off of a bin edge except exactly on it, where both
   codes agree. freud counts ordered pairs, forcespace unordered ones: freud = 2 x forcespace.
   A second table uses uniform random (float64) points: counts then differ only for the few pairs
   within float32 round-off of a bin edge.
2. Coarse-graining (random sequential selection at l_bin = 1.1) time per snapshot for clustered
   height-vertex sets of 500 to 8,000 vertices.
Writes benchmarks/out/correlation.csv and benchmarks/out/coarse_grain.csv; exit 1 when the counts
differ or forcespace is less than 3 times faster than freud.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

import numpy as np

from forcespace.potential.coarse import coarse_grain
from forcespace.potential.correlation import pair_histogram

OUT = Path(__file__).resolve().parent / "out"
L, XY = 128.0, 0.25  # freud Box(Lx=L, Ly=L, xy=XY): a1 = (L, 0), a2 = (XY L, L)
LATTICE = np.array([[L, 0.0], [XY * L, L]])
R_MAX, BINS = 8.0, 64


def best_of(fn, repeats):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def grid_points(n, rng):
    """n distinct points on the 1/8 grid of the fundamental cell, centred as freud expects."""
    sites = rng.choice(int(L * 8) ** 2, size=n, replace=False)
    frac = np.stack([sites // int(L * 8), sites % int(L * 8)], axis=1) / (L * 8)
    pts = (frac - 0.5) @ LATTICE  # inside freud's box (origin at the centre), exact in float32
    return pts


def freud_counts(freud, pts):
    box = freud.box.Box(Lx=L, Ly=L, xy=XY, is2D=True)
    p3 = np.zeros((len(pts), 3), dtype=np.float32)
    p3[:, :2] = pts
    rdf = freud.density.RDF(bins=BINS, r_max=R_MAX)

    def run():
        rdf.compute((box, p3), reset=True)
        return np.asarray(rdf.bin_counts).astype(np.int64)

    return run


def bench_rdf(sizes, repeats, rng, writer):
    try:
        import freud
    except ImportError:
        print("freud not installed (pip install -r benchmarks/requirements.txt): timing forcespace alone")
        freud = None
    if freud is not None:
        freud.parallel.set_num_threads(1)
    pair_histogram(grid_points(100, rng), LATTICE, R_MAX, BINS)  # compile / load the numba cache
    ok = True
    print(
        f"\ng(h) pair counts, oblique cell {L:g} x {L:g} (xy = {XY}), r_max = {R_MAX}, {BINS} bins, 1 thread"
    )
    print(
        f"{'points':>7} {'kind':>6} {'pairs':>10} {'forcespace ms':>14} {'freud ms':>9} {'speed-up':>9} "
        f"{'differing bins':>15} {'|diff| pairs':>13}"
    )
    for n in sizes:
        for kind in ("grid", "random"):
            pts = grid_points(n, rng) if kind == "grid" else (rng.uniform(0, 1, (n, 2)) - 0.5) @ LATTICE
            t_fs, ours = best_of(lambda pts=pts: pair_histogram(pts, LATTICE, R_MAX, BINS), repeats)
            if freud is not None:
                t_fr, theirs = best_of(freud_counts(freud, pts), repeats)
                diff = theirs - 2 * ours
                nbins, npairs = int(np.count_nonzero(diff)), int(np.abs(diff).sum() // 2)
                speed = t_fr / t_fs
                if kind == "grid":
                    ok &= nbins == 0 and speed >= 3
            else:
                t_fr, nbins, npairs, speed = float("nan"), -1, -1, float("nan")
            print(
                f"{n:>7} {kind:>6} {int(ours.sum()):>10} {1e3 * t_fs:>14.2f} {1e3 * t_fr:>9.2f} "
                f"{speed:>9.1f} {nbins:>15} {npairs:>13}"
            )
            writer.writerow([n, kind, int(ours.sum()), t_fs, t_fr, speed, nbins, npairs])
    return ok


def clustered(n, rng, lattice, per_cluster=10, spread=0.15):
    centres = rng.uniform(0, 1, (n // per_cluster, 2)) @ lattice
    return (centres[:, None] + rng.normal(0, spread, (len(centres), per_cluster, 2))).reshape(-1, 2)


def bench_coarse(sizes, repeats, rng, writer):
    print("\ncoarse-graining per snapshot (l_bin = 1.1 h*), clustered vertices (10 per cluster, spread 0.15)")
    print(f"{'vertices':>9} {'cell side':>10} {'kept':>6} {'ms per snapshot':>16}")
    coarse_grain(clustered(100, rng, np.eye(2) * 5), np.eye(2) * 5, 1.1, rng)  # compile / load cache
    for n in sizes:
        side = np.sqrt(n / 20.0)  # ~ the LF_DEM sample's vertex density in h* (750 vertices, cell ~ 6 h^*2)
        lattice = np.array([[side, 0.0], [0.3 * side, side]])
        pts = clustered(n, rng, lattice)
        t, kept = best_of(
            lambda pts=pts, lat=lattice: coarse_grain(pts, lat, 1.1, np.random.default_rng(1)), repeats
        )
        print(f"{len(pts):>9} {side:>10.2f} {len(kept):>6} {1e3 * t:>16.3f}")
        writer.writerow([len(pts), side, len(kept), t])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer sizes and repeats (under a minute)")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(2026)
    sizes = [1000, 8000] if args.quick else [1000, 2000, 4000, 8000]
    repeats = 3 if args.quick else 7
    OUT.mkdir(exist_ok=True)
    with open(OUT / "correlation.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            [
                "points",
                "kind",
                "pairs",
                "forcespace_s",
                "freud_s",
                "speedup",
                "differing_bins",
                "differing_pairs",
            ]
        )
        ok = bench_rdf(sizes, repeats, rng, w)
    with open(OUT / "coarse_grain.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["vertices", "cell_side", "kept", "seconds_per_snapshot"])
        bench_coarse([500, 2000, 8000] if args.quick else [500, 1000, 2000, 4000, 8000], repeats, rng, w)
    print("\nclaims (grid points): identical pair counts and >= 3x faster than freud:", "yes" if ok else "NO")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
