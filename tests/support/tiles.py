"""Synthetic tiles.nc files (clustered height vertices in an oblique lattice cell, following the
tiling contract) and a brute-force periodic distance, for the coarse-graining and potential tests."""

import numpy as np
import xarray as xr

from forcespace.io import global_attrs, write_dataset
from forcespace.potential.correlation import fractional
from forcespace.units import HEIGHT_UNIT

OBLIQUE = np.array([[7.0, 0.6], [2.5, 6.0]])


def clustered_points(rng, lattice, n_clusters=40, per_cluster=12, spread=0.15):
    """Tight clusters (like the drag-force clusters of real tilings) around uniform centres."""
    centres = rng.uniform(0, 1, (n_clusters, 2)) @ lattice
    pts = centres[:, None, :] + rng.normal(0, spread, (n_clusters, per_cluster, 2))
    # shift some by lattice vectors: heights are periodic and need not lie in the first cell
    shifts = rng.integers(-2, 3, (n_clusters, per_cluster, 2)) @ lattice
    return (pts + shifts).reshape(-1, 2)


def make_tiles(path, n_snapshots=3, seed=0, lattice=OBLIQUE, phi=0.78, sigma=2.0, **kw):
    rng = np.random.default_rng(seed)
    blocks = [clustered_points(rng, lattice, **kw) for _ in range(n_snapshots)]
    counts = np.array([len(b) for b in blocks])
    height = np.concatenate(blocks)
    lat = np.repeat(lattice[None], n_snapshots, axis=0)
    hs = HEIGHT_UNIT
    ds = xr.Dataset(
        {
            "vertex_count": ("snapshot", counts, {"units": "1", "sample_dimension": "vertex"}),
            "height": (("vertex", "xy"), height, {"units": hs}),
            "height_raw": (("vertex", "xy"), height * sigma, {"units": "F0"}),
            "lattice": (("snapshot", "lattice_vector", "xy"), lat, {"units": hs}),
            "lattice_raw": (("snapshot", "lattice_vector", "xy"), lat * sigma, {"units": "F0"}),
            "snapshot_strain": ("snapshot", 1.0 + 0.25 * np.arange(n_snapshots), {"units": "1"}),
            "closure_residual": ("snapshot", np.zeros(n_snapshots), {"units": "F0"}),
            "lattice_residual": ("snapshot", np.zeros(n_snapshots), {"units": "F0"}),
            "unplaced_force_fraction": ("snapshot", np.zeros(n_snapshots), {"units": "1"}),
        }
    )
    ds.attrs.update(global_attrs("synthetic tiles", {"seed": seed}, seed, "test fixture"))
    ds.attrs.update(phi=phi, sigma=sigma, height_scale=sigma, N=500)
    write_dataset(ds, path)
    return blocks


def periodic_distances(a, b, lattice):
    """All-image minimum distance between every point of a and every point of b (brute force)."""
    xa = fractional(a, lattice) @ lattice
    xb = fractional(b, lattice) @ lattice
    m = 2
    shifts = np.array([i * lattice[0] + j * lattice[1] for i in range(-m, m + 1) for j in range(-m, m + 1)])
    d = xa[:, None, None, :] - xb[None, :, None, :] + shifts[None, None]
    return np.sqrt((d**2).sum(-1)).min(-1)
