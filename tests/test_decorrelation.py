"""Decorrelation estimators against AR(1) processes, whose tau_int = (1 + rho) / (2 (1 - rho)) is known."""

import math

import numpy as np
import pytest

from forcespace.decorrelation import batch_inefficiency, integrated_time
from forcespace.rheology.synthetic import ar1


def ar1_tau(rho):
    return (1 + rho) / (2 * (1 - rho))


def test_tau_of_ar1_within_its_error():
    rng = np.random.default_rng(1)
    d = integrated_time(ar1(200_000, 0.9, rng))
    assert abs(d.tau - ar1_tau(0.9)) < 3 * d.err
    assert 0.01 < d.err / d.tau < 0.1  # Madras-Sokal: sqrt(2 (2 M + 1) / n), M about 6 tau


def test_error_is_the_scatter_of_replicas_or_a_little_more():
    """The Madras-Sokal error against the standard deviation of 200 independent estimates. For an
    exponential correlation it is an upper estimate (the scatter is 0.80-0.84 of it at rho 0.8-0.9,
    n 2e4-1e5): the ratio lies in [0.7, 1] within 3 sampling errors of a standard deviation over 200
    values, sqrt(1 / (2 x 199))."""
    rng = np.random.default_rng(2)
    fits = [integrated_time(ar1(20_000, 0.8, rng)) for _ in range(200)]
    taus = np.array([f.tau for f in fits])
    ratio = np.std(taus, ddof=1) / np.mean([f.err for f in fits])
    tol = 3 * math.sqrt(1 / (2 * 199))
    assert 0.7 - tol < ratio < 1 + tol
    assert abs(taus.mean() - ar1_tau(0.8)) < 3 * np.std(taus, ddof=1) / math.sqrt(200)


def test_independent_samples_have_half_a_sample():
    d = integrated_time(np.random.default_rng(3).normal(size=50_000))
    assert abs(d.tau - 0.5) < 3 * d.err


def test_dense_sampling_gives_the_correlation_strain():
    """exp(-gamma / 0.1) sampled every 0.001 strain: tau_int x interval -> 0.1 strain; every 0.05 it
    is (1 + r) / (2 (1 - r)) x 0.05 with r = exp(-0.5), 0.102: the strain does not depend on the
    sampling once it is below the correlation."""
    rng = np.random.default_rng(4)
    dense = integrated_time(ar1(400_000, math.exp(-0.01), rng))
    value, err = dense.strain(0.001)
    assert abs(value - 0.1) < 3 * err
    sparse = integrated_time(ar1(20_000, math.exp(-0.5), rng))
    value, err = sparse.strain(0.05)
    assert abs(value - 0.05 * ar1_tau(math.exp(-0.5))) < 3 * err


def test_series_shorter_than_its_correlation_is_not_resolved():
    """50 samples of a correlation of 1000: the mean removed, the estimate is far too low, and its
    error says so (larger than the value)."""
    d = integrated_time(ar1(50, 0.999, np.random.default_rng(5)))
    assert d.tau < 100 and d.err > d.tau


@pytest.mark.parametrize("rho", [0.0, 0.6])
def test_batch_inefficiency_of_batch_means(rho):
    """Batch means of 50 AR(1) snapshots (unit variance), each with the error of independent
    snapshots 1 / sqrt(50): s = 2 tau_int (1 when independent), less the finite-batch bias
    2 sum_k k rho_k / 50 of the batch variance (0.07 at rho 0.6)."""
    rng = np.random.default_rng(6)
    b, nb = 50, 400
    x = ar1(b * nb, rho, rng).reshape(nb, b)
    s, err = batch_inefficiency(x.mean(axis=1), np.full(nb, 1 / math.sqrt(b)))
    bias = 2 * rho / (1 - rho) ** 2 / b
    assert abs(s - (2 * ar1_tau(rho) - bias)) < 3 * err


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="finite 1D"):
        integrated_time([1.0, np.nan, 2.0, 3.0])
    with pytest.raises(ValueError, match=">= 3 batches"):
        batch_inefficiency([1.0, 2.0], [0.1, 0.1])


def _benchmark():
    from tests.support.scripts import load_script

    return load_script("benchmarks/decorrelation.py", "decorrelation_bench")


def _coarse_file(path, snapshots, lattice):
    import xarray as xr

    xr.Dataset(
        {
            "point_count": ("snapshot", [len(p) for p in snapshots]),
            "height": (("point", "xy"), np.concatenate(snapshots)),
            "lattice": (("snapshot", "lattice_vector", "xy"), np.array([lattice] * len(snapshots))),
        }
    ).to_netcdf(path)


def test_window_g_of_a_square_lattice_is_its_shell_count(tmp_path):
    """A 6 x 6 square lattice of spacing 1 in a sheared periodic cell: every point has 4 neighbours
    at 1 and 4 at sqrt(2) (across the cell's edges too), so the pair counts, and g over a window,
    are exact."""
    bench = _benchmark()
    cell = np.array([[6.0, 0.0], [6.0, 6.0]])  # oblique vectors, the same lattice of points
    pts = np.array([(i, j) for i in range(6) for j in range(6)], float) + 0.25
    _coarse_file(tmp_path / "c.nc", [pts], cell)
    n, area = 36, 36.0
    for lo, hi, pairs in ((0.9, 1.1, 2 * n), (1.3, 1.5, 2 * n), (0.9, 1.5, 4 * n)):
        ideal = n * (n - 1) / 2 * math.pi * (hi**2 - lo**2) / area
        assert bench.window_pairs(tmp_path / "c.nc", lo, hi)[0] == pytest.approx(pairs / ideal, rel=1e-12)


def test_window_g_of_uniform_points_is_one(tmp_path):
    """Uniform points: g = 1 over any window, within the Poisson error of the pooled pair count."""
    bench = _benchmark()
    rng = np.random.default_rng(7)
    cell = np.array([[10.0, 0.0], [4.0, 9.0]])
    snaps = [rng.random((40, 2)) @ cell for _ in range(200)]
    _coarse_file(tmp_path / "u.nc", snaps, cell)
    g = bench.window_pairs(tmp_path / "u.nc", 1.7, 2.3)
    ideal = 40 * 39 / 2 * math.pi * (2.3**2 - 1.7**2) / 90.0
    assert abs(g.mean() - 1) < 3 / math.sqrt(ideal * len(snaps))
