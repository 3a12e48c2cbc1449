"""Claim (a), statistics v3, planted on synthetic flow curves through the meanfield stage's own code
(`build_meanfield_dataset`), in three directions per part: a planted effect is reproduced, the
null input is not, and the planted effect drowned in noise is not resolved. And Fig. 2's flow
states: no point labelled against its own local slope.

The flow curves are the Wyart-Cates model (paper Eqs. 6-8) at sigma* = 1.844, alpha^0 = 0.279,
alpha^mu = 0.658 (the default run's fit) with jamming fractions shifted so that beta = 1 (over the
window 1 <= sigma <= 3) falls where a test needs it. Thirteen stresses per level, nine outside the
window, with 0.2 % errors there pin the mean-field fit; the window's points have 0.5 %."""

import math

import numpy as np
import pytest
import xarray as xr

from forcespace.claims.claim_rheology import claim_a
from forcespace.claims.inputs import Inputs
from forcespace.claims.settings import Settings
from forcespace.claims.verdict import NOT_REPRODUCED, NOT_RESOLVED, REPRODUCED
from forcespace.rheology import meanfield as mf
from forcespace.rheology.statediagram import build_meanfield_dataset

CFG = Settings()
LEVELS = (0.75, 0.76, 0.77, 0.78, 0.79)
SIGMA = (0.05, 0.1, 0.2, 0.3, 0.5, 1, 1.5, 2, 3, 5, 10, 20, 50)
WINDOW = (1.0, 3.0)


def _parameters(shift):
    """The model with both jamming fractions moved by `shift` (shift 0.01: beta = 1 at 0.786)."""
    return np.array([1.844, 0.279, 0.658, 0.848 + shift, 0.7947 + shift])


def _flowcurve(eta_of, rel_in=0.005, rel_out=0.002, noise=0.0, seed=0, levels=LEVELS):
    """A flowcurve dataset on LEVELS x SIGMA with eta_r = eta_of(phi, sigma), relative errors rel_in
    inside the window and rel_out outside, and Gaussian scatter of `noise` errors in ln eta_r."""
    rng = np.random.default_rng(seed)
    phi, sigma = (a.ravel() for a in np.meshgrid(levels, SIGMA, indexing="ij"))
    inside = (sigma >= WINDOW[0]) & (sigma <= WINDOW[1])
    rel = np.where(inside, rel_in, rel_out)
    eta = eta_of(phi, sigma) * np.exp(noise * rel * rng.normal(size=len(phi)))
    n = len(phi)
    return xr.Dataset(
        {
            "phi": ("state", phi),
            "sigma": ("state", sigma),
            "viscosity": ("state", eta),
            "viscosity_err": ("state", rel * eta),
            "jammed": ("state", np.zeros(n, np.int8)),
            "status": ("state", np.zeros(n, np.int32)),
        }
    )


def _claim_a(fc):
    ds = build_meanfield_dataset(fc, sigma_min=WINDOW[0], sigma_max=WINDOW[1])
    return ds, claim_a(Inputs(meanfield=ds), CFG)


def _model(shift):
    p = _parameters(shift)
    return lambda phi, sigma: mf.viscosity(phi, sigma, p)


def test_a_planted_flow_curves_reproduce_all_three():
    """The model itself: beta rises 0.74 -> 1.09 over 0.75-0.79 (d beta/d phi about 7 > 1), beta =
    1 at 0.786 (paper 0.785), and the fit read the same way gives the same phi(beta = 1)."""
    ds, (a1, a2, a3) = _claim_a(_flowcurve(_model(0.01)))
    assert [a1.verdict, a2.verdict, a3.verdict] == [REPRODUCED] * 3, (a1.note, a2.note, a3.note)
    assert a2.value == pytest.approx(0, abs=1e-4)
    # phi_C lies below the windowed reading by construction: the old a2 had this offset built in
    assert float(ds["phi_C"]) < float(ds["phi_dst_onset_model"]) - 0.005


def test_a1_null_flat_beta_is_not_reproduced():
    """Power laws eta_r = 50 e^(40 (phi - 0.75)) sigma^0.8 at every phi: beta is 0.8 at every level,
    d beta/d phi = 0 +- its error, below 1: not reproduced."""
    ds, (a1, _, _) = _claim_a(_flowcurve(lambda phi, sigma: 50 * np.exp(40 * (phi - 0.75)) * sigma**0.8))
    np.testing.assert_allclose(ds["beta"].values, 0.8, rtol=1e-9)
    assert a1.verdict == NOT_REPRODUCED, a1.note


def test_a2_null_data_steeper_than_the_fit_is_not_reproduced():
    """Flow curves whose window points at phi >= 0.77 thicken by an extra sigma^0.3 that the model,
    pinned by the points outside the window, cannot follow: the data cross beta = 1 near 0.766,
    the fit read the same way near 0.786, more than 0.01 apart beyond two errors."""
    base = _model(0.01)

    def steeper(phi, sigma):
        inside = (sigma >= WINDOW[0]) & (sigma <= WINDOW[1]) & (phi > 0.765)
        return base(phi, sigma) * np.where(inside, (sigma / WINDOW[0]) ** 0.3, 1.0)

    ds, (_, a2, _) = _claim_a(_flowcurve(steeper))
    assert a2.verdict == NOT_REPRODUCED, a2.note
    assert float(ds["phi_dst_onset"]) < float(ds["phi_dst_onset_model"]) - 0.01


def test_a3_null_onset_elsewhere_is_not_reproduced():
    """The model shifted by 0.03: beta = 1 near 0.825, 0.04 from the paper's 0.785."""
    _, (_, _, a3) = _claim_a(_flowcurve(_model(0.03)))
    assert a3.verdict == NOT_REPRODUCED and a3.value > CFG.phi_tolerance, a3.note


@pytest.mark.parametrize("seed", range(3))
def test_a_planted_in_noise_is_not_resolved(seed):
    """The planted flow curves with 30 % errors and scatter of that size: none of a1, a2, a3 is
    decided either way."""
    _, rows = _claim_a(_flowcurve(_model(0.01), rel_in=0.3, rel_out=0.3, noise=1.0, seed=seed))
    assert [r.verdict for r in rows] == [NOT_RESOLVED] * 3, [(r.part, r.value, r.error) for r in rows]


def test_a_level_that_does_not_cover_the_window_is_flagged_not_refitted():
    """A level jammed inside the window keeps no beta (flagged with the reason) and a1 and a3 list
    it as excluded; the other levels keep their window."""
    fc = _flowcurve(_model(0.01))
    jam = (fc["phi"].values == 0.79) & (fc["sigma"].values >= 2)
    fc["jammed"].values[jam] = 1
    fc["status"].values[jam] = 1
    ds, (a1, _, a3) = _claim_a(fc)
    k = list(ds["phi_level"].values).index(0.79)
    assert math.isnan(float(ds["beta"].values[k])) and str(ds["beta_status"].values[k]) == "failed"
    assert "not flowing at sigma = 2, 3" in str(ds["beta_status_reason"].values[k])
    assert "phi=0.79: excluded" in a1.note and "phi=0.79: excluded" in a3.note
    assert np.all(ds["thickening_points"].values[:k] == 4)


def test_birge_scaled_errors_reach_beta_and_the_onset():
    """Power laws with beta = 1 + 10 (phi - 0.785) (straight in both ln sigma and phi, so only
    scatter raises a chi2): scatter 5 times the stated errors widens every beta error to at least
    formal x sqrt(chi2_red), and meanfield.nc's phi(beta = 1) is the line through those scaled
    errors, its error at least twice the unscattered one (a formal error would not move)."""

    def power(phi, sigma):
        return 50 * sigma ** (1 + 10 * (phi - 0.785))

    calm, _ = _claim_a(_flowcurve(power))
    loud, _ = _claim_a(_flowcurve(power, noise=5.0, seed=3))
    floor = loud["beta_err_formal"].values * np.sqrt(np.maximum(1, loud["beta_chi2_reduced"].values))
    assert np.all(loud["beta_err"].values >= floor * (1 - 1e-12))
    assert np.all(loud["beta_error_scale"].values > 1)
    onset = mf.dst_onset(loud["phi_level"].values, loud["beta"].values, loud["beta_err"].values)
    assert onset == pytest.approx((float(loud["phi_dst_onset"]), float(loud["phi_dst_onset_err"])))
    assert float(calm["phi_dst_onset"]) == pytest.approx(0.785, abs=1e-9)
    assert float(loud["phi_dst_onset_err"]) > 2 * float(calm["phi_dst_onset_err"])


# --------------------------------------------------------------------------- Fig. 2 flow states


def _labels_against_slopes(ds):
    """Points labelled DST with a local slope below 1 - (0.1 + 2 errors), or CST above 1 + (0.1 + 2
    errors)."""
    state, slope, err = (ds[v].values for v in ("flow_state", "local_slope", "local_slope_err"))
    dst_low = (state == 1) & (slope < 1 - (0.1 + 2 * err))
    cst_high = (state == 0) & (slope > 1 + (0.1 + 2 * err))
    wrong = dst_low | cst_high
    return list(zip(ds["phi"].values[wrong], ds["sigma"].values[wrong], strict=True))


@pytest.mark.parametrize("noise", [0.0, 3.0])
def test_fig2_labels_each_point_by_its_own_local_slope(noise):
    """Synthetic flow curves that cross slope 1 inside some levels (CST below, DST above the
    envelope's lower branch): no point is labelled against its own slope, both labels occur at the
    top level, and with exact data each label agrees with the model's own slope except near 1."""
    ds, _ = _claim_a(_flowcurve(_model(0.01), noise=noise, seed=1))
    assert _labels_against_slopes(ds) == []
    top = ds["phi"].values == 0.79
    assert {0, 1} <= set(ds["flow_state"].values[top].tolist())
    if noise == 0:
        model = ds["local_slope_model"].values
        far = np.abs(model - 1) > 0.2
        assert np.all(ds["envelope_agrees"].values[far] == 1)


def test_fig2_a_level_label_would_fail_the_check():
    """The check can fail: labelling every point of a level by the level's beta (the old rule) puts
    a slope far below 1 under DST on the same flow curves."""
    ds, _ = _claim_a(_flowcurve(_model(0.01)))
    old = ds["flow_state"].copy()
    verdict = ds["dst_verdict"].values
    for k, level in enumerate(ds["phi_level"].values):
        if verdict[k] >= 1:
            old.values[ds["phi"].values == level] = 1
    assert _labels_against_slopes(ds.assign(flow_state=old)) != []
