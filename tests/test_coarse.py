"""Coarse-graining of height vertices (issue 5, item 1) on synthetic tiles.nc files.

The fixture writes a tiles.nc that follows the tiling contract from clustered random points in an
oblique lattice cell, so the stage is tested before (and independently of) the tiling stage.
"""

import numpy as np
import pytest
import xarray as xr

from forcespace.cli import main
from forcespace.errors import ContractError
from forcespace.io import global_attrs, write_dataset
from forcespace.potential.coarse import coarse_grain, read_coarse, read_points, snapshot_rng
from forcespace.potential.correlation import cell_widths, fractional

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
    hs = "F0*sigma_xy/sigma0"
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


@pytest.mark.parametrize("l_bin", [0.5, 1.1, 2.0])
def test_kept_far_apart_and_dropped_covered(l_bin):
    rng = np.random.default_rng(3)
    pts = clustered_points(rng, OBLIQUE)
    assert l_bin < cell_widths(OBLIQUE).min() / 2  # m = 2 images in the brute force suffice
    kept = coarse_grain(pts, OBLIQUE, l_bin, np.random.default_rng(7))
    dropped = np.setdiff1d(np.arange(len(pts)), kept)
    d_kk = periodic_distances(pts[kept], pts[kept], OBLIQUE)
    np.fill_diagonal(d_kk, np.inf)
    assert d_kk.min() >= l_bin
    # maximality: every dropped vertex was blocked by a kept one closer than l_bin
    assert periodic_distances(pts[dropped], pts[kept], OBLIQUE).min(axis=1).max() < l_bin
    assert 0 < len(kept) < len(pts)


def test_across_the_periodic_boundary():
    """Two points close only through an image of the oblique cell: exactly one survives."""
    lat = OBLIQUE
    a = 0.02 * lat[0] + 0.5 * lat[1]
    b = a - 0.04 * lat[0] + 3 * lat[1]  # 0.04 |lat[0]| apart, three cells away
    assert np.linalg.norm(a - b) > 10
    kept = coarse_grain(np.array([a, b]), lat, 1.1, np.random.default_rng(0))
    assert len(kept) == 1


def test_same_seed_same_result_other_seed_other_result():
    pts = clustered_points(np.random.default_rng(1), OBLIQUE)
    k1 = coarse_grain(pts, OBLIQUE, 1.1, snapshot_rng(5, 0))
    k2 = coarse_grain(pts, OBLIQUE, 1.1, snapshot_rng(5, 0))
    k3 = coarse_grain(pts, OBLIQUE, 1.1, snapshot_rng(6, 0))
    np.testing.assert_array_equal(k1, k2)
    assert not np.array_equal(k1, k3)


def test_tiny_l_bin_keeps_everything():
    pts = clustered_points(np.random.default_rng(2), OBLIQUE)
    d = periodic_distances(pts, pts, OBLIQUE)
    np.fill_diagonal(d, np.inf)
    kept = coarse_grain(pts, OBLIQUE, 0.5 * d.min(), np.random.default_rng(0))
    np.testing.assert_array_equal(kept, np.arange(len(pts)))


def test_large_l_bin_few_images():
    """l_bin above half the cell width (stencil wraps onto the same cells): still no close pair."""
    pts = clustered_points(np.random.default_rng(4), OBLIQUE, n_clusters=10)
    l_bin = 0.8 * cell_widths(OBLIQUE).min()
    kept = coarse_grain(pts, OBLIQUE, l_bin, np.random.default_rng(1))
    d = periodic_distances(pts[kept], pts[kept], OBLIQUE)
    np.fill_diagonal(d, np.inf)
    assert d.min() >= l_bin and len(kept) >= 1


def test_stage_round_trip(tmp_path):
    tiles = tmp_path / "tiles.nc"
    blocks = make_tiles(tiles)
    out = tmp_path / "coarse.nc"
    assert main(["coarse-grain", str(tiles), "--l-bin", "1.1", "--seed", "3", "--out", str(out)]) == 0
    ds, points, lattices = read_coarse(out)
    assert ds.attrs["l_bin"] == 1.1 and ds.attrs["phi"] == 0.78 and ds["height"].attrs["units"]
    for k, block in enumerate(blocks):
        src = ds["source_vertex"].values[np.cumsum([0, *ds["point_count"].values])[k] :][: len(points[k])]
        np.testing.assert_array_equal(points[k], block[src])
        np.testing.assert_array_equal(src, coarse_grain(block, lattices[k], 1.1, snapshot_rng(3, k)))
    # the same command again gives the same file content
    out2 = tmp_path / "coarse2.nc"
    main(["coarse-grain", str(tiles), "--l-bin", "1.1", "--seed", "3", "--out", str(out2)])
    np.testing.assert_array_equal(read_coarse(out2)[0]["height"].values, ds["height"].values)


def test_bad_input_named_and_no_output(tmp_path, capsys):
    tiles = tmp_path / "tiles.nc"
    make_tiles(tiles)
    ds = xr.open_dataset(tiles).load()
    ds["lattice"].values[1] = 0.0
    bad = tmp_path / "bad.nc"
    write_dataset(ds, bad)
    with pytest.raises(ContractError, match=r"bad\.nc.*'lattice'.*snapshot 1"):
        read_points(bad)
    out = tmp_path / "coarse.nc"
    assert main(["coarse-grain", str(bad), "--out", str(out)]) == 2
    assert "lattice" in capsys.readouterr().err and not out.exists()
    assert main(["coarse-grain", str(tiles), "--l-bin", "-1", "--out", str(out)]) == 2
    assert not out.exists()
    missing = ds.drop_vars("vertex_count")
    write_dataset(missing, tmp_path / "missing.nc")
    with pytest.raises(ContractError, match="vertex_count.*missing"):
        read_points(tmp_path / "missing.nc")
