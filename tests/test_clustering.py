"""N_c(s) from one periodic MST against scikit-learn DBSCAN(min_samples=1) with periodic distances.

DBSCAN sees a precomputed matrix of `periodic_distance` (checked here against a brute-force
image search), so "exact" means identical integer counts at every s, ties included (s equal to
tree lengths, square lattice).
"""

import numpy as np
import pytest

from forcespace.clusters.counts import cluster_counts, mean_curves, smoothed_derivative
from forcespace.clusters.mst import mst_lengths
from forcespace.delaunay import periodic_distance

sklearn_cluster = pytest.importorskip("sklearn.cluster", reason="scikit-learn is a test dependency")


def dbscan_counts(points, cell, s_values):
    d = periodic_distance(points[:, None, :], points[None, :, :], cell)
    model = sklearn_cluster.DBSCAN(min_samples=1, metric="precomputed")
    return np.array([model.set_params(eps=float(s)).fit(d).labels_.max() + 1 for s in s_values])


def s_values(lengths, count=50):
    """50 probing radii: a grid over the whole curve and exact tree lengths (ties with <=)."""
    grid = np.linspace(lengths.min() * 0.5 + 1e-9, lengths.max() * 1.05, count - 12)
    exact = lengths[np.linspace(0, len(lengths) - 1, 12).astype(int)]
    return np.concatenate([grid, exact])


CELLS = {
    "square": np.array([[25.0, 0.0], [0.0, 25.0]]),
    "lees_edwards": np.array([[25.0, 0.0], [9.0, 22.0]]),
    "oblique_unreduced": np.array([[7.0, -2.0], [30.0, 12.0]]),  # a tiling-like lattice cell
}


@pytest.mark.parametrize("name", list(CELLS))
def test_counts_equal_dbscan_at_50_radii(name):
    cell = CELLS[name]
    rng = np.random.default_rng(len(name))
    pts = rng.uniform(0, 1, (400, 2)) @ cell
    lengths = mst_lengths(pts, cell)
    assert len(lengths) == 399
    s = s_values(lengths)
    assert len(s) == 50
    np.testing.assert_array_equal(cluster_counts(lengths, 400, s), dbscan_counts(pts, cell, s))


def test_clustered_points_with_duplicates_equal_dbscan():
    cell = CELLS["lees_edwards"]
    rng = np.random.default_rng(3)
    centres = rng.uniform(0, 1, (30, 2)) @ cell
    pts = (centres[rng.integers(0, 30, 300)] + rng.normal(scale=0.3, size=(300, 2))) @ np.eye(2)
    pts[:20] = pts[20:40]  # exact duplicates
    pts[40] = pts[41] + cell[0]  # the same point one image away
    lengths = mst_lengths(pts, cell)
    assert np.count_nonzero(lengths == 0) >= 21
    assert cluster_counts(lengths, 300, 0.0) == len(
        np.unique(np.round(pts @ np.linalg.inv(cell) % 1, 12), axis=0)
    )
    s = s_values(lengths[lengths > 0])
    np.testing.assert_array_equal(cluster_counts(lengths, 300, s), dbscan_counts(pts, cell, s))


def test_square_lattice_ties():
    g = np.arange(16) + 0.5  # binary fractions: every bond length is exactly 1
    x, y = np.meshgrid(g, g)
    pts = np.column_stack([x.ravel(), y.ravel()])
    cell = np.diag([16.0, 16.0])
    lengths = mst_lengths(pts, cell)
    np.testing.assert_array_equal(lengths, np.ones(255))
    s = np.array([np.nextafter(1.0, 0), 1.0, 1.5])
    np.testing.assert_array_equal(cluster_counts(lengths, 256, s), [256, 1, 1])
    np.testing.assert_array_equal(dbscan_counts(pts, cell, s), [256, 1, 1])


@pytest.mark.parametrize("n", [2, 5, 70])
def test_sparse_points_in_small_cells(n):
    # few points: tree edges longer than the images reach, more images or all pairs are needed
    cell = np.array([[4.0, 0.0], [1.5, 3.0]]) * (1 + n / 10)
    rng = np.random.default_rng(n)
    pts = rng.uniform(0, 1, (n, 2)) @ cell
    pts[: n // 2] *= 0.2  # a dense corner and sparse rest
    lengths = mst_lengths(pts, cell)
    s = s_values(lengths)
    np.testing.assert_array_equal(cluster_counts(lengths, n, s), dbscan_counts(pts, cell, s))


def test_periodic_distance_against_image_search():
    cell = CELLS["oblique_unreduced"]
    rng = np.random.default_rng(5)
    p, q = rng.uniform(-40, 40, (2, 500, 2))
    m = np.arange(-6, 7)
    shifts = (m[:, None, None] * cell[0] + m[None, :, None] * cell[1]).reshape(-1, 2)
    d = q - p
    d -= np.round(d @ np.linalg.inv(cell)) @ cell  # into the (unreduced) cell, then search images
    brute = np.min(np.linalg.norm(d[:, None, :] + shifts[None], axis=2), axis=1)
    np.testing.assert_allclose(periodic_distance(p, q, cell), brute, rtol=1e-13)


def test_smoothed_derivative_is_derivative_of_smoothed_counts():
    from scipy.special import ndtr

    rng = np.random.default_rng(6)
    lengths = np.sort(rng.gamma(2.0, 0.5, 500))
    width, h = 0.05, 1e-4
    s = np.linspace(0, 3, 61)

    def smoothed(x):  # N_c convolved with the Gaussian
        return 501 - ndtr((x[:, None] - lengths[None, :]) / width).sum(axis=1)

    fd = (smoothed(s + h) - smoothed(s - h)) / (2 * h)
    # central difference error h^2/6 N''' ~ 1e-8 / width^3 * counts: 1e-3 absolute is a safe bound
    np.testing.assert_allclose(smoothed_derivative(lengths, s, width), fd, atol=1e-3)
    with pytest.raises(ValueError, match="smoothing"):
        smoothed_derivative(lengths, s, 0.0)


def test_mean_curves_errors():
    a, b = np.array([0.5, 1.0, 2.0]), np.array([0.7, 0.8, 3.0])
    s = np.array([0.0, 0.6, 1.5, 5.0])
    out = mean_curves([a, b], [4, 4], s, 0.1)
    np.testing.assert_array_equal(out["n_clusters"], [4, 3.5, 2, 1])
    # counts 3 and 4 at s = 0.6: sample std 1/sqrt(2), standard error 1/2
    np.testing.assert_allclose(out["n_clusters_err"], [0, 0.5, 0, 0])
    assert np.isnan(mean_curves([a], [4], s, 0.1)["n_clusters_err"]).all()


def test_gap_wider_than_the_first_margin():
    # two tight clumps half a cell apart: the tree's longest edge exceeds the first image margin
    rng = np.random.default_rng(8)
    cell = np.array([[100.0, 0.0], [20.0, 100.0]])
    pts = np.concatenate([rng.normal(scale=0.5, size=(60, 2)) + 10, rng.normal(scale=0.5, size=(60, 2)) + 60])
    lengths = mst_lengths(pts, cell)
    assert lengths[-1] > 4 * np.sqrt(1e4 / 120)  # longer than the default margin
    s = s_values(lengths)
    np.testing.assert_array_equal(cluster_counts(lengths, 120, s), dbscan_counts(pts, cell, s))


def test_clusters_stage_round_trip(tmp_path):
    from forcespace.cli import main
    from forcespace.clusters.dataset import read_clusters
    from forcespace.delaunay import lees_edwards_cell
    from forcespace.io import write_dataset
    from forcespace.tiling.dataset import read_tiles, tile_block
    from tests.support.networks import as_snapshot, body_force_of, random_network, sim_dataset

    radius = np.where(np.arange(150) % 2, 1.4, 1.0)
    nets = [random_network(n=150, seed=s, radius=radius)[0] for s in (20, 21)]
    snaps = [as_snapshot(net, body_force_of(net), strain=0.5 * k) for k, net in enumerate(nets)]
    sim = write_dataset(sim_dataset(snaps, radius), tmp_path / "sim.nc")
    tiles, out = tmp_path / "tiles.nc", tmp_path / "clusters.nc"
    assert main(["tile", str(sim), "--out", str(tiles)]) == 0
    argv = ["clusters", str(sim), str(tiles), "--s-real", "0.2", "3", "29", "--s-force", "0.01", "2", "21"]
    assert main([*argv, "--out", str(out)]) == 0
    ds, tl = read_clusters(out), read_tiles(tiles)
    for name, var in ds.variables.items():
        assert "units" in var.attrs, name
    real = [
        dbscan_counts(n["position"], lees_edwards_cell(n["box"], n["shift"]), ds["s_real"].values)
        for n in nets
    ]
    np.testing.assert_allclose(ds["n_clusters_real"].values, np.mean(real, axis=0), rtol=1e-14)
    np.testing.assert_allclose(ds["n_clusters_real_err"].values, np.std(real, axis=0, ddof=1) / np.sqrt(2))
    force = [dbscan_counts(*tile_block(tl, k), ds["s_force"].values) for k in range(2)]
    np.testing.assert_allclose(ds["n_clusters_force"].values, np.mean(force, axis=0), rtol=1e-14)
    # bad grids: exit 2, nothing written
    assert (
        main(["clusters", str(sim), str(tiles), "--s-real", "3", "1", "10", "--out", str(tmp_path / "x.nc")])
        == 2
    )
    assert not (tmp_path / "x.nc").exists()
    # a run that stored no snapshot gives NaN curves, not a crash
    empty = write_dataset(sim_dataset([], radius), tmp_path / "empty.nc")
    assert main(["tile", str(empty), "--out", str(tmp_path / "et.nc")]) == 0
    assert main(["clusters", str(empty), str(tmp_path / "et.nc"), "--out", str(tmp_path / "ec.nc")]) == 0
    assert np.isnan(read_clusters(tmp_path / "ec.nc")["n_clusters_real"].values).all()
