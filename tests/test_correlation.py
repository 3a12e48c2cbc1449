"""g(r) in periodic, possibly oblique, 2D cells."""

import numpy as np
import pytest
from scipy import stats

from forcespace.potential.correlation import (
    cell_area,
    g_of_snapshots,
    ideal_pairs,
    min_width,
    pair_histogram,
    pair_histogram_bruteforce,
    pooled_g,
)

SQUARE = np.array([[8.0, 0.0], [0.0, 8.0]])
OBLIQUE = np.array([[8.0, 0.7], [3.1, 6.5]])
SKEWED = np.array([[6.0, 1.0], [-4.5, 3.0]])  # strongly oblique: short width 3.2


@pytest.mark.parametrize("lattice", [SQUARE, OBLIQUE, SKEWED], ids=["square", "oblique", "skewed"])
def test_poisson_g_is_one_within_errors(lattice):
    rng = np.random.default_rng(11)
    r_max = 0.5 * min_width(lattice)
    n_snap, n = 60, 150
    pts = [rng.uniform(-3, 3, (n, 2)) @ lattice for _ in range(n_snap)]  # any periodic copy
    res = g_of_snapshots(pts, [lattice] * n_snap, r_max, 20, n_bootstrap=400, seed=1)
    z = (res["g"] - 1.0) / res["g_err"]
    assert res["error_method"] == "bootstrap"
    # every bin within 4 bootstrap errors (P(any |z| > 4) ~ 20 * 6e-5 for 20 bins) and a sane chi^2
    assert np.abs(z).max() < 4.0
    assert stats.chi2.sf(np.sum(z**2), len(z)) > 1e-3
    # the bootstrap error agrees with the Poisson counting error for independent points
    poisson = np.sqrt(res["counts"].sum(0)) / res["ideal"].sum(0)
    assert np.median(res["g_err"] / poisson) == pytest.approx(1.0, abs=0.25)


@pytest.mark.parametrize("lattice", [SQUARE, OBLIQUE, SKEWED], ids=["square", "oblique", "skewed"])
@pytest.mark.parametrize("r_max", [1.0, 3.0, 9.0])
def test_pair_counts_equal_bruteforce(lattice, r_max):
    """Cell list = O(n^2) over images, including r_max beyond half (and beyond all) cell widths."""
    rng = np.random.default_rng(int(10 * r_max))
    pts = rng.uniform(-2, 2, (250, 2)) @ lattice
    fast = pair_histogram(pts, lattice, r_max, 25)
    np.testing.assert_array_equal(fast, pair_histogram_bruteforce(pts, lattice, r_max, 25))


def test_total_pairs_all_pairs_when_cell_is_small():
    """With r_max > the cell's diameter every pair's nearest image is counted: sum >= n(n-1)/2."""
    rng = np.random.default_rng(0)
    pts = rng.uniform(0, 1, (40, 2)) @ OBLIQUE
    diam = np.linalg.norm(OBLIQUE.sum(0)) + np.linalg.norm(OBLIQUE[0] - OBLIQUE[1])
    counts = pair_histogram(pts, OBLIQUE, diam, 10)
    assert counts.sum() >= 40 * 39 // 2
    # the ideal-gas count of all images within r_max is n(n-1)/2 * pi r_max^2 / A on average
    expect = ideal_pairs(40, cell_area(OBLIQUE), [0, diam])[0]
    assert abs(counts.sum() - expect) < 5 * np.sqrt(expect)


def test_minimum_image_region_matches_direct_minimum_image():
    """Below half the shortest width, counts equal plain minimum-image counts (one image per pair)."""
    rng = np.random.default_rng(5)
    pts = rng.uniform(0, 1, (200, 2)) @ SKEWED
    r_max = 0.5 * min_width(SKEWED)
    frac = pts @ np.linalg.inv(SKEWED)
    d = frac[:, None] - frac[None]
    # the nearest image of an oblique cell needs a search over neighbouring images
    best = np.full(d.shape[:2], np.inf)
    for i in (-1, 0, 1):
        for j in (-1, 0, 1):
            cart = (d - np.rint(d) + [i, j]) @ SKEWED
            best = np.minimum(best, np.sqrt((cart**2).sum(-1)))
    r = best[np.triu_indices(200, 1)]
    ref = np.histogram(r, bins=np.linspace(0, r_max, 17))[0]
    np.testing.assert_array_equal(pair_histogram(pts, SKEWED, r_max, 16), ref)


def test_translation_and_image_invariance():
    rng = np.random.default_rng(2)
    pts = rng.uniform(0, 1, (300, 2)) @ OBLIQUE
    shifted = pts + rng.integers(-5, 6, (300, 1)) * OBLIQUE[0] + rng.integers(-5, 6, (300, 1)) * OBLIQUE[1]
    a = pair_histogram(pts, OBLIQUE, 3.0, 30)
    np.testing.assert_array_equal(a, pair_histogram(shifted, OBLIQUE, 3.0, 30))
    np.testing.assert_array_equal(a, pair_histogram(pts + [1.234, -0.5], OBLIQUE, 3.0, 30))


def test_hard_core_points_have_zero_g_inside_core():
    """A lattice of points (spacing 1): no pair below 1, the first shell exactly where expected."""
    lattice = np.array([[10.0, 0.0], [0.0, 10.0]])
    grid = np.stack(np.meshgrid(np.arange(10.0), np.arange(10.0)), -1).reshape(-1, 2) + 0.5
    counts = pair_histogram(grid, lattice, 1.5, 14)  # bins 3/28 wide: no edge near 1 or sqrt(2)
    assert counts[:9].sum() == 0
    assert counts[9] == 200  # 100 points x 4 nearest neighbours / 2, at r = 1 (bin 9)
    assert counts[13] == 200  # diagonal neighbours at sqrt(2) = 1.414 (bin 13)
    assert counts.sum() == 400


def test_single_snapshot_error_is_poisson():
    g, err, method = pooled_g(np.array([[4.0, 9.0]]), np.array([[2.0, 3.0]]))
    assert method == "poisson"
    np.testing.assert_allclose(g, [2.0, 3.0])
    np.testing.assert_allclose(err, [1.0, 1.0])


def test_degenerate_cell_raises():
    with pytest.raises(ValueError, match="degenerate"):
        pair_histogram(np.zeros((3, 2)), np.array([[1.0, 1.0], [2.0, 2.0]]), 1.0, 4)
