"""2D radial (Hankel) transform and low-q expansion."""

import numpy as np
import pytest
from scipy import integrate, special

from forcespace.potential.fourier import (
    analyse,
    hankel0,
    lowq_fit,
    moment_coefficients,
    moments,
    regularised,
    transform_fit,
    well_minimum,
)
from forcespace.potential.model import MODEL

PARAMS = np.array([1.2, 1.0, 0.6, 2.0, 0.3])  # eps, s, A, h0, w: the paper's kind of potential
CUT = 4.0


def test_gaussian_pair_to_1e8():
    q = np.linspace(0.0, 12.0, 241)
    Vq = hankel0(lambda h: np.exp(-(h**2)), q, 12.0)
    np.testing.assert_allclose(Vq, np.pi * np.exp(-(q**2) / 4), rtol=0, atol=1e-8)


def test_disk_pair_with_breakpoint():
    """V = 1 for h < R (a kink at R): 2 pi R J1(q R) / q, exact with a panel end at R."""
    R = 1.7
    q = np.linspace(1e-3, 15.0, 200)
    Vq = hankel0(lambda h: np.where(h < R, 1.0, 0.0), q, 3.0, breakpoints=(R,))
    np.testing.assert_allclose(Vq, 2 * np.pi * R * special.j1(q * R) / q, atol=1e-10)


def test_regularised_potential():
    V_reg, h_m = regularised(PARAMS, CUT)
    assert abs(MODEL.dV_dh(h_m, *PARAMS)) < 1e-6  # h_m is the well minimum
    assert h_m == pytest.approx(2 ** (1 / 6) * PARAMS[1], rel=0.02)  # the bump barely moves it
    v_m, v_c = MODEL.V(h_m, *PARAMS), MODEL.V(CUT, *PARAMS)
    h = np.array([0.0, 0.3, h_m - 1e-9, h_m, 2.0, CUT - 1e-9, CUT, 7.0])
    np.testing.assert_allclose(
        V_reg(h), [v_m - v_c] * 4 + [MODEL.V(2.0, *PARAMS) - v_c, 0.0, 0.0, 0.0], atol=1e-7
    )


def test_transform_of_fit_matches_adaptive_quadrature():
    V_reg, h_m = regularised(PARAMS, CUT)
    q = np.array([0.0, 0.4, 1.3, 4.0, 9.5])
    Vq = hankel0(V_reg, q, CUT, breakpoints=(h_m,))
    for qi, v in zip(q, Vq, strict=True):
        ref = (
            2
            * np.pi
            * integrate.quad(
                lambda h, qi=qi: h * V_reg(h) * special.j0(qi * h),
                0,
                CUT,
                points=[h_m],
                limit=400,
                epsabs=1e-13,
                epsrel=1e-13,
            )[0]
        )
        assert v == pytest.approx(ref, abs=1e-9)


def test_lowq_coefficients_agree_with_moments():
    """The quartic fit equals the moment (Taylor) coefficients up to the projected q^6 term; what is
    left is bounded by the projection of the next (q^8) term."""
    V_reg, h_m = regularised(PARAMS, CUT)
    q = np.linspace(0, 0.4, 81)  # q * CUT <= 1.6: the series converges fast
    Vq = hankel0(V_reg, q, CUT, breakpoints=(h_m,))
    fit = lowq_fit(q, Vq, 0.4)
    M = moments(V_reg, (1, 3, 5, 7, 9), CUT, breakpoints=(h_m,))
    taylor = moment_coefficients(*M[:3])
    c6 = -np.pi / 1152 * M[3]
    c8 = 2 * np.pi / 147456 * M[4]
    basis = np.stack([np.ones_like(q), q**2, q**4], axis=1)
    proj6 = np.linalg.lstsq(basis, c6 * q**6, rcond=None)[0]
    proj8 = np.linalg.lstsq(basis, c8 * q**8, rcond=None)[0]
    np.testing.assert_array_less(np.abs(fit - taylor - proj6), 2 * np.abs(proj8))
    assert np.all(np.abs(proj6) < 0.05 * np.abs(taylor))  # and the correction is itself small


def test_lowq_errors_match_monte_carlo():
    """Linear propagation of the fit covariance = spread of the coefficients over sampled params."""
    cov = np.diag((0.01 * PARAMS) ** 2)
    cov[0, 1] = cov[1, 0] = 0.5 * np.sqrt(cov[0, 0] * cov[1, 1])
    q = np.linspace(0, 6, 121)
    out = analyse(PARAMS, cov, q, CUT, 0.5, stability_q_max=(0.3, 0.5))
    rng = np.random.default_rng(0)
    samples = rng.multivariate_normal(PARAMS, cov, size=300)
    coefs = np.array([lowq_fit(q, transform_fit(p, q, CUT), 0.5) for p in samples])
    sd = coefs.std(axis=0, ddof=1)
    # the sample standard deviation of 300 draws is within ~4% (1 sigma) of the truth
    np.testing.assert_allclose(out["lowq_err"], sd, rtol=0.15)
    # linear regime: the sample mean is the central value within its own standard error
    assert np.all(np.abs(out["lowq"] - coefs.mean(axis=0)) < 4 * sd / np.sqrt(300))
    np.testing.assert_allclose(out["stability"][1], out["lowq"])
    assert out["q_min_found"] and out["q_min_err"] > 0


def test_q_min_is_the_minimum():
    q = np.linspace(0, 8, 801)
    out = analyse(PARAMS, np.diag((0.01 * PARAMS) ** 2), q, CUT, 0.5)
    dense = np.linspace(max(out["q_min"] - 0.05, 0), out["q_min"] + 0.05, 2001)
    V_reg, h_m = regularised(PARAMS, CUT)
    Vd = hankel0(V_reg, dense, CUT, breakpoints=(h_m,))
    assert out["q_min"] == pytest.approx(dense[np.argmin(Vd)], abs=2e-3)


def test_well_minimum_without_bump_is_lj():
    p = PARAMS.copy()
    p[2] = 0.0
    assert well_minimum(p, CUT) == pytest.approx(2 ** (1 / 6) * p[1], rel=1e-6)


def test_attractive_potential_has_its_minimum_at_q0():
    """An LJ well alone (V_reg <= 0 everywhere) has M3 < 0, so c2 > 0: V_q rises from q = 0 and
    q_min is 0, flagged as no finite-q minimum."""
    p = PARAMS.copy()
    p[2] = 0.0
    V_reg, h_m = regularised(p, CUT)
    assert np.all(V_reg(np.linspace(0, CUT, 400)) <= 0)
    out = analyse(p, np.diag((0.01 * p) ** 2), np.linspace(0, 6, 241), CUT, 0.5)
    assert out["lowq"][1] > 0 and out["q_min"] == 0.0 and not out["q_min_found"]
