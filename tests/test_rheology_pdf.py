"""Strain-rate distributions: moments of known distributions within their block-bootstrap errors, the
PDF against the exact density within its counting errors, normalisation, and the choice of phi."""

import math

import numpy as np
import pytest
from scipy import stats

from forcespace.errors import UserError
from forcespace.rheology.pdf import resolve_phi, shear_rate_distribution, weighted_moments
from forcespace.rheology.synthetic import ar1


def _within(res, skew, kurt, k=3.0):
    assert abs(res["skewness"] - skew) < k * res["skewness_err"], res
    assert abs(res["excess_kurtosis"] - kurt) < k * res["excess_kurtosis_err"], res


def test_gaussian_samples_have_zero_skewness_and_kurtosis():
    x = 3.0 + 0.2 * np.random.default_rng(1).normal(size=20_000)
    res = shear_rate_distribution(x, n_boot=400, seed=2)
    _within(res, 0.0, 0.0)
    # bootstrap errors agree with the asymptotic normal-theory values sqrt(6/n), sqrt(24/n)
    assert res["skewness_err"] == pytest.approx(math.sqrt(6 / 20_000), rel=0.2)
    assert res["excess_kurtosis_err"] == pytest.approx(math.sqrt(24 / 20_000), rel=0.2)


def test_exponential_samples_have_skewness_2_and_kurtosis_6():
    x = np.random.default_rng(3).exponential(size=20_000)
    res = shear_rate_distribution(x, n_boot=400, seed=4)
    _within(res, 2.0, 6.0)


def test_correlated_gaussian_needs_and_gets_block_errors():
    """AR(1) Gaussian: the block bootstrap widens the errors over the iid ones by about
    sqrt(1 + 2 sum rho^(3k)) for the skewness, and the moments stay consistent with zero."""
    rho = 0.9
    x = ar1(20_000, rho, np.random.default_rng(5))
    res = shear_rate_distribution(x, n_boot=400, seed=6)
    _within(res, 0.0, 0.0)
    widen = math.sqrt(1 + 2 * rho**3 / (1 - rho**3))
    assert res["skewness_err"] == pytest.approx(math.sqrt(6 / 20_000) * widen, rel=0.25)
    assert res["block_length"] >= 5 * (1 + rho) / (2 * (1 - rho)) * 0.8


def test_pdf_matches_gaussian_within_counting_errors():
    x = np.random.default_rng(7).normal(size=50_000)
    edges = np.linspace(-4, 4, 33)
    res = shear_rate_distribution(x, edges=edges, n_boot=50, seed=8)
    # exact bin averages of the unit Gaussian (the data are standardised by their own mean and std,
    # which shifts the bins by O(1/sqrt(n)), far below the counting errors)
    exact = np.diff(stats.norm.cdf(edges)) / np.diff(edges)
    ok = res["pdf"] > 0
    chi2 = np.sum(((res["pdf"][ok] - exact[ok]) / res["pdf_err"][ok]) ** 2)
    dof = ok.sum()
    assert chi2 < dof + 4 * math.sqrt(2 * dof)
    width = np.diff(edges)
    assert np.sum(res["pdf"] * width) == pytest.approx(1 - res["fraction_outside"], rel=1e-12)


def test_weighted_moments_equal_repeated_samples():
    x = np.array([0.0, 1.0, 3.0, 7.0])
    w = np.array([1.0, 2.0, 1.0, 3.0])
    rep = np.repeat(x, w.astype(int))
    np.testing.assert_allclose(weighted_moments(x, w), weighted_moments(rep), rtol=1e-12)
    mean, std, skew, kurt = weighted_moments(rep)
    assert skew == pytest.approx(stats.skew(rep), rel=1e-12)
    assert kurt == pytest.approx(stats.kurtosis(rep), rel=1e-12)


def test_resolve_phi():
    assert resolve_phi([0.77, 0.8], [0.76, 0.77, 0.8]) == ([0.77, 0.8], [])
    phis, notes = resolve_phi([0.77, 0.8], [0.76, 0.8, 0.76])
    assert phis == [0.76, 0.8] and "0.77 not simulated" in notes[0]
    message = r"rheology.pdf_phi: phi = 0.77 is not simulated; available: 0.76, 0.8"
    with pytest.raises(UserError, match=message):
        resolve_phi([0.77], [0.76, 0.8], "error")
    with pytest.raises(UserError, match="no simulated"):
        resolve_phi([0.77], [])


def test_bad_input():
    with pytest.raises(ValueError, match="at least 3 finite"):
        shear_rate_distribution(np.array([1.0, np.nan, 2.0, 3.0]))
    res = shear_rate_distribution(np.full(100, 2.0), n_boot=10)  # a constant shear rate has no PDF
    assert res["std"] == 0 and np.all(np.isnan(res["pdf"])) and math.isnan(res["skewness_err"])
