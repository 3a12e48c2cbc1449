"""Mean-field model (paper Eqs. 6-8): round-off reproduction, closed-form DST envelope against a numerical
root, phi_C against brute force, shear-jamming line, the weighted fit's recovery of known parameters, the
thickening exponent, and bad input (too few points, all jammed, NaN) giving an error or an explicit note."""

import math

import numpy as np
import pytest
import xarray as xr
from scipy.optimize import brentq

from forcespace.rheology import meanfield as mf
from forcespace.rheology.statediagram import beta_status, build_meanfield_dataset

# the paper's constants; the paper gives no jamming fractions, these are plausible 2D values
TRUE = np.array([0.78, 0.102, 0.173, 0.84, 0.79])
PHI = np.array([0.70, 0.74, 0.76, 0.77, 0.78])
SIGMA = np.array([0.1, 0.3, 0.5, 1, 2, 5, 10, 20])


def _grid():
    p, s = np.meshgrid(PHI, SIGMA, indexing="ij")
    return p.ravel(), s.ravel()


def _eta_direct(phi, sigma, s_star, a0, amu, pj0, pjmu):
    """Eqs. 6-8 written out, scalar by scalar."""
    f = math.exp(-s_star / sigma)
    return (amu * f + a0 * (1 - f)) / (pjmu * f + pj0 * (1 - f) - phi) ** 2


def _gd_direct(phi, sigma, p):
    """gammadot = sigma / eta_r, complex-safe for complex-step derivatives in sigma."""
    f = np.exp(-p[0] / sigma)
    return sigma * (p[4] * f + p[3] * (1 - f) - phi) ** 2 / (p[2] * f + p[1] * (1 - f))


def _dgd_dsigma(phi, sigma, p, h=1e-30):
    return (_gd_direct(phi, sigma + 1j * h * sigma, p)).imag / (h * sigma)


def test_paper_constants_reproduce_eta_to_round_off():
    phi, sigma = _grid()
    eta = mf.viscosity(phi, sigma, TRUE)
    direct = np.array([_eta_direct(a, b, *TRUE) for a, b in zip(phi, sigma, strict=True)])
    np.testing.assert_allclose(eta, direct, rtol=4e-15)
    # the fit of noise-free data returns the same constants and the same eta_r to round-off
    fit = mf.fit_meanfield(phi, sigma, eta, 0.01 * eta, error_scaling="absolute")
    np.testing.assert_allclose(fit.parameters, TRUE, rtol=1e-9)
    np.testing.assert_allclose(mf.viscosity(phi, sigma, fit.parameters), eta, rtol=1e-9)
    assert fit.chi2 < 1e-12


def test_fit_recovers_parameters_within_two_standard_errors():
    """Lognormal noise of 3 % on every point, errors stated as 3 %: over independent data sets, the
    fraction of parameters within 2 standard errors is that of a normal law (95.4 %), and the pulls have
    mean 0 and width 1 (what `within two standard errors` means for a calibrated fit)."""
    phi, sigma = _grid()
    eta = mf.viscosity(phi, sigma, TRUE)
    reps, pulls, phi_c, phi_c_err = 24, [], [], []
    for seed in range(reps):
        noisy = eta * np.exp(0.03 * np.random.default_rng(seed).normal(size=eta.size))
        fit = mf.fit_meanfield(phi, sigma, noisy, 0.03 * noisy, error_scaling="absolute")
        pulls.append((fit.parameters - TRUE) / fit.err)
        assert fit.dof == eta.size - 5
        value, err = mf.propagate(lambda q: mf.critical_point(q)[0], fit)
        phi_c.append(float(value))
        phi_c_err.append(float(err))
    # the delta-method error of a derived quantity (phi_C) against its scatter over the data sets
    assert np.std(phi_c, ddof=1) == pytest.approx(np.mean(phi_c_err), rel=3 / math.sqrt(2 * reps))
    assert abs(np.mean(phi_c) - mf.critical_point(TRUE)[0]) < 3 * np.mean(phi_c_err) / math.sqrt(reps)
    pulls = np.array(pulls)
    n = pulls.size
    within = np.mean(np.abs(pulls) < 2)
    assert within > 0.954 - 4 * math.sqrt(0.954 * 0.046 / n)
    assert np.all(np.abs(pulls.mean(axis=0)) < 3 / math.sqrt(reps))
    assert np.all(np.abs(pulls.std(axis=0) - 1) < 3 / math.sqrt(2 * reps))
    # and the first data set, the one a user would have: every parameter within 2 standard errors
    assert np.all(np.abs(pulls[0]) < 2)


def test_closed_form_envelope_matches_numerical_root():
    x = np.geomspace(0.02, 20, 25)
    phi_env, sigma_env = mf.dst_envelope(x, TRUE)
    assert np.all(np.isfinite(phi_env))
    for phi_c, s in zip(phi_env, sigma_env, strict=True):
        phi_m = float(mf.jamming_fraction(s, TRUE))
        root = brentq(lambda p, s=s: _dgd_dsigma(p, s, TRUE), 0.3, phi_m - 1e-12, xtol=1e-15, rtol=1e-15)
        assert abs(root - phi_c) < 1e-8
        # thickening faster than DST (gammadot falling with sigma) just inside the envelope
        step = 0.1 * (phi_m - phi_c)  # stay between the envelope and the jamming line
        assert _dgd_dsigma(phi_c + step, s, TRUE) < 0 < _dgd_dsigma(phi_c - step, s, TRUE)
    # limits: phi_J^mu at high stress (x -> 0), phi_J^0 at low stress (x -> inf)
    lo, hi = mf.dst_envelope(np.array([1e-9, 60.0]), TRUE)[0]
    assert lo == pytest.approx(TRUE[4], abs=1e-7) and hi == pytest.approx(TRUE[3], abs=1e-12)


def test_phi_c_matches_brute_force_minimum():
    phi_c, sigma_c, interior = mf.critical_point(TRUE)
    assert interior
    u = np.linspace(math.log(1e-3), math.log(1e2), 1_000_001)
    phi_env = mf.dst_envelope(np.exp(u), TRUE)[0]
    k = int(np.argmin(phi_env))
    curvature = abs(phi_env[k + 1] - 2 * phi_env[k] + phi_env[k - 1])  # = phi'' du^2
    assert phi_c <= phi_env[k] + 1e-15
    assert phi_env[k] - phi_c <= curvature / 8 + 1e-15  # a grid point within du/2 of the minimum
    assert sigma_c == pytest.approx(TRUE[0] / math.exp(u[k]), rel=2 * (u[1] - u[0]) + 1e-6)
    # independent: the smallest phi whose flow curve gammadot(sigma) ever decreases (no closed form used)
    s = np.geomspace(0.01, 100, 200_001)

    def decreases(phi):
        gd = _gd_direct(phi, s, TRUE)
        return bool(np.any(np.diff(gd) < 0))

    lo, hi = 0.70, TRUE[4] - 1e-6
    assert not decreases(lo) and decreases(hi)
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if decreases(mid) else (mid, hi)
    assert abs(hi - phi_c) < 1e-6


def test_shear_jamming_line():
    phi = np.linspace(TRUE[4] + 1e-4, TRUE[3] - 1e-4, 50)
    s_sj = mf.shear_jamming_stress(phi, TRUE)
    np.testing.assert_allclose(mf.jamming_fraction(s_sj, TRUE), phi, rtol=0, atol=1e-14)
    assert np.all(np.isfinite(mf.viscosity(phi, s_sj * (1 - 1e-6), TRUE)))
    assert np.all(np.isinf(mf.viscosity(phi, s_sj * (1 + 1e-6), TRUE)))
    assert mf.shear_jamming_stress(TRUE[4] - 0.01, TRUE) == np.inf  # frictional branch still flows
    assert mf.shear_jamming_stress(TRUE[3] + 0.01, TRUE) == 0.0


def test_thickening_exponent_on_the_declared_window():
    """An exact power law (beta 1.3) over the window: beta exact, chi2 0, the formal error from
    the eta_r errors (equal ln-errors 0.02: 0.02 / sqrt(sum (x - <x>)^2)); the thinning point below
    and the plateau above the window stay out; a jammed point inside or a missing end flags the
    level instead of fitting another window."""
    sigma = np.array([0.1, 0.3, 1.0, 3.0, 10.0, 30.0])
    eta = 40.0 * (sigma / 0.3) ** 1.3
    eta[0], eta[-1] = 50.0, eta[-2]  # shear thinning below, a plateau above the window
    err = 0.02 * eta
    flowing = np.ones(6, bool)
    res = mf.thickening_exponent(sigma, eta, err, flowing, 0.3, 10)
    assert list(res["indices"]) == [1, 2, 3, 4] and res["reason"] == ""
    assert res["beta"] == pytest.approx(1.3, rel=1e-12)
    x = np.log(sigma[1:5])
    assert res["beta_err_formal"] == pytest.approx(0.02 / math.sqrt(np.sum((x - x.mean()) ** 2)), rel=1e-10)
    assert res["error_scale"] == 1.0 and res["beta_err"] == res["beta_err_formal"]
    jam = flowing.copy()
    jam[3] = False
    flagged = mf.thickening_exponent(sigma, eta, err, jam, 0.3, 10)
    assert math.isnan(flagged["beta"]) and "not flowing at sigma = 3" in flagged["reason"]
    short = mf.thickening_exponent(sigma[:4], eta[:4], err[:4], flowing[:4], 0.3, 10)
    assert math.isnan(short["beta"]) and "no state point at sigma = 10" in short["reason"]
    two = mf.thickening_exponent(sigma, eta, err, flowing, 1, 3)
    assert two["n"] == 2 and math.isnan(two["chi2_reduced"])
    assert two["beta_err"] == pytest.approx(math.sqrt(2) * 0.02 / math.log(3), rel=1e-10)
    status, why = beta_status(two["beta"], two["beta_err"], two["n"])
    assert status == "failed" and "no chi2" in why  # a two-point beta does not pass as precise
    assert mf.dst_verdict(0.5, 0.1) == 0 and mf.dst_verdict(0.85, 0.1) == 1  # beta >= 1 within 2 errors
    assert mf.dst_verdict(math.nan, math.nan) == -1 and mf.dst_verdict(0.5, 0.1, jams_above=True) == 2


def test_beta_error_covers_the_scatter():
    """Flow curves scattered beyond their stated errors (ln eta_r jitter 0-10 times the stated 3 %,
    400 draws): every beta error is at least the formal error x sqrt(max(1, chi2_red)); the scaled
    error covers the truth as a t distribution with 3 degrees of freedom does (86 % within two
    errors; at least 80 % asked), the formal error alone does not (the draws that scatter cover far
    less often)."""
    rng = np.random.default_rng(7)
    sigma = np.array([0.5, 1, 2, 5, 10])
    rel = 0.03
    scaled, formal = [], []
    for _ in range(400):
        spread = math.hypot(rel, rel * rng.uniform(0, 10))
        eta = 50 * sigma**0.8 * np.exp(rng.normal(0, spread, 5))
        res = mf.thickening_exponent(sigma, eta, rel * eta, np.ones(5, bool), 0.5, 10)
        floor = res["beta_err_formal"] * math.sqrt(max(1.0, res["chi2_reduced"]))
        assert res["beta_err"] >= floor * (1 - 1e-12)
        scaled.append(abs(res["beta"] - 0.8) / res["beta_err"])
        formal.append(abs(res["beta"] - 0.8) / res["beta_err_formal"])
    assert np.mean(np.array(scaled) < 2) >= 0.8
    assert np.mean(np.array(formal) < 2) < 0.6


def test_local_slopes_of_a_parabola_and_their_errors():
    """ln eta_r quadratic in ln sigma on an uneven grid: the three-point slope is exact at interior
    points (d/dx of a + b x + c x^2 = b + 2 c x), the ends get the chord; the error from the
    neighbours' ln-errors by the stencil weights (equal spacing h: sqrt(2) e / (2 h))."""
    sigma = np.array([0.5, 1, 2, 5, 10])
    x = np.log(sigma)
    eta = np.exp(3 + 0.7 * x + 0.2 * x**2)
    slope, err = mf.local_slopes(sigma[::-1], eta[::-1], 0.01 * eta[::-1])  # any order
    slope, err = slope[::-1], err[::-1]
    np.testing.assert_allclose(slope[1:4], 0.7 + 0.4 * x[1:4], rtol=1e-12)
    assert slope[0] == pytest.approx((np.log(eta[1]) - np.log(eta[0])) / (x[1] - x[0]), rel=1e-12)
    assert err[1] == pytest.approx(math.sqrt(2) * 0.01 / (2 * math.log(2)), rel=1e-12)
    assert np.all(np.isnan(mf.local_slopes([1.0], [5.0], [0.1])[0]))
    # the model's own slope is 1 on its DST envelope
    x_env = np.array([0.5, 1.0, 2.0])
    phi_env, sigma_env = mf.dst_envelope(x_env, TRUE)
    np.testing.assert_allclose(mf.model_local_slope(phi_env, sigma_env, TRUE), 1.0, atol=1e-6)


# --------------------------------------------------------------------------- bad input


def _flowcurve(phi, sigma, eta, jammed=None, status=None):
    n = len(phi)
    jammed = np.zeros(n, np.int8) if jammed is None else np.asarray(jammed, np.int8)
    status = jammed.astype(np.int32) if status is None else np.asarray(status, np.int32)
    return xr.Dataset(
        {
            "phi": ("state", np.asarray(phi, float)),
            "sigma": ("state", np.asarray(sigma, float)),
            "viscosity": ("state", np.asarray(eta, float)),
            "viscosity_err": ("state", 0.02 * np.asarray(eta, float)),
            "jammed": ("state", jammed),
            "status": ("state", status),
        }
    )


def test_fewer_points_than_parameters():
    phi, sigma = _grid()
    eta = mf.viscosity(phi, sigma, TRUE)
    with pytest.raises(mf.MeanFieldError, match="5 flowing state points for 5 free parameters"):
        mf.fit_meanfield(phi[:5], sigma[:5], eta[:5], 0.02 * eta[:5])
    fc = _flowcurve(phi[:4], sigma[:4], eta[:4])
    ds = build_meanfield_dataset(fc)  # note mode: written, with NaN parameters and the reason
    assert ds.attrs["fit_status"] == "failed"
    assert ds.attrs["fit_status_reason"].startswith("4 flowing state points for 5 free parameters")
    assert np.all(np.isnan(ds["fit_parameters"].values))
    assert ds.attrs["paper_fit_status"] == "ok"  # two jamming fractions from four points still work
    with pytest.raises(mf.MeanFieldError, match="4 flowing state points"):
        build_meanfield_dataset(fc, on_failure="error")


def test_all_jammed():
    fc = _flowcurve([0.8, 0.8, 0.82], [1.0, 10.0, 10.0], [1e6, 1e7, 1e7], jammed=[1, 1, 1])
    ds = build_meanfield_dataset(fc)
    assert ds.attrs["fit_status"] == "failed"
    assert "all 3 state points are excluded" in ds.attrs["fit_status_reason"]
    assert ds.attrs["diagram_source"] == "none"
    assert list(ds["flow_state"].values) == [2, 2, 2]
    assert ds.attrs["excluded_points"].count("jammed") == 3
    with pytest.raises(mf.MeanFieldError, match="all 3 state points are excluded"):
        build_meanfield_dataset(fc, on_failure="error")


def test_nan_state_point_is_excluded_and_listed():
    phi, sigma = _grid()
    eta = mf.viscosity(phi, sigma, TRUE)
    with pytest.raises(mf.MeanFieldError, match=r"phi=0.7, sigma=0.3 has viscosity = nan"):
        mf.fit_meanfield(phi, sigma, np.where(np.arange(eta.size) == 1, np.nan, eta), 0.02 * eta)
    bad = eta.copy()
    bad[1] = np.nan
    ds = build_meanfield_dataset(_flowcurve(phi, sigma, bad))
    assert ds["used_in_fit"].values[1] == 0 and ds["exclusion_reason"].values[1] == "viscosity = nan"
    assert "phi=0.7 sigma=0.3: viscosity = nan" in ds.attrs["excluded_points"]
    assert ds.attrs["fit_points"] == eta.size - 1 and ds.attrs["fit_status"] == "ok"
    np.testing.assert_allclose(ds["fit_parameters"].values, TRUE, rtol=1e-7)


def test_degenerate_single_phi_is_refused():
    """With one phi, alpha -> c^2 alpha and phi_J - phi -> c (phi_J - phi) leave eta_r unchanged."""
    sigma = SIGMA
    eta = mf.viscosity(0.76, sigma, TRUE)
    with pytest.raises(mf.MeanFieldError, match="do not determine"):
        mf.fit_meanfield(np.full(sigma.size, 0.76), sigma, eta, 0.02 * eta)


def test_dst_onset_where_beta_crosses_one():
    phi = np.array([0.76, 0.77, 0.78, 0.80])
    beta = 1 + 20 * (phi - 0.785)
    err = np.array([0.05, 0.05, 0.08, 0.1])
    root, root_err = mf.dst_onset(phi, beta, err)
    assert root == pytest.approx(0.785, abs=1e-12)
    # the delta-method error against the scatter of roots of perturbed data (a linear-enough problem)
    rng = np.random.default_rng(0)
    roots = [mf.dst_onset(phi, beta + err * rng.normal(size=4), err)[0] for _ in range(2000)]
    assert np.std(roots) == pytest.approx(root_err, rel=3 / math.sqrt(4000) + 0.02)
    assert all(math.isnan(v) for v in mf.dst_onset(phi[:1], beta[:1], err[:1]))
    assert all(math.isnan(v) for v in mf.dst_onset(phi, 2 - beta, err))  # beta falling with phi


# --------------------------------------------------------------------------- the paper's stress axis


@pytest.mark.parametrize("c_true", [1.0, 2.44])
def test_stress_axis_factor_recovers_a_rescaled_axis(c_true):
    """Data of the paper's model on a stress axis c times the paper's (sigma_ours = c sigma_paper,
    3 % lognormal noise): the fit returns sigma* = 0.78 c, the other four parameters unchanged, and
    stress_axis_factor gives c within two standard errors (the model sees sigma only through
    sigma*/sigma); the paper's own axis (c = 1) gives 1."""
    phi, sigma = _grid()
    eta = mf.viscosity(phi, sigma, TRUE)
    noisy = eta * np.exp(0.03 * np.random.default_rng(3).normal(size=eta.size))
    fit = mf.fit_meanfield(phi, c_true * sigma, noisy, 0.03 * noisy, error_scaling="absolute")
    ref = mf.fit_meanfield(phi, sigma, noisy, 0.03 * noisy, error_scaling="absolute")
    # the same data on a rescaled axis: the same fit, sigma* (and its error) times c
    np.testing.assert_allclose(fit.parameters[1:], ref.parameters[1:], rtol=1e-6)
    assert fit.parameters[0] == pytest.approx(c_true * ref.parameters[0], rel=1e-6)
    c, c_err = mf.stress_axis_factor(fit.parameters[0], fit.err[0])
    assert c_err == pytest.approx(c_true * ref.err[0] / 0.78, rel=1e-4)
    assert abs(c - c_true) < 2 * c_err
    assert all(math.isnan(v) for v in mf.stress_axis_factor(math.nan, math.nan))
