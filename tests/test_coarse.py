"""Coarse-graining of height vertices on synthetic tiles.nc files.

The fixture writes a tiles.nc that follows the tiling contract from clustered random points in an
oblique lattice cell, so the stage is tested before (and independently of) the tiling stage.
"""

import numpy as np
import pytest
import xarray as xr

from forcespace.cli import main
from forcespace.errors import ContractError
from forcespace.io import write_dataset
from forcespace.potential.coarse import coarse_grain, snapshot_rng
from forcespace.potential.correlation import cell_widths
from forcespace.potential.dataset import read_coarse, read_points
from tests.support.tiles import OBLIQUE, clustered_points, make_tiles, periodic_distances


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
