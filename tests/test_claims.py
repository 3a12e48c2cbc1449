"""Claims stage: every statistic on synthetic data with a known answer, the three verdicts, a grid
that lacks a state point, bad files named, and the stage's outputs."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from forcespace.claims import curves
from forcespace.claims import statistics as st
from forcespace.claims import verdict as vd
from forcespace.claims.claim_clusters import claim_c, claim_d
from forcespace.claims.claim_md import claim_g
from forcespace.claims.claim_potential import claim_e, claim_f
from forcespace.claims.claim_rheology import claim_a, claim_b
from forcespace.claims.inputs import Inputs, read_inputs, state_key
from forcespace.claims.settings import STATISTICS_VERSION, Settings
from forcespace.claims.verdict import (
    ERROR_TOO_LARGE,
    FIT_NOT_OK,
    INPUT_MISSING,
    NOT_REPRODUCED,
    NOT_RESOLVED,
    REPRODUCED,
    Row,
    decide,
)
from forcespace.cli import main
from forcespace.clusters.counts import mean_curves
from forcespace.clusters.dataset import _ragged_lengths
from forcespace.configdoc import SCHEMA
from forcespace.errors import ContractError
from forcespace.io import global_attrs, write_dataset
from forcespace.potential.fourier import hankel0, lowq_fit
from forcespace.rheology.pdf import shear_rate_distribution
from forcespace.schema import config as schema_config

CFG = Settings(l_bin=1.1)  # claims e, f at the potentials given, not at the l_bin rule's pick


# --------------------------------------------------------------------------- verdicts


def test_decide_gives_each_outcome_from_the_interval():
    assert decide(">", 1.0, 1.2, 1.5) == REPRODUCED
    assert decide(">", 1.0, 0.2, 0.9) == NOT_REPRODUCED
    assert decide(">", 1.0, 0.8, 1.3) == NOT_RESOLVED
    assert decide("<", 1.0, 0.2, 0.9) == REPRODUCED
    assert decide("<", 1.0, 1.1, 2.0) == NOT_REPRODUCED
    # |x| < t: an interval across zero means |x| in [0, max]
    assert decide("|x| <", 0.5, -0.3, 0.4) == REPRODUCED
    assert decide("|x| <", 0.5, -0.9, -0.6) == NOT_REPRODUCED
    assert decide("|x| <", 0.5, -0.7, 0.1) == NOT_RESOLVED
    assert decide(">=", 1, 1, 3) == REPRODUCED and decide(">=", 1, 0, 0) == NOT_REPRODUCED
    assert decide(">=", 1, 0, 2) == NOT_RESOLVED
    assert decide(">", 0.0, math.nan, 1.0) == NOT_RESOLVED
    # |x| > t: the interval of |x| above t, below it, or across it
    assert decide("|x| >", 0.5, -0.9, -0.6) == REPRODUCED
    assert decide("|x| >", 0.5, -0.3, 0.4) == NOT_REPRODUCED
    assert decide("|x| >", 0.5, 0.2, 0.9) == NOT_RESOLVED


def _row(test=">", threshold=0.0):
    return Row("x", "x1", "statement", "statistic", "1", test, threshold)


def test_tested_uses_n_sigmas_and_says_why_unresolved():
    assert vd.tested(_row(), 1.0, 0.4, 2.0).verdict == REPRODUCED  # [0.2, 1.8] above 0
    r = vd.tested(_row(), 1.0, 0.6, 2.0)  # [-0.2, 2.2] straddles 0
    assert (r.verdict, r.cause) == (NOT_RESOLVED, ERROR_TOO_LARGE)
    assert vd.tested(_row(), -1.0, 0.3, 2.0).verdict == NOT_REPRODUCED
    r = vd.tested(_row(), 1.0, math.nan, 2.0)
    assert (r.verdict, r.cause) == (NOT_RESOLVED, ERROR_TOO_LARGE) and "no error" in r.note


def test_tested_all_fails_on_any_failure_and_reports_the_decisive_state():
    r = vd.tested_all(_row("<", 1.0), ["s1", "s2", "s3"], [0.1, 1.5, 0.95], [0.1, 0.1, 0.2], 2.0)
    assert r.verdict == NOT_REPRODUCED and r.value == 1.5 and "decided by s2" in r.note
    r = vd.tested_all(_row("<", 1.0), ["s1", "s3"], [0.1, 0.95], [0.1, 0.2], 2.0)
    assert r.verdict == NOT_RESOLVED and r.value == 0.95
    r = vd.tested_all(_row("<", 1.0), ["s1", "s2"], [0.1, 0.5], [0.1, 0.1], 2.0)
    assert r.verdict == REPRODUCED and r.value == 0.5  # the pass closest to the threshold
    # every state point tested is kept (the seed comparison and the paper study's unresolved page read each)
    assert r.components == [("s1", 0.1, 0.1), ("s2", 0.5, 0.1)]
    assert vd.tested(_row(), 1.0, 0.4, 2.0).components == [("", 1.0, 0.4)]
    assert vd.unresolved(_row(), vd.INPUT_MISSING, "none").components == []


# --------------------------------------------------------------------------- (b) non-Gaussianity


def test_non_gaussianity_of_gaussian_and_exponential_samples():
    """d = sqrt(S^2 + K^2/4): 0 for a Gaussian, sqrt(4 + 36/4) = sqrt(13) for an exponential; the
    moments and their errors from the block bootstrap of the PDF stage."""
    rng = np.random.default_rng(11)
    out = {}
    for name, x in (("gauss", rng.normal(size=20_000)), ("exp", rng.exponential(size=20_000))):
        res = shear_rate_distribution(x, n_boot=300, seed=12)
        d, e = st.non_gaussianity(
            res["skewness"], res["skewness_err"], res["excess_kurtosis"], res["excess_kurtosis_err"]
        )
        out[name] = (float(d), float(e))
    d, e = out["gauss"]
    assert d < 4 * e and e < 0.05  # |S|, |K| are noise: d is of order its error
    d, e = out["exp"]
    assert abs(d - math.sqrt(13)) < 4 * e


def _pdf_dataset(states, s_err=0.05, k_err=0.1):
    """shear_rate_pdf.nc-like data: states = [(phi, sigma, S, K)] with errors s_err, k_err."""
    phi, sigma, s, k = (np.array(v, dtype=float) for v in zip(*states, strict=True))
    n = len(phi)
    state = ("state",)
    return xr.Dataset(
        {
            "phi": (state, phi, {"units": "1"}),
            "sigma": (state, sigma, {"units": "sigma0"}),
            "status": (state, np.zeros(n, np.int32), {"units": "1"}),
            "skewness": (state, s, {"units": "1"}),
            "skewness_err": (state, np.full(n, s_err), {"units": "1"}),
            "excess_kurtosis": (state, k, {"units": "1"}),
            "excess_kurtosis_err": (state, np.full(n, k_err), {"units": "1"}),
            "shear_rate_mean": (state, np.ones(n), {"units": "gammadot0"}),
            "shear_rate_mean_err": (state, np.full(n, 0.01), {"units": "gammadot0"}),
            "shear_rate_std": (state, 0.2 + np.abs(s) / 4, {"units": "gammadot0"}),
            "shear_rate_std_err": (state, np.full(n, 0.01), {"units": "gammadot0"}),
        },
        attrs=global_attrs("test pdf", {}, None, "test"),
    )


# --------------------------------------------------------------------------- trends


def test_weighted_line_recovers_a_known_slope_with_its_error():
    rng = np.random.default_rng(3)
    x = np.linspace(0, 2, 9)
    err = np.full(x.size, 0.1)
    slopes = []
    for _ in range(400):
        line = st.weighted_line(x, 1.0 + 0.5 * x + err * rng.standard_normal(x.size), err)
        slopes.append(line["slope"])
    # the stated error (no Birge widening on average) matches the scatter of the slope
    sxx = np.sum((x - x.mean()) ** 2)
    assert np.std(slopes) == pytest.approx(0.1 / math.sqrt(sxx), rel=0.15)
    assert abs(np.mean(slopes) - 0.5) < 4 * 0.1 / math.sqrt(sxx) / math.sqrt(400)
    assert math.isnan(st.weighted_line([1.0, 1.0], [0, 1], [1, 1])["slope"])  # no two distinct x


def test_claim_b_paired_difference_planted_null_and_drowned():
    """b1: d(0.80) - d(0.77) at equal stress. Planted: S = 1, K = 2 at 0.80 (d = 1.41) against
    S = 0.1 at 0.77 (d = 0.1), a difference of 1.31 > 0.5 with errors 0.07; null: the same moments
    at both; drowned: the planted moments with errors 1.0 (on S) and 2.0 (on K), d's error 1.4."""
    planted = [(0.77, 2, 0.1, 0.0), (0.77, 5, 0.1, 0.0), (0.8, 2, 1.0, 2.0), (0.8, 5, 1.0, 2.0)]
    null = [(0.77, 2, 0.1, 0.0), (0.77, 5, 0.1, 0.0), (0.8, 2, 0.1, 0.0), (0.8, 5, 0.1, 0.0)]
    (b1,) = claim_b(Inputs(pdf=_pdf_dataset(planted)), CFG)
    assert b1.verdict == REPRODUCED and b1.value == pytest.approx(math.sqrt(2) - 0.1)
    assert "sigma_gd/<gd>" in b1.note
    (b1,) = claim_b(Inputs(pdf=_pdf_dataset(null)), CFG)
    assert b1.verdict == NOT_REPRODUCED and b1.value == pytest.approx(0.0)
    (b1,) = claim_b(Inputs(pdf=_pdf_dataset(planted, s_err=1.0, k_err=2.0)), CFG)
    assert (b1.verdict, b1.cause) == (NOT_RESOLVED, ERROR_TOO_LARGE)
    # a stress below the DST range does not enter
    (b1,) = claim_b(Inputs(pdf=_pdf_dataset([*planted, (0.77, 0.5, 3.0, 9.0), (0.8, 0.5, 0.0, 0.0)])), CFG)
    assert b1.verdict == REPRODUCED and "sigma=0.5" not in b1.note


def test_grid_without_a_needed_phi_gives_a_named_not_resolved_row():
    pdf = _pdf_dataset([(0.76, 2, 0.0, 0.0), (0.8, 2, 2.0, 6.0)])
    (b1,) = claim_b(Inputs(pdf=pdf), CFG)
    assert (b1.verdict, b1.cause) == (NOT_RESOLVED, INPUT_MISSING)
    assert "phi = 0.77 is not on the grid" in b1.note and "0.76, 0.8" in b1.note
    pdf = _pdf_dataset([(0.77, 0.5, 0.0, 0.0), (0.8, 0.5, 2.0, 6.0)])
    (b1,) = claim_b(Inputs(pdf=pdf), CFG)
    assert b1.cause == INPUT_MISSING and "no stress >= 2 at phi = 0.77" in b1.note


# --------------------------------------------------------------------------- (c), (d) cluster curves

S_REAL, S_FORCE = np.linspace(0, 4, 401), np.linspace(0, 3, 601)


def _clusters_dataset(phi, sigma, real, force, n_real, n_force):
    """clusters.nc-like data from per-snapshot MST lengths (the clusters stage's averaging and its
    ragged per-snapshot lengths)."""
    cr = mean_curves(real, [n_real] * len(real), S_REAL, 0.03)
    cf = mean_curves(force, [n_force] * len(force), S_FORCE, 0.05)
    data = {}
    for tag, c, dim in (("real", cr, "s_real"), ("force", cf, "s_force")):
        data[f"n_clusters_{tag}"] = (dim, c["n_clusters"], {"units": "1"})
        data[f"n_clusters_{tag}_err"] = (dim, c["n_clusters_err"], {"units": "1"})
        data[f"dn_clusters_{tag}_ds"] = (dim, c["dn_ds"], {"units": "1"})
        data[f"dn_clusters_{tag}_ds_err"] = (dim, c["dn_ds_err"], {"units": "1"})
    data.update(_ragged_lengths("real", real, "a"), **_ragged_lengths("force", force, "h*"))
    data["n_points_force"] = ("snapshot", np.full(len(force), n_force), {"units": "1"})
    ds = xr.Dataset(data, coords={"s_real": ("s_real", S_REAL), "s_force": ("s_force", S_FORCE)})
    ds.attrs.update(phi=phi, sigma=sigma, N=n_real, n_snapshots=len(real), smoothing_force=0.05)
    return ds


def _real(rng, centre=2.4, n=500, snapshots=12, jitter=0.0):
    """MST lengths of real-space snapshots: n - 1 normal lengths around `centre` (a), each snapshot
    shifted by N(0, jitter) (snapshot-to-snapshot fluctuations)."""
    return [
        np.sort(rng.normal(centre + jitter * rng.standard_normal(), 0.2, n - 1)) for _ in range(snapshots)
    ]


def _force_null(rng, n=1000, scale=0.15):
    """Force-space MST lengths without a plateau: exponential lengths (a monotone decay rate)."""
    return np.sort(np.minimum(rng.exponential(scale, n - 1), 2.9))


def _force_plateau(rng, n=1000, p_end=1.0):
    """The factor-2 plateau: N_c falls 1000 -> 100 over s* 0-0.3, 100 -> 50 over 0.3-p_end, then
    to 1 over the next 0.5 (uniform MST lengths in each range); n scales the counts."""
    fast, slow = int(0.9 * n), int(0.05 * n)
    parts = [
        rng.uniform(0, 0.3, fast),
        rng.uniform(0.3, p_end, slow),
        rng.uniform(p_end, p_end + 0.5, n - 1 - fast - slow),
    ]
    return np.sort(np.concatenate(parts))


def _cluster_inputs(
    real_shift=0.0,
    force_scales=(0.15, 0.15),
    plateau=True,
    p_ends=None,
    jitter=0.0,
    snapshots=12,
    sigmas=(0.5, 2, 5),
):
    """clusters files at phi 0.76 and 0.8: real space shifted by real_shift at 0.8; force space
    exponential (scale per phi) except, with `plateau`, the factor-2 plateau at 0.8 and sigma >= 2
    (ending at p_ends[sigma], default 1.0)."""
    rng = np.random.default_rng(7)
    clusters = {}
    for i, phi in enumerate((0.76, 0.8)):
        for sigma in sigmas:
            real = _real(rng, 2.4 + (real_shift if phi == 0.8 else 0.0), jitter=jitter, snapshots=snapshots)
            if plateau and phi == 0.8 and sigma >= 2:
                p_end = (p_ends or {}).get(sigma, 1.0)
                force = [_force_plateau(rng, p_end=p_end) for _ in range(snapshots)]
            else:
                force = [_force_null(rng, scale=force_scales[i]) for _ in range(snapshots)]
            clusters[state_key(phi, sigma)] = (_clusters_dataset(phi, sigma, real, force, 500, 1000), "x.nc")
    return Inputs(clusters=clusters)


def test_block_bootstrap_draws_consecutive_blocks():
    idx = curves.block_bootstrap(10, 3, 50, np.random.default_rng(1))
    assert idx.shape == (50, 10) and idx.min() >= 0 and idx.max() <= 9
    assert np.all(np.diff(idx[:, :3], axis=1) == 1)  # the first block is consecutive
    assert curves.block_bootstrap(4, 10, 5, np.random.default_rng(1)).shape == (5, 4)  # block clipped


def test_curve_distance_is_the_w1_distance_of_the_mst_lengths():
    """integral |N_c/N (A) - N_c/N (B)| ds = (N - 1)/N W1(lengths A, lengths B) on a grid covering
    both (one snapshot each; the trapezoid on a 0.01 grid resolves the steps to 1e-2 of a bin)."""
    from scipy.stats import wasserstein_distance

    rng = np.random.default_rng(3)
    a, b = np.sort(rng.normal(2.0, 0.2, 499)), np.sort(rng.normal(2.3, 0.3, 499))
    ca, _ = curves.count_curves([a], [500], S_REAL)
    cb, _ = curves.count_curves([b], [500], S_REAL)
    d = curves.curve_distance(ca / 500, cb / 500, S_REAL)
    assert d == pytest.approx(499 / 500 * wasserstein_distance(a, b), abs=0.01 * 0.01 + 1e-3)


def test_distance_excess_is_zero_for_one_distribution_and_the_shift_for_two():
    """One distribution: the excess over the half-run floor is consistent with 0 within its error
    (the null); a shift of 0.1 a: the excess is the shift, within its error."""
    rng = np.random.default_rng(5)
    same = [curves.count_curves(_real(rng), [500] * 12, S_REAL)[0] / 500 for _ in range(2)]
    res = curves.distance_excess(*same, S_REAL, block=2, n_boot=200, seed=1)
    assert abs(res["excess"]) < 3 * res["excess_err"] and res["excess_err"] < 0.005
    shifted = curves.count_curves(_real(rng, 2.5), [500] * 12, S_REAL)[0] / 500
    res = curves.distance_excess(same[0], shifted, S_REAL, block=2, n_boot=200, seed=1)
    assert abs(res["excess"] - 0.1 * 499 / 500) < 3 * res["excess_err"] + 0.005


def test_rate_hump_of_a_factor_two_plateau_and_of_monotone_rates():
    """The factor-2 plateau (1000 -> 100 -> 50 -> 1): the log rate falls from about 7.7 to 1 and
    recovers, a dip depth near 0.87 and the hump at the end of the last decay; exponential lengths
    (constant log rate) and Rayleigh lengths (a rising rate, structureless points) have none that
    reaches 0.5."""
    rng = np.random.default_rng(2)
    snaps = [_force_plateau(rng) for _ in range(12)]
    c, d = curves.count_curves(snaps, [1000] * 12, S_FORCE, 0.05)
    res = curves.rate_hump(S_FORCE, c, d, 0.05, 2.5, 2, 200, 1, CFG.hump_tail_fraction)
    assert res["depth"] > 0.8 and res["depth_err"] < 0.05 and 1.3 < res["s_h"] <= 1.5
    assert 0.3 < res["s_dip"] < 1.0
    for lengths in (lambda: _force_null(rng), lambda: np.sort(rng.rayleigh(0.3, 999))):
        c, d = curves.count_curves([lengths() for _ in range(12)], [1000] * 12, S_FORCE, 0.05)
        res = curves.rate_hump(S_FORCE, c, d, 0.05, 2.5, 2, 200, 1, CFG.hump_tail_fraction)
        assert res["depth"] + 2 * res["depth_err"] < 0.5
    assert curves.rate_valley([0, 1, 2, 3], [4.0, 3.0, 2.0, 1.0])["depth"] == 0.0  # monotone: no dip
    v = curves.rate_valley([0, 1, 2, 3, 4], [4.0, 1.0, 2.0, 3.0, 0.5])
    assert v["depth"] == pytest.approx(2 / 3) and v["s_dip"] == 1 and v["s_h"] == pytest.approx(3.0, abs=0.5)


def test_hump_drowned_in_noise_is_not_resolved_and_never_wrong():
    """The factor-2 plateau with 40 vertices a snapshot and 5 snapshots: Poisson noise of a few
    merges per range. Over 20 seeds no verdict is 'not reproduced' (noise does not turn a planted
    plateau into its absence) and a good part is 'not resolved'; at 1000 vertices all reproduced."""
    found = {40: [], 1000: []}
    for n in found:
        for seed in range(20):
            rng = np.random.default_rng(seed)
            c, d = curves.count_curves([_force_plateau(rng, n) for _ in range(5)], [n] * 5, S_FORCE, 0.05)
            r = curves.rate_hump(S_FORCE, c, d, 0.05, 2.5, 1, 200, 1, CFG.hump_tail_fraction)
            found[n].append(
                decide(
                    ">", CFG.hump_min_depth, r["depth"] - 2 * r["depth_err"], r["depth"] + 2 * r["depth_err"]
                )
            )
    assert found[1000] == [REPRODUCED] * 20
    assert NOT_REPRODUCED not in found[40] and found[40].count(NOT_RESOLVED) >= 5


def test_jammed_runs_and_few_snapshots_are_left_out_and_named():
    inp = _cluster_inputs(sigmas=(0.5, 2, 5))
    keys = sorted(inp.clusters)
    run_state = np.array([1 if k == state_key(0.8, 5) else 0 for k in keys])  # (0.8, 5) jammed
    inp.flowcurve = xr.Dataset(
        {
            "phi": ("state", [k[0] for k in keys]),
            "sigma": ("state", [k[1] for k in keys]),
            "run_state": ("state", run_state),
        }
    )
    d1, _, _ = claim_d(inp, CFG)
    assert d1.verdict == REPRODUCED and "decided by sigma=2" in d1.note
    assert "sigma=5 excluded (run jammed)" in d1.note
    c1, _ = claim_c(inp, CFG)
    assert "sigma=5 (run jammed)" in c1.note
    few = Settings(min_snapshots=13)
    _, _, d3 = claim_d(_cluster_inputs(sigmas=(0.5, 2, 5)), few)
    assert (d3.verdict, d3.cause) == (NOT_RESOLVED, ERROR_TOO_LARGE) and "12 snapshot(s) < 13" in d3.note
    # a clusters file from before the per-snapshot lengths is named, not silently used
    old = _cluster_inputs(sigmas=(2,))
    for key, (ds, p) in old.clusters.items():
        old.clusters[key] = (ds.drop_vars(["mst_length_force", "force_edge_count"]), p)
    d1, _, _ = claim_d(old, CFG)
    assert d1.cause == INPUT_MISSING and "no per-snapshot MST lengths" in d1.note


# --------------------------------------------------------------------------- (e), (f) potentials

H = np.arange(0.025, 5.0, 0.05)


def _potential_dataset(
    phi,
    sigma,
    shoulder=0.0,
    excess_err=0.03,
    c2=1.0,
    c2_err=0.02,
    c2_well=None,
    rng=None,
    l_bin=1.1,
    status="ok",
):
    """potential.nc-like data: V* - V*_null a Gaussian of height `shoulder` at h* = 2 (width 0.2)
    at l_bin 1.1, both scaled with l_bin, with noise of `excess_err`; c2 of the LJ + Gaussian fit
    `c2`, of the well alone c2_well."""
    rng = rng or np.random.default_rng(0)
    x = H * 1.1 / l_bin
    excess = shoulder * np.exp(-((x - 2.0) ** 2) / (2 * 0.2**2)) + excess_err * rng.standard_normal(H.size)
    V_null = -np.log1p(0.5 * np.exp(-((H - 1.3) ** 2) / 0.1))  # the null's peak above l_bin
    V = V_null + excess
    q = np.linspace(0, 10, 21)
    params = np.array([1.0, 1.1, 0.3, 2.0, 0.2])
    ds = xr.Dataset(
        {
            "g": ("h", np.exp(-V), {"units": "1"}),
            "g_err": ("h", np.full(H.size, 0.01), {"units": "1"}),
            "V": ("h", V, {"units": "1"}),
            "V_err": ("h", np.full(H.size, excess_err), {"units": "1"}),
            "V_null": ("h", V_null, {"units": "1"}),
            "V_excess": ("h", excess, {"units": "1"}),
            "V_excess_err": ("h", np.full(H.size, excess_err), {"units": "1"}),
            "fit_parameters": ("parameter", params, {"units": "mixed"}),
            "fit_parameters_err": ("parameter", np.full(5, 0.05), {"units": "mixed"}),
            "fit_covariance": (("parameter", "parameter_b"), np.diag(np.full(5, 0.0025)), {"units": "mixed"}),
            "V_q": ("q", np.zeros(q.size), {"units": "1"}),
            "lowq_coefficients": ("power", np.array([-5.0, c2, 0.2]), {"units": "1"}),
            "lowq_coefficients_err": ("power", np.array([0.1, c2_err, 0.05]), {"units": "1"}),
            "lowq_stability": (("lowq_range", "power"), np.array([[-5.0, c2, 0.2]] * 2), {"units": "1"}),
            "c2_model": ("model", np.array([c2, c2 if c2_well is None else c2_well]), {"units": "1"}),
            "c2_model_err": ("model", np.array([c2_err, c2_err]), {"units": "1"}),
        },
        coords={
            "h": ("h", H),
            "q": ("q", q),
            "parameter": ("parameter", ["eps", "s", "A", "h0", "w"]),
            "parameter_b": ("parameter_b", ["eps", "s", "A", "h0", "w"]),
            "power": ("power", [0, 2, 4]),
            "model": ("model", ["lj_gauss", "lj"]),
        },
    )
    ds.attrs.update(
        global_attrs("test potential", {}, 1, "test"),
        phi=phi, sigma=sigma, l_bin=l_bin, fit_h_min=1.1, fit_h_max=4.0, fit_chi2_reduced=1.0,
        fit_status=status, full_fit_status=status, fit_model="lj_gauss", lowq_status="ok",
        null_model="matched kept count",
    )  # fmt: skip
    return ds


def _potentials(shoulder_cst=0.3, shoulder_dst=0.0, excess_err=0.03, sigmas=(0.5, 2, 5), **kw):
    rng = np.random.default_rng(4)
    return {
        state_key(phi, s): (_potential_dataset(phi, s, sh, excess_err, rng=rng, **kw), "p.nc")
        for phi, sh in ((0.76, shoulder_cst), (0.8, shoulder_dst))
        for s in sigmas
    }


def test_window_mean_error_is_the_correlated_bound():
    h = np.linspace(1.5, 2.5, 11)
    value, err, n = st.window_mean(h, np.full(11, 0.3), np.full(11, 0.1), 1.7, 2.3)
    assert (value, n) == (pytest.approx(0.3), 7) and err == pytest.approx(0.1)  # not 0.1 / sqrt(7)
    assert math.isnan(st.window_mean(h, h, h, 5, 6)[0])


def test_claim_e_shoulder_of_height_03_beside_its_null():
    """A shoulder of height 0.3 (mean 0.24 over [1.7, 2.3]) in V* - V*_null at 0.76 and none at
    0.8: e1, e2 reproduced. Null input: V* = V*_null at both (the null's own peak above l_bin stays
    in V* and V*_null alike), with bin errors of 0.02 (a null 2 errors below 0.1 at k = 2 is not
    below it at the k_2 = 2.28 of two stresses): not reproduced. Drowned: the same shoulder with
    bin errors of 0.3."""
    window = np.mean(0.3 * np.exp(-((H[(H >= 1.7) & (H <= 2.3)] - 2.0) ** 2) / 0.08))
    e1, e2 = claim_e(Inputs(potentials=_potentials()), CFG)
    assert e1.verdict == REPRODUCED and e2.verdict == REPRODUCED
    assert e2.value == pytest.approx(window, abs=4 * 0.03)
    assert "sigma=0.5" not in e1.note.split(";")[0]  # e1 in the DST range only: decided by 2 or 5
    e1, e2 = claim_e(Inputs(potentials=_potentials(shoulder_cst=0.0, excess_err=0.02)), CFG)
    assert e1.verdict == NOT_REPRODUCED and e2.verdict == NOT_REPRODUCED
    e1, e2 = claim_e(Inputs(potentials=_potentials(excess_err=0.3)), CFG)
    assert (e1.verdict, e2.verdict) == (NOT_RESOLVED, NOT_RESOLVED)
    # the shoulder at both packing fractions: e2 holds, the paired e1 does not
    e1, e2 = claim_e(Inputs(potentials=_potentials(shoulder_dst=0.3, excess_err=0.02)), CFG)
    assert e1.verdict == NOT_REPRODUCED and e2.verdict == REPRODUCED
    # a file without the null model is named
    old = {k: (ds.drop_vars(["V_excess", "V_excess_err"]), p) for k, (ds, p) in _potentials().items()}
    e1, _ = claim_e(Inputs(potentials=old), CFG)
    assert e1.cause == INPUT_MISSING and "no null model" in e1.note


def test_c2_of_a_gaussian_potential_from_its_transform():
    """V = A exp(-h^2 / 2 w^2) has the 2D transform 2 pi A w^2 exp(-q^2 w^2 / 2): c2 = -pi A w^4.
    The quartic fit on q <= 0.5 misses the q^6 term, 2 pi A w^2 (w^2/2)^3 / 6 relative to c2 of
    order (q w)^4 / 12, far below the tolerance."""
    for amplitude, w in ((1.0, 0.5), (2.0, 0.6)):
        q = np.linspace(0, 0.5, 51)
        V_q = hankel0(lambda h, a=amplitude, w=w: a * np.exp(-(h**2) / (2 * w * w)), q, 12 * w)
        c = lowq_fit(q, V_q, 0.5)
        assert c[0] == pytest.approx(2 * np.pi * amplitude * w**2, rel=1e-6)
        assert c[1] == pytest.approx(-np.pi * amplitude * w**4, rel=2e-3)


def _c2_inputs(c2_of, c2_err=0.02, c2_well=None):
    """Potentials whose LJ + Gaussian c2 is c2_of(phi, sigma)."""
    pots = {}
    for phi in (0.76, 0.8):
        for sigma in (0.5, 2, 5, 10):
            c2 = c2_of(phi, sigma)
            well = None if c2_well is None else c2_well(phi, sigma)
            pots[state_key(phi, sigma)] = (
                _potential_dataset(phi, sigma, c2=c2, c2_err=c2_err, c2_well=well),
                "p",
            )
    return Inputs(potentials=pots)


def test_claim_f_planted_null_and_drowned():
    """Planted: c2 = 4 at 0.76 at every stress; at 0.8, c2 = 3 (1 - 0.2 ln(sigma/0.5)), 25 % and more
    lower and falling by 0.2 per e-fold relative to... (relative slope about -0.3). Null: c2 = 4
    everywhere (f1, f2 not reproduced; f3 reproduced). Drowned: the planted values with errors of 2."""

    def planted(phi, sigma):
        return 4.0 if phi == 0.76 else 3.0 * (1 - 0.2 * math.log(sigma / 0.5))

    f1, f2, f3 = claim_f(_c2_inputs(planted), CFG)
    assert [f1.verdict, f2.verdict, f3.verdict] == [REPRODUCED] * 3
    assert f3.value == pytest.approx(0.0, abs=1e-9)
    f1, f2, f3 = claim_f(_c2_inputs(lambda phi, sigma: 4.0), CFG)
    assert [f1.verdict, f2.verdict, f3.verdict] == [NOT_REPRODUCED, NOT_REPRODUCED, REPRODUCED]
    f1, f2, f3 = claim_f(_c2_inputs(planted, c2_err=2.0), CFG)
    assert [f1.verdict, f2.verdict, f3.verdict] == [NOT_RESOLVED] * 3


def test_claim_f_model_spread_is_a_systematic_error():
    """The well-only model's c2 differs from the LJ + Gaussian one by 1.5: the error of c2 becomes
    hypot(0.02, 1.5), and the planted difference is no longer resolved."""
    assert st.with_systematic(4.0, 0.3, [4.4, 3.0, math.nan]) == (
        pytest.approx(1.0),
        pytest.approx(math.hypot(0.3, 1.0)),
    )

    def planted(phi, sigma):
        return 4.0 if phi == 0.76 else 3.0

    f1, _, _ = claim_f(_c2_inputs(planted, c2_well=lambda phi, sigma: planted(phi, sigma) + 1.5), CFG)
    assert f1.verdict == NOT_RESOLVED and "model spread 1.5" in f1.note
    # a LJ + Gaussian fit at a bound is left out, whatever model the stage chose
    inp = _c2_inputs(planted)
    for sigma in (0.5, 2, 5):
        ds, p = inp.potentials[state_key(0.8, sigma)]
        inp.potentials[state_key(0.8, sigma)] = (
            ds.assign_attrs(full_fit_status="at_bound", full_fit_status_reason="h0 at a bound"),
            p,
        )
    _, f2, _ = claim_f(inp, CFG)
    assert (f2.verdict, f2.cause) == (NOT_RESOLVED, FIT_NOT_OK) and "h0 at a bound" in f2.note


# --------------------------------------------------------------------------- (g) clustering temperature

TEMPS = [0.25, 0.4, 0.6, 1.0]


def _state_dataset(phi, t_cl, seed=1, densities=(0.1, 0.2, 0.4)):
    """state.nc-like data whose S(q) pre-peak falls linearly through the threshold 1.4 at t_cl
    (one value per density): peak = 1.4 + 2 (t_cl - T)."""
    grid = ("density", "temperature")
    t = np.asarray(TEMPS)
    peak = np.array([1.4 + 2.0 * (tc - t) for tc in np.broadcast_to(t_cl, len(densities))])
    labels = (peak > 1.4).astype(np.int8)
    ds = xr.Dataset(
        {
            "label": (
                grid,
                labels,
                {
                    "units": "1",
                    "flag_values": [0, 1, 2],
                    "flag_meanings": "non_clustered clustered percolated",
                },
            ),
            "label_slow_anneal": (grid, np.full(labels.shape, -1, np.int8), {"units": "1"}),
            "s_q_peak": (grid, peak, {"units": "1"}),
            "s_q_peak_err": (grid, np.full(labels.shape, 0.05), {"units": "1"}),
        },
        coords={"density": list(densities), "temperature": TEMPS},
    )
    ds.attrs.update(phi=phi, sigma=2.0, seed=seed, classifier_s_q_threshold=1.4, anneal_check="-")
    return ds


def _md_inputs(t_dst, t_cst, scatter=0.01, seeds=3):
    rng = np.random.default_rng(9)
    return Inputs(
        md_states={
            state_key(phi, 2.0): [
                (_state_dataset(phi, t + scatter * rng.standard_normal(), seed=k), "s.nc")
                for k in range(seeds)
            ]
            for phi, t in ((0.8, t_dst), (0.76, t_cst))
        }
    )


def test_clustering_temperature_interpolates_the_pre_peak_crossing():
    assert st.clustering_temperature(TEMPS, [3.0, 2.0, 1.0, 0.5], 1.4) == pytest.approx(0.4 + 0.2 * 0.6 / 1.0)
    assert math.isnan(st.clustering_temperature(TEMPS, [3.0, 2.0, 1.8, 1.5], 1.4))  # clustered everywhere
    assert st.replica_mean([0.5, 0.7, math.nan])[:2] == (pytest.approx(0.6), pytest.approx(0.1))
    assert math.isnan(st.replica_mean([0.5])[1])


def test_claim_g_planted_null_drowned_and_one_seed():
    """Planted: T_cl 0.7 at 0.8 and 0.5 at 0.76 (3 seeds, scatter 0.01): |Delta T_cl| = 0.2 > 0.05.
    Null: the same T_cl. Drowned: seed scatter 0.3. One seed: no error between replicas."""
    (g1,) = claim_g(_md_inputs(0.7, 0.5), CFG)
    assert g1.verdict == REPRODUCED and g1.value == pytest.approx(0.2, abs=0.03)
    (g1,) = claim_g(_md_inputs(0.6, 0.6), CFG)
    assert g1.verdict == NOT_REPRODUCED
    (g1,) = claim_g(_md_inputs(0.7, 0.5, scatter=0.3), CFG)
    assert (g1.verdict, g1.cause) == (NOT_RESOLVED, ERROR_TOO_LARGE)
    (g1,) = claim_g(_md_inputs(0.7, 0.5, seeds=1), CFG)
    assert (g1.verdict, g1.cause) == (NOT_RESOLVED, ERROR_TOO_LARGE) and "one seed" in g1.note
    assert "labels differ at" in g1.note


#: a wider grid than TEMPS, so that a seed scatter of 0.5 around T_cl = 1.1 mostly stays inside it
REPLICA_TEMPS = (0.05, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0)


def _replica_state(phi, t_cl, seed, densities=(0.1, 0.2, 0.4)):
    """state.nc of one seed replica of the (phi, 2) potential as md-state writes it (build_state over
    run records, md.state.DEFAULTS): per density the S(q) pre-peak falls linearly through the
    threshold 1.4 at t_cl[density], peak = 1.4 + 2 (t_cl - T)."""
    from forcespace.md.dataset import SCALARS, build_state
    from forcespace.md.state import DEFAULTS

    q = 0.125 + 0.25 * np.arange(12)
    runs = []
    for rho, tc in zip(densities, t_cl, strict=True):
        for t in REPLICA_TEMPS:
            peak = 1.4 + 2.0 * (tc - t)
            s_q = np.ones(len(q))
            s_q[1] = peak
            run = {name: 1.0 for name in SCALARS} | {f"{n}_err": 0.01 for n in SCALARS if n != "cutoff"}
            run |= {
                "s_q_peak": peak, "s_q_peak_err": 0.05, "s_q_peak_q": q[1],
                "mass_peak_size": 4.0 if peak > 1.4 else 1.0, "label": int(peak > 1.4),
                "cutoff_rule": "fixed", "n": round(rho * 900), "n_frames": 5, "q": q, "s_q": s_q,
                "s_q_err": np.full(len(q), 0.05), "p_w": np.ones(1), "p_w_err": np.zeros(1),
                "size_bin": np.ones(1), "density": rho, "temperature": t,
                "attrs": {"phi": phi, "sigma": 2.0, "eps_well": 1.0, "s": 1.0, "h0": 2.0, "A": 0.1,
                          "r_well": 1.12, "anneal_rate": 0.01, "seed": seed,
                          "potential_fit_status": "ok", "potential_fit_model": "lj_gauss"},
            }  # fmt: skip
            runs.append(run)
    return build_state(runs, dict(DEFAULTS), {"runs": []}, "synthetic md-state")


def _replicas(t_dst, t_cst, scatter, seeds=(1, 3, 5), rng_seed=5):
    """{phi: [state.nc dataset per seed]} of the 0.8 and 0.76 potentials: T_cl = the planted value
    + scatter x N(0, 1), independently per seed and density (the spread between replicas)."""
    rng = np.random.default_rng(rng_seed)
    return {
        phi: [_replica_state(phi, t + scatter * rng.standard_normal(3), seed) for seed in seeds]
        for phi, t in ((0.8, t_dst), (0.76, t_cst))
    }


def _replica_files(root, *args, **kw):
    """The replicas of `_replicas` at the workflow's paths, md/{key}/seed{seed}/state.nc."""
    return [
        write_dataset(ds, root / "md" / f"phi{phi:g}_sigma2" / f"seed{int(ds.attrs['seed'])}" / "state.nc")
        for phi, reps in _replicas(*args, **kw).items()
        for ds in reps
    ]


def _g1_of_files(paths, out):
    argv = ["claims", "--md-states", *map(str, paths), "--out", str(out / "claims.nc"),
            "--markdown", str(out / "claims.md")]  # fmt: skip
    assert main(argv) == 0
    with xr.open_dataset(out / "claims.nc") as ds:
        k = [str(p) for p in ds["part"].values].index("g1")
        return {name: ds[name].values[k].item() for name in ("value", "error", "verdict", "cause", "note")}


def test_claim_g_on_state_nc_seed_replicas(tmp_path):
    """Claim (g) through the stage, on state.nc replicas written as md-state writes them (one file
    per seed, told apart by the attribute seed), three seeds per potential:
    planted: T_cl 0.7 at 0.8 and 0.5 at 0.76, seed scatter 0.02: g1 = 0.2 > 0.05, reproduced;
    null: T_cl 0.6 at both, scatter 0.02: |g1| + 2 e < 0.05, not reproduced;
    drowned: the planted shift (T_cl 1.2 and 1.0) with seed scatter 0.5: not resolved (error too large);
    one seed per potential: not resolved, the note names the config key."""
    g1 = _g1_of_files(_replica_files(tmp_path / "planted", 0.7, 0.5, 0.02), tmp_path / "o1")
    assert g1["verdict"] == REPRODUCED and g1["value"] == pytest.approx(0.2, abs=0.03), g1
    assert 0 < g1["error"] < 0.03 and "(3 seeds)" in g1["note"]
    g1 = _g1_of_files(_replica_files(tmp_path / "null", 0.6, 0.6, 0.02), tmp_path / "o2")
    assert g1["verdict"] == NOT_REPRODUCED and abs(g1["value"]) + 2 * g1["error"] < 0.05, g1
    g1 = _g1_of_files(_replica_files(tmp_path / "drowned", 1.2, 1.0, 0.5), tmp_path / "o3")
    assert (g1["verdict"], g1["cause"]) == (NOT_RESOLVED, ERROR_TOO_LARGE) and g1["error"] > 0.1, g1
    g1 = _g1_of_files(_replica_files(tmp_path / "one", 0.7, 0.5, 0.02, seeds=(1,)), tmp_path / "o4")
    assert (g1["verdict"], g1["cause"]) == (NOT_RESOLVED, ERROR_TOO_LARGE)
    assert "md.seeds needs two or more" in g1["note"] and "phi=0.8" in g1["note"]
    # a replica given twice (same state point, same seed) is an error naming the file
    twice = _replica_files(tmp_path / "twice", 0.7, 0.5, 0.02, seeds=(1,))
    with pytest.raises(ContractError, match="seed 1 given twice"):
        read_inputs(md_states=[*twice, twice[0]])


def test_claim_g_over_replica_draws():
    """Over 20 draws of the seed scatter (three seeds, three densities): the planted shift 0.2 is
    reproduced and the null not reproduced every time; drowned in a seed scatter of 0.5 (expected
    error 0.14) it is never not reproduced (noise does not turn a shift into its absence) and mostly
    not resolved: 166 of 200 draws, the rest reproduced, as a shift of 1.4 expected errors must
    sometimes be. Pure noise of that scatter (no shift) passes as a shift in 18 of 200 draws, above
    the 4.6 % of a normal error at k = 2: the error between 3 seeds has few degrees of freedom
    (docs/claims.md (g))."""

    def verdict(*args, rng_seed):
        reps = _replicas(*args, rng_seed=rng_seed)
        states = {state_key(phi, 2.0): [(ds, "s.nc") for ds in r] for phi, r in reps.items()}
        return claim_g(Inputs(md_states=states), CFG)[0].verdict

    draws = range(20)
    assert [verdict(0.7, 0.5, 0.02, rng_seed=k) for k in draws] == [REPRODUCED] * 20
    assert [verdict(0.6, 0.6, 0.02, rng_seed=k) for k in draws] == [NOT_REPRODUCED] * 20
    drowned = [verdict(1.2, 1.0, 0.5, rng_seed=k) for k in draws]
    assert NOT_REPRODUCED not in drowned and drowned.count(NOT_RESOLVED) >= 13, drowned


# --------------------------------------------------------------------------- (a)


def _meanfield(levels, beta, beta_err, model=0.786, onset=0.784, onset_err=0.002, status="ok"):
    """meanfield.nc's claim (a) variables; `model` is the fit's phi(beta = 1) read as the data are
    (a2's other side; tests/test_claims_rheology_v3.py plants whole flow curves)."""
    dl = ("phi_level",)
    return xr.Dataset(
        {
            "beta": (dl, np.asarray(beta, float)),
            "beta_err": (dl, np.asarray(beta_err, float)),
            "phi_C": ((), 0.77),
            "phi_C_err": ((), 0.002),
            "phi_dst_onset": ((), onset),
            "phi_dst_onset_err": ((), onset_err),
            "phi_dst_onset_model": ((), model),
            "phi_dst_onset_model_err": ((), 0.002),
        },
        coords={"phi_level": np.asarray(levels, float)},
        attrs={"fit_status": status, "phi_C_interior": 1},
    )


def test_claim_a_planted_null_and_drowned():
    """Planted: beta rises 0.3 -> 1.3 over 0.76-0.80 (slope 25 > 1), beta = 1 at 0.784 (paper
    0.785), the fit's own reading 0.786. Null: flat beta (slope 0 +- 1.2), onset 0.80 and the
    fit's 0.768 (a2, a3 off by more than 0.01). Drowned: the planted values with errors 0.5 (beta)
    and 0.01 (phi)."""
    levels = [0.76, 0.77, 0.78, 0.8]
    mf = _meanfield(levels, [0.3, 0.5, 0.8, 1.3], [0.05] * 4)
    a1, a2, a3 = claim_a(Inputs(meanfield=mf), CFG)
    assert [a1.verdict, a2.verdict, a3.verdict] == [REPRODUCED] * 3
    assert a3.value == pytest.approx(0.784 - 0.785)
    assert a1.value == pytest.approx(st.weighted_line(levels, [0.3, 0.5, 0.8, 1.3], [0.05] * 4)["slope"])
    mf = _meanfield(levels, [0.7, 0.7, 0.7, 0.7], [0.005] * 4, model=0.768, onset=0.80)
    a1, a2, a3 = claim_a(Inputs(meanfield=mf), CFG)
    assert [a1.verdict, a2.verdict, a3.verdict] == [NOT_REPRODUCED] * 3
    mf = _meanfield(levels, [0.3, 0.5, 0.8, 1.3], [0.5] * 4, onset_err=0.01)
    a1, a2, a3 = claim_a(Inputs(meanfield=mf), CFG)
    assert [a1.verdict, a2.verdict, a3.verdict] == [NOT_RESOLVED] * 3
    # a3 rests on beta alone: decided when the mean-field fit failed; a2 is not
    mf = _meanfield(levels, [0.3, 0.5, 0.8, 1.3], [0.05] * 4, status="failed")
    mf = mf.assign_attrs(fit_status_reason="3 flowing state points for 5 parameters")
    _, a2, a3 = claim_a(Inputs(meanfield=mf), CFG)
    assert a2.cause == FIT_NOT_OK and "3 flowing state points" in a2.note and a3.verdict == REPRODUCED
    mf["beta_status"] = ("phi_level", np.array(["ok", "failed", "failed", "failed"], dtype=object))
    mf["beta_status_reason"] = ("phi_level", np.array(["", "1 flowing point(s)", "x", "x"], dtype=object))
    a1, _, _ = claim_a(Inputs(meanfield=mf), CFG)
    assert (a1.verdict, a1.cause) == (NOT_RESOLVED, FIT_NOT_OK) and "1 flowing point(s)" in a1.note


# --------------------------------------------------------------------------- files and the stage


def _write_pdf(path, states):
    write_dataset(_pdf_dataset(states), path)
    return path


def test_missing_and_malformed_files_are_named(tmp_path):
    missing = tmp_path / "nowhere" / "shear_rate_pdf.nc"
    with pytest.raises(ContractError, match="nowhere/shear_rate_pdf.nc"):
        read_inputs(pdf=missing)
    bad = tmp_path / "shear_rate_pdf.nc"
    write_dataset(_pdf_dataset([(0.77, 2, 0.0, 0.0)]).drop_vars("skewness_err"), bad)
    with pytest.raises(ContractError, match=r"shear_rate_pdf.nc: variable 'skewness_err': is missing"):
        read_inputs(pdf=bad)
    out = tmp_path / "out"
    code = main(
        ["claims", "--pdf", str(bad), "--out", str(out / "claims.nc"), "--markdown", str(out / "c.md")]
    )
    assert code == 2
    assert not (out / "claims.nc").exists() and not (out / "c.md").exists()
    garbage = tmp_path / "meanfield.nc"
    garbage.write_text("not netcdf")
    with pytest.raises(ContractError, match="meanfield.nc: not a readable netCDF file"):
        read_inputs(meanfield=garbage)


def test_settings_defaults_are_the_schema_defaults():
    schema = yaml.safe_load(SCHEMA.read_text())["properties"]["claims"]["properties"]
    defaults = {f.name: f.default for f in dataclasses.fields(Settings)}
    assert set(schema) == set(defaults)
    for name, spec in schema.items():
        assert spec["default"] == defaults[name], name
        assert {"type", "default", "description"} <= set(spec), name
    config = schema_config(Path(__file__).resolve().parents[1] / "config.yaml")["claims"]
    assert config == defaults  # the default run's thresholds are the documented defaults
    with pytest.raises(Exception, match="claims.hump_s_min"):
        Settings(hump_s_min=3.0)


def _write(ds, path):
    """write_dataset with units '1' on every variable the synthetic data left without."""
    for var in ds.variables.values():
        var.attrs.setdefault("units", "1")
    for key, value in global_attrs("synthetic", {}, None, "test").items():
        ds.attrs.setdefault(key, value)
    return write_dataset(ds, path)


def _write_tree(root, jammed_effect=False):
    """A planted results tree: every claim's effect planted at the sizes of the unit tests above,
    plus the state (0.8, 10) whose run jammed; with `jammed_effect` its files carry the opposite of
    every effect (a shoulder at 0.8, no plateau, huge non-Gaussianity at 0.77's stress...)."""
    rng = np.random.default_rng(21)
    sigmas = (0.5, 2, 5, 10)
    grid = [(phi, s) for phi in (0.76, 0.77, 0.8) for s in sigmas]
    jam = (0.8, 10)
    fc = xr.Dataset(
        {
            "phi": ("state", [p for p, _ in grid]),
            "sigma": ("state", [s for _, s in grid]),
            "status": ("state", np.array([1 if g == jam else 0 for g in grid], np.int32)),
            "jammed": ("state", np.array([int(g == jam) for g in grid], np.int8)),
            "run_state": ("state", np.array([int(g == jam) for g in grid], np.int8)),
            "n_samples": ("state", np.full(len(grid), 500)),
            "viscosity": ("state", np.ones(len(grid))),
            "viscosity_err": ("state", np.full(len(grid), 0.1)),
        },
        attrs=global_attrs("test flowcurve", {}, None, "test"),
    )
    files = {"flowcurve": _write(fc, root / "rheology" / "flowcurve.nc")}
    files["meanfield"] = _write(
        _meanfield([0.76, 0.77, 0.8], [0.3, 0.5, 1.3], [0.05] * 3).assign_attrs(
            global_attrs("mf", {}, None, "t")
        ),
        root / "rheology" / "meanfield.nc",
    )
    pdf = _pdf_dataset([(p, s, 1.0 if p == 0.8 else 0.1, 2.0 if p == 0.8 else 0.0) for p, s in grid])
    k = grid.index(jam)
    pdf["status"].values[k] = 1  # jammed
    if jammed_effect:
        pdf["skewness"].values[k] = -5.0
    files["pdf"] = _write(pdf, root / "rheology" / "shear_rate_pdf.nc")
    files["clusters"], files["potentials"] = [], []
    for phi, s in grid:
        rng = np.random.default_rng([21, round(100 * phi), round(10 * s)])  # per state: others unchanged
        real = _real(rng, 2.4)
        opposite = jammed_effect and (phi, s) == jam
        if phi == 0.8 and s >= 2 and not opposite:
            force = [_force_plateau(rng, p_end={2: 1.2, 5: 0.9, 10: 0.7}[s]) for _ in range(12)]
        else:
            force = [_force_null(rng, scale=0.15 if phi == 0.8 or opposite else 0.25) for _ in range(12)]
        ds = _clusters_dataset(phi, s, real, force, 500, 1000)
        files["clusters"].append(_write(ds, root / "clusters" / f"phi{phi:g}_sigma{s:g}.nc"))
        for l_bin in (1.1, 0.5):
            shoulder = 0.3 if (phi == 0.76) != opposite else 0.0
            c2 = 4.0 if phi != 0.8 else (9.0 if opposite else 3.0 * (1 - 0.2 * math.log(s / 0.5)))
            pot = _potential_dataset(phi, s, shoulder, 0.03, c2=c2, rng=rng, l_bin=l_bin)
            sub = "" if l_bin == 1.1 else "lbin0.5"
            files["potentials"].append(_write(pot, root / "potential" / sub / f"phi{phi:g}_sigma{s:g}.nc"))
    files["md"] = []
    rng = np.random.default_rng(22)
    for phi, t in ((0.8, 0.7), (0.76, 0.5)):
        for seed in range(3):
            st_ds = _state_dataset(phi, t + 0.01 * rng.standard_normal(), seed=seed)
            st_ds.attrs.update(global_attrs("state", {}, seed, "t"), seed=seed)
            files["md"].append(_write(st_ds, root / "md" / f"phi{phi:g}_sigma2" / f"state_{seed}.nc"))
    return files


def _run_stage(files, out):
    argv = [
        "claims",
        "--flowcurve", str(files["flowcurve"]), "--meanfield", str(files["meanfield"]),
        "--pdf", str(files["pdf"]),
        "--clusters", *map(str, files["clusters"]), "--potentials", *map(str, files["potentials"]),
        "--md-states", *map(str, files["md"]),
        "--out", str(out / "claims.nc"), "--markdown", str(out / "claims.md"),
        "--html", str(out / "claims.html"),
        "--tier", "planted",
    ]  # fmt: skip
    assert main(argv) == 0
    return xr.open_dataset(out / "claims.nc")


def test_full_stage_on_a_planted_results_tree(tmp_path):
    """Every claim's effect planted in the files the workflow writes: the stage reads them all,
    reproduces every part, writes the l_bin table, and says what it used."""
    files = _write_tree(tmp_path / "results")
    ds = _run_stage(files, tmp_path / "out")
    parts = [str(p) for p in ds["part"].values]
    assert parts == ["a1", "a2", "a3", "b1", "c1", "c2", "d1", "d2", "d3", "e1", "e2", "f1", "f2", "f3", "g1"]
    verdicts = dict(zip(parts, (int(v) for v in ds["verdict"].values), strict=True))
    assert verdicts == dict.fromkeys(parts, REPRODUCED), {
        p: str(n) for p, n in zip(parts, ds["note"].values, strict=True)
    }
    assert ds.attrs["tier"] == "planted" and int(ds.attrs["statistics_version"]) == STATISTICS_VERSION == 3
    assert ds.attrs["statistics_commit"] == "2a512ec"
    assert sorted(set(ds["lbin_l_bin"].values.tolist())) == [0.5, 1.1]
    assert list(ds["lbin_part"].values[:5]) == ["e1", "e2", "f1", "f2", "f3"]
    md = (tmp_path / "out" / "claims.md").read_text()
    assert "l_bin table" in md and "| e1 |" in md and "statistics version 3, frozen at commit 2a512ec" in md
    page = (tmp_path / "out" / "claims.html").read_text()
    assert "l_bin table" in page and "<th>l_bin = 0.5</th>" in page
    notes = dict(zip(parts, (str(n) for n in ds["note"].values), strict=True))
    assert "same at every l_bin" in notes["e1"]


def test_a_jammed_runs_snapshot_stays_out_of_every_claim(tmp_path):
    """The jammed state (0.8, 10) carries the opposite of every planted effect: no statistic
    moves, and the rows that could have used it say it was left out."""
    clean = _run_stage(_write_tree(tmp_path / "a"), tmp_path / "out_a")
    dirty = _run_stage(_write_tree(tmp_path / "b", jammed_effect=True), tmp_path / "out_b")
    assert np.array_equal(clean["verdict"].values, dirty["verdict"].values)
    np.testing.assert_allclose(clean["value"].values, dirty["value"].values, equal_nan=True)
    np.testing.assert_allclose(clean["error"].values, dirty["error"].values, equal_nan=True)
    notes = dict(
        zip((str(p) for p in dirty["part"].values), (str(n) for n in dirty["note"].values), strict=True)
    )
    for part in ("c1", "d1", "d2", "f2"):
        assert "run jammed" in notes[part], part
    assert "sigma=10" in notes["b1"] and "jammed" in notes["b1"]


def test_claims_on_flow_curves_of_a_known_mean_field_model(tmp_path):
    """Synthetic runs whose mean shear rate follows the mean-field model with known parameters,
    through the flowcurve, meanfield and shear-rate-pdf stages: claim (a3) measures the model's
    beta = 1 crossing, and Gaussian (AR(1)) shear rates at both 0.77 and 0.8 give no difference in
    non-Gaussianity (b1 not reproduced)."""
    from forcespace.rheology import meanfield as mf
    from forcespace.rheology.synthetic import synthetic_sim

    true = np.array([0.78, 0.102, 0.173, 0.84, 0.79])
    files = []
    for i, phi in enumerate((0.76, 0.77, 0.78, 0.8)):
        for j, sigma in enumerate((0.5, 1, 2, 5, 10)):
            eta = float(mf.viscosity(phi, sigma, true))
            jam = not math.isfinite(eta)
            ds = synthetic_sim(
                phi, sigma, 1e7 if jam else eta, rho=0.8, rel_noise=0.05, jammed=jam, seed=i * 10 + j
            )
            files.append(str(write_dataset(ds, tmp_path / "sim" / f"phi{phi:g}_sigma{sigma:g}.nc")))
    out = {name: str(tmp_path / f"{name}.nc") for name in ("flowcurve", "meanfield", "pdf")}
    assert main(["flowcurve", *files, "--transient-strain", "1", "--out", out["flowcurve"]]) == 0
    assert main(["meanfield", out["flowcurve"], "--out", out["meanfield"]]) == 0
    assert (
        main(["shear-rate-pdf", *files, "--transient-strain", "1", "--bootstrap", "100", "--out", out["pdf"]])
        == 0
    )
    inp = read_inputs(flowcurve=out["flowcurve"], meanfield=out["meanfield"], pdf=out["pdf"])
    assert inp.summary().startswith("grid phi 0.76, 0.77, 0.78, 0.8 x sigma/sigma0 0.5, 1, 2, 5, 10; strain")
    a1, _, a3 = claim_a(inp, CFG)
    onset = float(inp.meanfield["phi_dst_onset"])
    assert a3.value == pytest.approx(onset - CFG.paper_phi_c)
    assert a1.verdict == REPRODUCED  # the model thickens more steeply at higher phi
    (b1,) = claim_b(inp, CFG)
    assert b1.verdict != REPRODUCED and "jammed" in b1.note


def test_fig7_draws_a_jammed_run_marked(tmp_path):
    """Fig. 7 with a jammed state: drawn (grey, dashed, labelled), the figure is written."""
    from forcespace.clusters.dataset import read_clusters
    from forcespace.clusters.plot import figure_clusters_force
    from forcespace.plotstyle import save

    inp = _cluster_inputs(sigmas=(2,))
    paths = [_write(ds, tmp_path / f"c{k}.nc") for k, (ds, _) in enumerate(inp.clusters.values())]
    fig = figure_clusters_force([read_clusters(p) for p in paths], [0.76, 0.8], jammed={(0.8, 2.0)})
    assert any(line.get_linestyle() == "--" for ax in fig.axes for line in ax.lines)  # the jammed run
    out = save(fig, [tmp_path / "fig07.png"])
    assert out[0].stat().st_size > 1000
