"""Block averages: errors of the mean of correlated (AR(1)) series against the exact value, the
autocorrelation time against its analytic value, and time weighting under stress control."""

import math

import numpy as np
import pytest

from forcespace.rheology.averages import (
    ar1_mean_standard_error,
    autocorrelation,
    block_average,
    integrated_autocorrelation_time,
    sample_weights,
    time_weights,
)
from forcespace.rheology.synthetic import ar1


@pytest.mark.parametrize("rho", [0.0, 0.8, 0.95])
def test_ar1_error_of_mean_matches_exact_value(rho):
    n = 2**16
    x = ar1(n, rho, np.random.default_rng(42))
    res = block_average(x)
    exact = ar1_mean_standard_error(n, rho, 1.0)  # the mean and its error use all n samples
    # the estimate must agree with the exact value within three of its own standard errors
    assert abs(res.err - exact) < 3 * res.err_err, (res, exact)
    # and its mean with zero within three exact standard errors
    assert abs(res.mean) < 3 * exact


def test_error_estimates_are_calibrated_over_replicas():
    """Over independent AR(1) replicas the pulls (err - exact) / err_err scatter around 0 with width
    ~1 and the means scatter by the exact error: the block error is neither biased nor over-confident."""
    rho, n, reps = 0.8, 8192, 40
    pulls, z = [], []
    for seed in range(reps):
        x = ar1(n, rho, np.random.default_rng(seed))
        res = block_average(x)
        exact = ar1_mean_standard_error(n, rho, 1.0)
        pulls.append((res.err - exact) / res.err_err)
        z.append(res.mean / exact)
    pulls, z = np.array(pulls), np.array(z)
    assert abs(pulls.mean()) < 3 * 1.5 / math.sqrt(reps)  # pull width measured ~1.1-1.3 (tau estimate)
    assert abs(np.mean(z**2) - 1) < 3 * math.sqrt(2 / reps)


def test_uncorrected_blocks_would_be_biased():
    """Without the block-correlation correction the error is low by ~tau/(2b); with it, it is not."""
    rho, n = 0.9, 2**17
    x = ar1(n, rho, np.random.default_rng(7))
    res = block_average(x)
    b, nb = res.block_length, res.n_blocks
    means = x[n - nb * b :].reshape(nb, b).mean(axis=1)
    naive = means.std(ddof=1) / math.sqrt(nb)
    exact = ar1_mean_standard_error(nb * b, rho, 1.0)
    assert naive < exact - 2 * res.err_err  # the bias is real and resolved at this length
    assert abs(res.err - ar1_mean_standard_error(n, rho, 1.0)) < 3 * res.err_err


@pytest.mark.parametrize("rho", [0.0, 0.5, 0.9])
def test_integrated_autocorrelation_time(rho):
    n = 2**16
    x = ar1(n, rho, np.random.default_rng(3))
    tau = integrated_autocorrelation_time(x)
    exact = (1 + rho) / (2 * (1 - rho))
    # Sokal: var(tau) ~ 2 (2M + 1) tau^2 / n with window M ~ 6 tau
    sd = math.sqrt(2 * (12 * exact + 1) * exact**2 / n)
    assert abs(tau - exact) < 4 * sd + 0.01 * exact, (tau, exact)


def test_autocorrelation_of_constant_and_known_series():
    assert autocorrelation(np.full(10, 3.0))[1:].max() == 0.0
    x = np.cos(np.arange(4096) * 2 * np.pi / 8)
    rho = autocorrelation(x)
    assert rho[0] == pytest.approx(1.0)
    assert rho[4] == pytest.approx(-1.0, abs=2e-3)  # half a period: anticorrelated (finite-n taper)


def test_time_average_of_strain_sampled_series():
    """Stress control, samples every fixed strain interval of a shear rate that fluctuates within an
    interval (piecewise constant on it): the time average is total strain / total time. The weights
    1/gammadot_i reproduce it to round-off; trapezoid weights on the sample times do not, and the plain
    sample mean (a strain average) overestimates it."""
    rng = np.random.default_rng(5)
    gd = np.exp(0.5 * ar1(4000, 0.3, rng))
    d_strain = 0.01
    strain = d_strain * np.arange(4000)
    time = np.cumsum(d_strain / gd) - d_strain / gd[0]  # sample i at the start of its interval
    w, rule = sample_weights(strain, time, gd)
    assert "strain" in rule
    res = block_average(gd, w, block_length=1)  # every sample in the mean
    exact = gd.size * d_strain / np.sum(d_strain / gd)
    assert res.mean == pytest.approx(exact, rel=1e-12)
    trapezoid = np.dot(time_weights(time), gd) / time_weights(time).sum()
    assert abs(trapezoid - exact) > 0.02 * exact
    assert np.mean(gd) > exact * 1.05


def test_time_average_of_smooth_series_sampled_in_time_or_strain():
    """gammadot(t) = 1 + 0.5 sin(2 pi t): sampled at equal times or equal strains, the weighted mean is the
    time average (strain gained / time taken) to the error of the quadrature, O(h^2)."""
    t_dense = np.linspace(0, 50.3, 2_000_001)
    strain_dense = t_dense + 0.5 / (2 * np.pi) * (1 - np.cos(2 * np.pi * t_dense))
    for scheme in ("strain", "time"):
        if scheme == "strain":
            strain = np.arange(0, strain_dense[-1], 0.01)
            time = np.interp(strain, strain_dense, t_dense)
        else:
            time = np.arange(0, 50.3, 0.01)
            strain = np.interp(time, t_dense, strain_dense)
        gd = 1 + 0.5 * np.sin(2 * np.pi * time)
        w, rule = sample_weights(strain, time, gd)
        assert scheme in rule
        mean = np.dot(w, gd) / w.sum()
        exact = (strain[-1] - strain[0]) / (time[-1] - time[0])
        h = np.diff(time).max()
        # quadrature error h^2/12 max|f''| plus the end intervals (half a step at each end, O(h/T))
        bound = h**2 / 12 * 0.5 * (2 * np.pi) ** 2 + 2 * h / (time[-1] - time[0])
        assert abs(mean - exact) < bound, (scheme, mean, exact)
    assert (
        np.mean(1 + 0.5 * np.sin(2 * np.pi * np.interp(np.arange(0, 50, 0.01), strain_dense, t_dense))) > 1.1
    )


def test_irregular_samples_use_trapezoid_and_jammed_stretch_falls_back():
    time = np.array([0.0, 0.1, 0.3, 0.35, 0.9])
    w, rule = sample_weights(np.array([0.0, 0.2, 0.25, 0.5, 0.7]), time, np.ones(5))
    assert rule == "trapezoid on sample times"
    np.testing.assert_allclose(w, [0.05, 0.15, 0.125, 0.3, 0.275])
    w, rule = sample_weights(np.arange(5) * 0.1, time, np.array([1.0, 0.0, 1.0, 1.0, 1.0]))
    assert rule == "trapezoid on sample times"


def test_equal_weights_equal_plain_average():
    x = ar1(5000, 0.6, np.random.default_rng(9))
    a, b = block_average(x), block_average(x, np.full(5000, 2.5))
    assert a.mean == pytest.approx(b.mean, rel=1e-12, abs=1e-15)
    assert a.err == pytest.approx(b.err, rel=1e-12)


def test_short_series_and_bad_input():
    res = block_average(np.arange(3.0), block_length=2)
    assert res.n_blocks == 1 and math.isnan(res.err)
    with pytest.raises(ValueError, match="non-finite"):
        block_average(np.array([1.0, np.nan, 2.0]))
    with pytest.raises(ValueError, match="empty"):
        block_average(np.array([]))
    with pytest.raises(ValueError, match="non-decreasing"):
        time_weights([0.0, 2.0, 1.0])
