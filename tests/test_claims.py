"""Claims stage: every statistic on synthetic data with a known answer, the three verdicts, a grid
that lacks a state point, bad files named, and the stage's outputs."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from forcespace.claims import statistics as st
from forcespace.claims import verdict as vd
from forcespace.claims.claim_clusters import claim_c, claim_d
from forcespace.claims.claim_md import claim_g
from forcespace.claims.claim_potential import claim_e, claim_f
from forcespace.claims.claim_rheology import claim_a, claim_b
from forcespace.claims.inputs import Inputs, read_inputs, state_key
from forcespace.claims.settings import Settings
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
from forcespace.clusters.mst import mean_curves
from forcespace.configdoc import SCHEMA
from forcespace.errors import ContractError
from forcespace.io import global_attrs, write_dataset
from forcespace.potential.fourier import hankel0, lowq_fit
from forcespace.potential.model import MODEL
from forcespace.rheology.pdf import shear_rate_distribution

CFG = Settings()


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
    assert decide(">", CFG.non_gaussian_min, d - 2 * e, d + 2 * e) == REPRODUCED
    g = out["gauss"]
    assert decide("<", CFG.gaussian_max, g[0] - 2 * g[1], g[0] + 2 * g[1]) == REPRODUCED


def _pdf_dataset(states):
    """shear_rate_pdf.nc-like data: states = [(phi, sigma, S, K)] with bootstrap-size errors."""
    phi, sigma, s, k = (np.array(v, dtype=float) for v in zip(*states, strict=True))
    n = len(phi)
    state = ("state",)
    return xr.Dataset(
        {
            "phi": (state, phi, {"units": "1"}),
            "sigma": (state, sigma, {"units": "sigma0"}),
            "status": (state, np.zeros(n, np.int32), {"units": "1"}),
            "skewness": (state, s, {"units": "1"}),
            "skewness_err": (state, np.full(n, 0.05), {"units": "1"}),
            "excess_kurtosis": (state, k, {"units": "1"}),
            "excess_kurtosis_err": (state, np.full(n, 0.1), {"units": "1"}),
        },
        attrs=global_attrs("test pdf", {}, None, "test"),
    )


def test_claim_b_reproduced_on_gaussian_and_exponential_moments():
    pdf = _pdf_dataset(
        [
            (0.77, 2, 0.05, -0.1),
            (0.77, 5, 0.0, 0.1),
            (0.8, 2, 2.0, 6.0),
            (0.8, 5, 1.5, 4.0),
            (0.8, 0.5, 0.0, 0.0),
        ]
    )
    rows = claim_b(Inputs(pdf=pdf), CFG)
    assert [r.verdict for r in rows] == [REPRODUCED, REPRODUCED]
    # the mean of d over sigma >= 2 at 0.8: sqrt(13) and sqrt(1.5^2 + 4) (sigma = 0.5 is outside)
    assert rows[1].value == pytest.approx((math.sqrt(13) + math.sqrt(2.25 + 4)) / 2)


def test_grid_without_a_needed_phi_gives_a_named_not_resolved_row():
    pdf = _pdf_dataset([(0.76, 2, 0.0, 0.0), (0.8, 2, 2.0, 6.0)])
    b1, b2 = claim_b(Inputs(pdf=pdf), CFG)
    assert (b1.verdict, b1.cause) == (NOT_RESOLVED, INPUT_MISSING)
    assert "phi = 0.77 is not on the grid" in b1.note and "0.76, 0.8" in b1.note
    assert b2.verdict == REPRODUCED
    # phi_dst simulated, but no stress in the DST range
    pdf = _pdf_dataset([(0.77, 0.5, 0.0, 0.0), (0.8, 0.5, 2.0, 6.0)])
    _, b2 = claim_b(Inputs(pdf=pdf), CFG)
    assert b2.cause == INPUT_MISSING and "no stress >= 2 at phi = 0.8" in b2.note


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


# --------------------------------------------------------------------------- (c), (d) cluster curves


def _clusters_dataset(phi, sigma, real_lengths, force_lengths, n_real, n_force, s_force=None):
    """clusters.nc-like data from per-snapshot MST lengths, through the clusters stage's averaging."""
    s_real = np.linspace(0, 4, 401)
    s_force = np.linspace(0, 3, 601) if s_force is None else s_force
    cr = mean_curves(real_lengths, [n_real] * len(real_lengths), s_real, 0.03)
    cf = mean_curves(force_lengths, [n_force] * len(force_lengths), s_force, 0.05)
    data = {}
    for tag, c, dim in (("real", cr, "s_real"), ("force", cf, "s_force")):
        data[f"n_clusters_{tag}"] = (dim, c["n_clusters"], {"units": "1"})
        data[f"n_clusters_{tag}_err"] = (dim, c["n_clusters_err"], {"units": "1"})
        data[f"dn_clusters_{tag}_ds"] = (dim, c["dn_ds"], {"units": "1"})
        data[f"dn_clusters_{tag}_ds_err"] = (dim, c["dn_ds_err"], {"units": "1"})
    ds = xr.Dataset(data, coords={"s_real": ("s_real", s_real), "s_force": ("s_force", s_force)})
    ds.attrs.update(phi=phi, sigma=sigma, N=n_real, n_snapshots=len(real_lengths))
    return ds


def _force_lengths(rng, n, plateau):
    """MST lengths of n points: a fast decay below 0.3, then (with a plateau) no merges on
    [0.3, 1.0], then merges spread to 2.0; without one, exponential lengths (constant log rate)."""
    if plateau:
        fast = rng.uniform(0, 0.3, int(0.8 * n))
        slow = rng.uniform(1.0, 2.0, n - 1 - fast.size)
        return np.sort(np.concatenate([fast, slow]))
    return np.sort(np.minimum(rng.exponential(0.5, n - 1), 2.9))


def test_plateau_length_of_planted_and_absent_plateaus():
    rng = np.random.default_rng(5)
    s = np.linspace(0, 3, 601)
    for plateau in (True, False):
        lengths = [_force_lengths(rng, 1000, plateau) for _ in range(8)]
        c = mean_curves(lengths, [1000] * 8, s, 0.05)
        p = st.plateau_length(
            s,
            c["n_clusters"],
            c["dn_ds"],
            c["n_clusters_err"],
            c["dn_ds_err"],
            CFG.plateau_s_min,
            CFG.plateau_s_max,
            CFG.plateau_rate_fraction,
        )
        if plateau:
            # the merge-free gap [0.3, 1.0]; the Gaussian smoothing (width 0.05) of dN_c/ds moves
            # each edge by less than two widths
            assert abs(p["length"] - 0.7) < 4 * 0.05
            assert 0.3 <= p["start"] < 0.3 + 2 * 0.05 and 1.0 - 2 * 0.05 < p["end"] < 1.0 + 2 * 0.05
            assert 0 < p["length_err"] < 0.1
        else:
            assert p["length"] < 2 * 0.05  # noise dips of the rate last at most a smoothing width or so
    # the tail where N_c reaches 1 (rate 0 up to the end of the window) is never a plateau
    tail = np.where(s < 1, 100 * np.exp(-5 * s), 100 * np.exp(-5.0))
    dn = np.gradient(tail, s)
    p = st.plateau_length(s, tail, dn, np.zeros_like(s), np.zeros_like(s), 0.05, 2.5, 0.25)
    assert p["length"] == 0.0


def test_plateau_error_matches_the_scatter_of_independent_replicas():
    """The coherent-shift error of L against the scatter of L over 30 independent replicas (8
    snapshots of 1000 vertices each, a plateau with a few merges in it). The replica standard
    deviation is itself uncertain by 1/sqrt(2 * 29) = 13 %; agreement within 40 % is three times that."""
    rng = np.random.default_rng(21)
    s = np.linspace(0, 3, 601)
    lengths, errors = [], []
    for _ in range(30):
        snaps = [
            np.sort(
                np.concatenate(
                    [rng.uniform(0, 0.3, 700), rng.uniform(0.3, 1.0, 30), rng.uniform(1.0, 2.0, 269)]
                )
            )
            for _ in range(8)
        ]
        c = mean_curves(snaps, [1000] * 8, s, 0.05)
        p = st.plateau_length(
            s, c["n_clusters"], c["dn_ds"], c["n_clusters_err"], c["dn_ds_err"], 0.05, 2.5, 0.25
        )
        lengths.append(p["length"])
        errors.append(p["length_err"])
    assert np.mean(errors) == pytest.approx(np.std(lengths, ddof=1), rel=0.4)


def _cluster_inputs(plateau_at_dst=True, same_real=True, sigmas=(0.5, 2, 5)):
    rng = np.random.default_rng(7)
    clusters = {}
    for phi in (0.76, 0.8):
        for k, sigma in enumerate(sigmas):
            centre = 2.4 if same_real or phi == 0.76 else 2.9
            real = [np.sort(rng.normal(centre, 0.2, 1999)) for _ in range(8)]
            # plateau only at 0.8 and sigma >= 2, its gap widening with the stress
            planted = plateau_at_dst and phi == 0.8 and sigma >= 2
            force = []
            for _ in range(8):
                if planted:
                    fast = rng.uniform(0, 0.3, 800)
                    slow = rng.uniform(0.7 + 0.3 * k, 2.8, 199)
                    force.append(np.sort(np.concatenate([fast, slow])))
                else:
                    force.append(_force_lengths(rng, 1000, False))
            clusters[state_key(phi, sigma)] = (_clusters_dataset(phi, sigma, real, force, 2000, 1000), "x.nc")
    return Inputs(clusters=clusters)


def test_claims_c_and_d_on_planted_cluster_curves():
    inp = _cluster_inputs()
    (c1,) = claim_c(inp, CFG)
    assert c1.verdict == REPRODUCED and c1.value < CFG.real_space_max_distance
    d1, d2, d3 = claim_d(inp, CFG)
    assert d1.verdict == REPRODUCED and "decided by sigma=5" in d1.note
    assert d2.verdict == REPRODUCED  # gap from 0.3 to 1.0 (sigma 2) and 1.3 (sigma 5)
    assert d3.verdict == REPRODUCED
    # real-space curves shifted by half a particle diameter: distinguishable, c not reproduced
    (c1,) = claim_c(_cluster_inputs(same_real=False), CFG)
    assert c1.verdict == NOT_REPRODUCED
    # no plateau anywhere: d1 not reproduced
    d1, _, _ = claim_d(_cluster_inputs(plateau_at_dst=False), CFG)
    assert d1.verdict == NOT_REPRODUCED
    # one stress only: the growth with stress needs two
    _, d2, _ = claim_d(_cluster_inputs(sigmas=(5,)), CFG)
    assert d2.cause == INPUT_MISSING and "needs >= 2 stresses" in d2.note


def test_jammed_runs_and_few_snapshots_are_left_out_and_named():
    inp = _cluster_inputs()
    keys = sorted(inp.clusters)
    phi = np.array([k[0] for k in keys])
    run_state = np.array([1 if k == state_key(0.8, 5) else 0 for k in keys])  # (0.8, 5) jammed
    inp.flowcurve = xr.Dataset(
        {"phi": ("state", phi), "sigma": ("state", [k[1] for k in keys]), "run_state": ("state", run_state)}
    )
    d1, _, _ = claim_d(inp, CFG)
    assert (
        d1.verdict == REPRODUCED
        and "decided by sigma=2" in d1.note
        and "sigma=5 excluded (run jammed)" in d1.note
    )
    (c1,) = claim_c(inp, CFG)
    assert "sigma=5 (run jammed)" in c1.note
    # every snapshot count below min_snapshots: the errors are not trusted, error too large
    few = Settings(min_snapshots=9)
    d1, _, d3 = claim_d(inp, few)
    assert (d3.verdict, d3.cause) == (NOT_RESOLVED, ERROR_TOO_LARGE) and "8 snapshot(s) < 9" in d3.note


# --------------------------------------------------------------------------- (e) shoulder


def _potential_dataset(phi, sigma, amplitude, rng, c2=(1.0, 0.1), status="ok"):
    h = np.arange(0.025, 5.0, 0.05)
    V = MODEL.V(h, 1.0, 1.1, amplitude, 2.0, 0.15)
    V_err = np.full(h.size, 0.03)
    V = V + V_err * rng.standard_normal(h.size)
    params = np.array([1.0, 1.1, amplitude, 2.0, 0.15])
    ds = xr.Dataset(
        {
            "V": ("h", V, {"units": "1"}),
            "V_err": ("h", V_err, {"units": "1"}),
            "fit_parameters": ("parameter", params, {"units": "mixed"}),
            "fit_parameters_err": ("parameter", np.full(5, 0.05), {"units": "mixed"}),
            "lowq_coefficients": ("power", np.array([-5.0, c2[0], 0.2]), {"units": "1"}),
            "lowq_coefficients_err": ("power", np.array([0.1, c2[1], 0.05]), {"units": "1"}),
        },
        coords={"h": h, "parameter": ["eps", "s", "A", "h0", "w"], "power": [0, 2, 4]},
    )
    ds.attrs.update(phi=phi, sigma=sigma, fit_h_min=1.0, fit_h_max=4.0, fit_status=status)
    return ds


def test_shoulder_excess_of_planted_and_absent_shoulders():
    rng = np.random.default_rng(9)
    window = (CFG.shoulder_h_min, CFG.shoulder_h_max)
    for amplitude in (0.0, 0.5):
        ds = _potential_dataset(0.76, 2, amplitude, rng)
        h = ds["h"].values
        res = st.shoulder_excess(h, ds["V"].values, ds["V_err"].values, 1.0, 4.0, window, 300, 2)
        inside = (h >= window[0]) & (h <= window[1])
        expect = amplitude * np.mean(np.exp(-((h[inside] - 2.0) ** 2) / (2 * 0.15**2)))
        assert abs(res["excess"] - expect) < 4 * res["excess_err"]
        # the bootstrap error is at least the noise of the window mean, and not much above it (the
        # well's own fit uncertainty adds to it)
        floor = 0.03 / math.sqrt(inside.sum())
        assert floor * 0.8 < res["excess_err"] < floor * 3
        assert res["eps"] == pytest.approx(1.0, abs=0.1) and res["s"] == pytest.approx(1.1, abs=0.02)


def test_shoulder_bootstrap_error_matches_the_scatter_of_independent_replicas():
    """The parametric-bootstrap error of the excess against its scatter over 40 independent noise
    replicas of one V*; the replica standard deviation is uncertain by 1/sqrt(2 * 39) = 11 %, so
    agreement within 35 % is three times that."""
    rng = np.random.default_rng(22)
    h = np.arange(0.025, 5.0, 0.05)
    values, errors = [], []
    for k in range(40):
        V = MODEL.V(h, 1.0, 1.1, 0.3, 2.0, 0.15) + 0.03 * rng.standard_normal(h.size)
        res = st.shoulder_excess(h, V, np.full(h.size, 0.03), 1.0, 4.0, (1.7, 2.3), n_boot=40, seed=k)
        values.append(res["excess"])
        errors.append(res["excess_err"])
    assert np.mean(errors) == pytest.approx(np.std(values, ddof=1), rel=0.35)


def test_claim_e_shoulder_at_cst_suppressed_at_dst():
    rng = np.random.default_rng(10)
    pots = {}
    for phi, amplitude in ((0.76, 0.5), (0.8, 0.0)):
        for sigma in (2, 5):
            pots[state_key(phi, sigma)] = (_potential_dataset(phi, sigma, amplitude, rng), "p.nc")
    e1, e2 = claim_e(Inputs(potentials=pots), CFG)
    assert e1.verdict == REPRODUCED and e2.verdict == REPRODUCED
    assert "fit A 0.5" in e1.note  # the Gaussian amplitude beside the model-free excess
    # swapped: the shoulder at the DST side, none at the CST side
    swapped = {k: (ds.assign_attrs(phi=1.56 - ds.attrs["phi"]), p) for k, (ds, p) in pots.items()}
    swapped = {state_key(ds.attrs["phi"], ds.attrs["sigma"]): (ds, p) for ds, p in swapped.values()}
    e1, e2 = claim_e(Inputs(potentials=swapped), CFG)
    assert e1.verdict == NOT_REPRODUCED and e2.verdict == NOT_REPRODUCED


# --------------------------------------------------------------------------- (f) c2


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


def test_claim_f_on_known_coefficients():
    """c2 = c2(sigma) of Gaussian potentials whose width shrinks with the stress at 0.8 and is fixed
    at 0.76: the slopes are known."""
    rng = np.random.default_rng(12)
    q = np.linspace(0, 0.5, 51)
    pots = {}
    for phi in (0.76, 0.8):
        for sigma in (0.5, 2, 5, 10):
            w = 0.8 if phi == 0.76 else 0.75 - 0.1 * math.log(sigma / 0.5)
            V_q = hankel0(lambda h, w=w: -np.exp(-(h**2) / (2 * w * w)), q, 12 * w)
            c2 = float(lowq_fit(q, V_q, 0.5)[1])  # = +pi w^4: falls as w shrinks
            ds = _potential_dataset(phi, sigma, 0.0, rng, c2=(c2, 0.002))
            pots[state_key(phi, sigma)] = (ds, "p.nc")
    f1, f2, f3 = claim_f(Inputs(potentials=pots), CFG)
    assert f1.verdict == REPRODUCED  # narrower wells at 0.8 at every stress: smaller c2
    assert f2.verdict == REPRODUCED and f2.value < 0
    assert f3.verdict == REPRODUCED and abs(f3.value) < 1e-3
    # a potential whose fit is not ok is left out, and says so
    bad = dict(pots)
    for sigma in (0.5, 2, 5):
        ds, p = bad[state_key(0.8, sigma)]
        bad[state_key(0.8, sigma)] = (
            ds.assign_attrs(fit_status="at_bound", fit_status_reason="h0 at a bound"),
            p,
        )
    _, f2, _ = claim_f(Inputs(potentials=bad), CFG)
    assert (f2.verdict, f2.cause) == (NOT_RESOLVED, FIT_NOT_OK) and "h0 at a bound" in f2.note


# --------------------------------------------------------------------------- (g) MD labels


def _state_dataset(phi, labels, slow=None, peak=None, peak_err=0.05):
    labels = np.asarray(labels, np.int8)
    grid = ("density", "temperature")
    slow = np.full(labels.shape, -1, np.int8) if slow is None else np.asarray(slow, np.int8)
    peak = np.where(labels > 0, 3.0, 1.0) if peak is None else np.asarray(peak, float)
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
            "label_slow_anneal": (grid, slow, {"units": "1"}),
            "s_q_peak": (grid, peak, {"units": "1"}),
            "s_q_peak_err": (grid, np.full(labels.shape, peak_err), {"units": "1"}),
        },
        coords={"density": [0.1, 0.2, 0.4], "temperature": [0.25, 0.5, 1.0]},
    )
    ds.attrs.update(phi=phi, sigma=2.0, classifier_s_q_threshold=1.4, anneal_check="1 of 1 unchanged")
    return ds


def test_label_changes_between_grids_differing_in_known_points():
    a = np.array([[1, 1, 0], [1, 1, 0], [2, 1, 0]])
    b = np.array([[1, 0, 0], [1, 1, 0], [1, 0, 0]])  # differs at (0, 1), (2, 0), (2, 1)
    none = np.zeros_like(a, bool)
    res = st.label_changes(a, b, none, none)
    assert res["n_changed"] == res["lower"] == res["upper"] == 3
    assert sorted(zip(*np.nonzero(res["changed"]), strict=True)) == [(0, 1), (2, 0), (2, 1)]
    fragile = none.copy()
    fragile[0, 1] = fragile[1, 2] = True  # one differing and one equal point are unsettled
    res = st.label_changes(a, b, fragile, none)
    assert (res["lower"], res["upper"]) == (2, 4)
    # an unsettled label: the slower anneal changed it, or S(q) within 2 errors of the threshold
    f = st.fragile_labels(
        a, np.where(a == 2, 1, -1), np.full(a.shape, 1.45), np.full(a.shape, 0.01), 1.4, 2.0
    )
    assert f.sum() == 1 and f[2, 0]
    f = st.fragile_labels(a, np.full(a.shape, -1), np.full(a.shape, 1.45), np.full(a.shape, 0.05), 1.4, 2.0)
    assert f.all()


def test_claim_g_verdicts():
    a = [[1, 1, 0], [1, 1, 0], [2, 1, 0]]
    states = {
        state_key(0.8, 2): (_state_dataset(0.8, a), "a.nc"),
        state_key(0.76, 2): (_state_dataset(0.76, [[1, 0, 0], [1, 1, 0], [1, 0, 0]]), "b.nc"),
    }
    (g1,) = claim_g(Inputs(md_states=states), CFG)
    assert (
        g1.verdict == REPRODUCED and g1.value == 3 and "(rho=0.4, T=0.25): percolated -> clustered" in g1.note
    )
    states[state_key(0.76, 2)] = (_state_dataset(0.76, a), "b.nc")
    (g1,) = claim_g(Inputs(md_states=states), CFG)
    assert g1.verdict == NOT_REPRODUCED and g1.value == 0
    # equal labels, but every S(q) peak at the classifier threshold: cannot tell
    states[state_key(0.76, 2)] = (_state_dataset(0.76, a, peak=np.full((3, 3), 1.42)), "b.nc")
    (g1,) = claim_g(Inputs(md_states=states), CFG)
    assert (g1.verdict, g1.cause) == (NOT_RESOLVED, ERROR_TOO_LARGE)
    # a potential whose fit sits at a bound: its diagram does not test the claim
    states[state_key(0.76, 2)] = (_state_dataset(0.76, a).assign_attrs(potential_fit_status="at_bound"), "b")
    (g1,) = claim_g(Inputs(md_states=states), CFG)
    assert (g1.verdict, g1.cause) == (NOT_RESOLVED, FIT_NOT_OK) and "potential fit at_bound" in g1.note
    del states[state_key(0.76, 2)]
    (g1,) = claim_g(Inputs(md_states=states), CFG)
    assert g1.cause == INPUT_MISSING and "phi = 0.76" in g1.note


# --------------------------------------------------------------------------- (a)


def _meanfield(levels, beta, beta_err, phi_c=0.786, onset=0.784, status="ok"):
    dl = ("phi_level",)
    return xr.Dataset(
        {
            "beta": (dl, np.asarray(beta, float)),
            "beta_err": (dl, np.asarray(beta_err, float)),
            "phi_C": ((), phi_c),
            "phi_C_err": ((), 0.002),
            "phi_dst_onset": ((), onset),
            "phi_dst_onset_err": ((), 0.002),
        },
        coords={"phi_level": np.asarray(levels, float)},
        attrs={"fit_status": status, "phi_C_interior": 1},
    )


def test_claim_a_verdicts():
    mf = _meanfield([0.76, 0.77, 0.78, 0.8], [0.3, 0.5, 0.8, 1.3], [0.05] * 4)
    a1, a2, a3 = claim_a(Inputs(meanfield=mf), CFG)
    assert [a1.verdict, a2.verdict, a3.verdict] == [REPRODUCED] * 3
    assert a1.value == pytest.approx(
        st.weighted_line([0.76, 0.77, 0.78, 0.8], [0.3, 0.5, 0.8, 1.3], [0.05] * 4)["slope"]
    )
    mf = _meanfield([0.76, 0.8], [0.9, 0.4], [0.05] * 2, phi_c=0.81)
    a1, _, a3 = claim_a(Inputs(meanfield=mf), CFG)
    assert a1.verdict == NOT_REPRODUCED and a3.verdict == NOT_REPRODUCED
    mf = _meanfield([0.76, 0.8], [0.3, 1.3], [0.05] * 2)
    mf = mf.assign_attrs(fit_status="failed", fit_status_reason="3 flowing state points for 5 parameters")
    _, a2, a3 = claim_a(Inputs(meanfield=mf), CFG)
    assert a2.cause == FIT_NOT_OK and "3 flowing state points" in a3.note
    # a beta whose fit failed is left out and named; with one beta left the trend is not resolved
    mf["beta_status"] = ("phi_level", np.array(["ok", "failed"], dtype=object))
    mf["beta_status_reason"] = ("phi_level", np.array(["", "1 flowing point(s)"], dtype=object))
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
    # the stage fails with the file's name and leaves no output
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


def test_stage_writes_netcdf_markdown_and_html(tmp_path):
    pdf = _write_pdf(tmp_path / "pdf.nc", [(0.77, 2, 0.0, 0.1), (0.8, 2, 2.0, 6.0), (0.8, 5, 1.8, 5.0)])
    out = tmp_path / "claims.nc"
    argv = [
        "claims",
        "--pdf",
        str(pdf),
        "--out",
        str(out),
        "--markdown",
        str(tmp_path / "claims.md"),
        "--html",
        str(tmp_path / "claims.html"),
        "--tier",
        "test",
    ]
    assert main(argv) == 0
    ds = xr.open_dataset(out)
    parts = list(ds["part"].values)
    assert parts[:5] == ["a1", "a2", "a3", "b1", "b2"] and "g1" in parts
    b2 = parts.index("b2")
    assert int(ds["verdict"].values[b2]) == REPRODUCED
    assert ds["verdict"].attrs["flag_meanings"] == "reproduced not_reproduced not_resolved"
    assert ds.attrs["tier"] == "test"
    claims = list(ds["claim_id"].values)
    assert int(ds["claim_verdict"].values[claims.index("b")]) == REPRODUCED
    assert int(ds["claim_verdict"].values[claims.index("a")]) == NOT_RESOLVED
    md = (tmp_path / "claims.md").read_text()
    assert "**test** tier" in md and "| b2 |" in md and "meanfield.nc was not given" in md
    assert "The test tier's statistics:" in md and "statistics" in ds.attrs
    assert "<table>" in (tmp_path / "claims.html").read_text()


def test_settings_defaults_are_the_schema_defaults():
    schema = yaml.safe_load(Path(SCHEMA).read_text())["properties"]["claims"]["properties"]
    defaults = {f.name: f.default for f in dataclasses.fields(Settings)}
    assert set(schema) == set(defaults)
    for name, spec in schema.items():
        assert spec["default"] == defaults[name], name
    with pytest.raises(Exception, match="claims.plateau_s_min"):
        Settings(plateau_s_min=3.0)


def test_claims_on_flow_curves_of_a_known_mean_field_model(tmp_path):
    """Synthetic runs whose mean shear rate follows the mean-field model with known parameters,
    through the flowcurve, meanfield and shear-rate-pdf stages: claim (a)'s phi_C is the model's
    within its error, and Gaussian (AR(1)) shear rates make claim (b)'s non-Gaussianity d small."""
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
    phi_c_true = mf.critical_point(true)[0]
    assert abs(a3.value - (phi_c_true - CFG.paper_phi_c)) < 3 * a3.error
    assert a1.verdict == REPRODUCED  # the model thickens more steeply at higher phi
    b1, b2 = claim_b(inp, CFG)
    assert b1.verdict == REPRODUCED  # Gaussian at 0.77
    assert b2.verdict == NOT_REPRODUCED and "sigma=5 (jammed" in b2.note  # Gaussian at 0.8 as well
