"""Coarse-grain height vertices: random sequential selection at a minimum periodic distance l_bin.

Per snapshot (paper Sec. V): visit the vertices in a seeded random order and keep one when its
periodic distance (all images of the tiling's lattice cell) to every vertex already kept is at
least l_bin (h* units); everything else is dropped. A cell list with cells at least l_bin wide
makes it O(n). Reads tiles.nc, writes coarse.nc (both through `forcespace.potential.dataset`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numba
import numpy as np
import xarray as xr

from forcespace.potential.correlation import cell_grid, fractional
from forcespace.potential.dataset import build_coarse_dataset, read_points


@numba.njit(cache=True)
def _select(xy, frac, lattice, visit, l_bin, n0, n1, reach0, reach1, target):
    """Keep mask of the points visited in order `visit`, each kept when at least l_bin from every
    kept one; stops once `target` are kept."""
    head = -np.ones(n0 * n1, np.int64)
    nxt = -np.ones(xy.shape[0], np.int64)
    keep = np.zeros(xy.shape[0], np.bool_)
    l2 = l_bin * l_bin
    kept = 0
    for i in visit:
        if kept >= target:
            break
        c0 = min(int(frac[i, 0] * n0), n0 - 1)
        c1 = min(int(frac[i, 1] * n1), n1 - 1)
        free = True
        for o0 in range(-reach0, reach0 + 1):
            if not free:
                break
            u0 = c0 + o0
            s0 = u0 // n0
            for o1 in range(-reach1, reach1 + 1):
                u1 = c1 + o1
                s1 = u1 // n1
                # the kept points of cell (u0, u1) unwrapped: the wrapped cell shifted by (s0, s1)
                sx = s0 * lattice[0, 0] + s1 * lattice[1, 0]
                sy = s0 * lattice[0, 1] + s1 * lattice[1, 1]
                j = head[(u0 - s0 * n0) * n1 + (u1 - s1 * n1)]
                while j >= 0:
                    dx = xy[j, 0] + sx - xy[i, 0]
                    dy = xy[j, 1] + sy - xy[i, 1]
                    if dx * dx + dy * dy < l2:
                        free = False
                        break
                    j = nxt[j]
                if not free:
                    break
        if free:
            keep[i] = True
            kept += 1
            cell = c0 * n1 + c1
            nxt[i] = head[cell]
            head[cell] = i
    return keep


def _sequential(points, lattice, l_bin: float, visit, target: int) -> np.ndarray:
    """Indices (ascending) kept by sequential selection at distance l_bin in the order `visit`."""
    if not l_bin > 0:
        raise ValueError(f"l_bin must be > 0, got {l_bin}")
    points = np.asarray(points, dtype=float)
    if len(points) == 0:
        return np.zeros(0, np.int64)
    lattice = np.ascontiguousarray(lattice, dtype=float)
    frac = fractional(points, lattice)
    xy = np.ascontiguousarray(frac @ lattice)
    n, reach = cell_grid(lattice, l_bin)
    visit = np.asarray(visit, dtype=np.int64)
    args = (float(l_bin), int(n[0]), int(n[1]), int(reach[0]), int(reach[1]), int(target))
    return np.flatnonzero(_select(xy, frac, lattice, visit, *args))


def coarse_grain(points, lattice, l_bin: float, rng: np.random.Generator) -> np.ndarray:
    """Indices (ascending) of the vertices kept by random sequential selection at distance l_bin.

    points: (n, 2) heights (h*, any periodic copy); lattice: (2, 2) cell vectors as rows (h*).
    """
    n = len(points)
    return _sequential(points, lattice, l_bin, rng.permutation(n) if n else np.zeros(0, np.int64), n)


def snapshot_rng(seed: int, k: int) -> np.random.Generator:
    """Independent stream per snapshot: the result of snapshot k does not depend on the others.

    It draws the selection order of snapshot k's height vertices (n_k, 2) in h*.
    """
    return np.random.default_rng([int(seed), int(k)])


#: potential.nc's `null_model` of `matched_null` (claim (e) uses no other: statistics version 3)
NULL_MODEL = "matched kept count"
#: third entry of the seed of the null model's streams, so they never coincide with `snapshot_rng`
NULL_STREAM = 7
#: the null's random sequential addition starts afresh when this many uniform candidates per point
#: to place did not reach the target (the addition is then jammed below it), at most NULL_RESTARTS
#: times; the data's kept densities, 0.4-0.5 of a cell's area in disks of diameter l_bin, are below
#: RSA's jamming coverage 0.547, but a small cell's jammed count scatters around it
NULL_ATTEMPTS_PER_POINT = 256
NULL_RESTARTS = 20


def random_sequential_addition(target: int, lattice, l_bin: float, rng: np.random.Generator) -> np.ndarray:
    """`target` points uniform in the cell `lattice` (h*) at periodic distances >= l_bin, placed by
    random sequential addition: uniform candidates in order, each kept when at least l_bin from
    every kept one, until `target` are kept (the rule `coarse_grain` applies to the vertices).
    Returns the (m, 2) kept points: m = target unless every one of NULL_RESTARTS additions jammed
    below it, then the largest set of them."""
    lattice = np.asarray(lattice, dtype=float)
    target = int(target)
    best = np.zeros((0, 2))
    if target <= 0:
        return best
    for _ in range(NULL_RESTARTS):
        candidates = rng.uniform(0.0, 1.0, (16 * target + 64, 2)) @ lattice
        while True:
            kept = candidates[_sequential(candidates, lattice, l_bin, np.arange(len(candidates)), target)]
            if len(kept) >= target:
                return kept
            if len(candidates) >= NULL_ATTEMPTS_PER_POINT * target:
                break
            # more candidates after the same ones: the kept set only grows
            candidates = np.concatenate([candidates, rng.uniform(0.0, 1.0, (len(candidates), 2)) @ lattice])
        best = kept if len(kept) > len(best) else best
    return best


def matched_null(
    kept_counts, lattices, l_bin: float, seed: int, realizations: int = 1, first: int = 0
) -> list[list[np.ndarray]]:
    """The null model of the coarse-grained vertices, matched on what the data keep: per snapshot k
    and realization r, kept_counts[k] points (the data's kept count) placed in the cell lattices[k]
    (h*) by `random_sequential_addition` at the same l_bin, from the stream (seed, k, NULL_STREAM, r),
    k counted in the run from `first` (a segment's first snapshot). Returns, per snapshot, the
    `realizations` (m_k, 2) point sets.

    Random sequential selection of structureless points already makes a g*(h) with a hole below
    l_bin and a peak just above it whose height is set by the kept density; with the density the
    data keep, V* - V*_null is what the vertices add to it. (Coarse-graining as many uniform points
    as there are vertices keeps more than the clustered vertices do, a denser null with a higher
    peak.)"""
    if realizations < 1:
        raise ValueError(f"need at least one realization of the null model, got {realizations}")
    out = []
    for k, (m, lattice) in enumerate(zip(kept_counts, lattices, strict=True)):
        streams = (np.random.default_rng([int(seed), first + k, NULL_STREAM, r]) for r in range(realizations))
        out.append([random_sequential_addition(m, lattice, l_bin, rng) for rng in streams])
    return out


@dataclass
class CoarseGrainResult:
    """coarse.nc of one state point, with the vertex counts before and after and the time spent."""

    dataset: xr.Dataset
    n_snapshots: int
    n_in: int
    n_out: int
    seconds: float


def coarse_grain_tiles(tiles, l_bin: float, seed: int, history: str) -> CoarseGrainResult:
    """coarse.nc of tiles.nc `tiles`: every snapshot coarse-grained at l_bin (h*) with stream (seed, k)
    for snapshot k (`coarse_grain`, `snapshot_rng`); `history` goes into the global attributes."""
    ds, points, lattices = read_points(tiles)
    coarse_grain(np.zeros((1, 2)), np.eye(2), 0.5, np.random.default_rng(0))  # load the compiled code
    t0 = time.perf_counter()
    kept = [
        coarse_grain(p, lat, l_bin, snapshot_rng(seed, k))
        for k, (p, lat) in enumerate(zip(points, lattices, strict=True))
    ]
    elapsed = time.perf_counter() - t0
    n_in = sum(len(p) for p in points)
    n_out = sum(len(k) for k in kept)
    attrs = {key: ds.attrs[key] for key in ("phi", "sigma", "N", "height_scale") if key in ds.attrs}
    attrs["source"] = str(tiles)
    attrs["kept_fraction"] = n_out / n_in if n_in else 0.0
    params = {"l_bin": l_bin, "seed": seed, "tiles": str(tiles)}
    out = build_coarse_dataset(
        kept, points, lattices, ds["snapshot_strain"].values, l_bin, attrs, params, seed, history
    )
    return CoarseGrainResult(out, len(points), n_in, n_out, elapsed)
