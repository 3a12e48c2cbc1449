"""Statistics v3 of claims (c) and (d) and the family-wise correction of parts tested at several
stresses (docs/claims.md "Verdicts", "(c)", "(d)"): each part planted (reproduced), null (not
reproduced) and drowned in noise (not resolved), on clusters.nc files made as the clusters stage
makes them (tests/test_claims.py's builders)."""

import math

import numpy as np
import pytest
from scipy.stats import norm

from forcespace.claims import curves
from forcespace.claims import verdict as vd
from forcespace.claims.claim_clusters import claim_c, claim_d, dilation_distance
from forcespace.claims.inputs import Inputs, state_key
from forcespace.claims.settings import Settings
from forcespace.claims.verdict import NOT_REPRODUCED, NOT_RESOLVED, REPRODUCED, Row
from tests.test_claims import S_REAL, _clusters_dataset, _real

CFG = Settings()
PHIS = (0.76, 0.8)

# --------------------------------------------------------------------------- family-wise verdicts


def test_family_sigmas_is_sidak():
    """k_1 = k; 1 - (1 - alpha_m)^m = alpha at every m; k_6 = 2.67 at k = 2."""
    assert vd.family_sigmas(2.0, 1) == 2.0
    alpha = norm.sf(2.0)
    for m in (2, 3, 6, 20):
        k_m = vd.family_sigmas(2.0, m)
        assert 1 - (1 - norm.sf(k_m)) ** m == pytest.approx(alpha, rel=1e-9)
    assert vd.family_sigmas(2.0, 6) == pytest.approx(2.667, abs=1e-3)


def _rates(test, centres, draws, rng, n_sigmas=2.0):
    """Fractions of reproduced and not-reproduced verdicts of tested_all on `draws` sets of m
    statistics drawn N(centre, 1), errors 1, against the threshold 0."""
    row = Row("x", "x1", "", "", "1", test, 0.0)
    got = [
        vd.tested_all(
            row,
            [str(j) for j in range(len(centres))],
            rng.normal(centres, 1.0),
            [1.0] * len(centres),
            n_sigmas,
        ).verdict
        for _ in range(draws)
    ]
    return got.count(REPRODUCED) / draws, got.count(NOT_REPRODUCED) / draws


@pytest.mark.parametrize("test, sign", [(">", 1.0), ("<", -1.0)])
def test_family_wise_false_rates_at_six_stresses_are_the_single_tests(test, sign):
    """m = 6 statistics on the threshold (the null boundary): the part comes out falsely 'not
    reproduced' as often as one test at k = 2 does (2.3 %), not 1 - (1 - 0.023)^6 = 12.9 % as with
    k = 2 at each; with one on the threshold and five far on the reproduced side (the worst case
    for 'reproduced'), falsely 'reproduced' at the single test's rate too, and never more with all
    six on it. Tolerance: 4 binomial standard errors of the draws."""
    draws, alpha = 8000, norm.sf(2.0)
    tol = 4 * math.sqrt(alpha * (1 - alpha) / draws)
    rng = np.random.default_rng(11)
    r, nr = _rates(test, [0.0] * 6, draws, rng)
    assert nr == pytest.approx(alpha, abs=tol)
    assert r < alpha  # all six must pass: alpha^6 at most
    r, nr = _rates(test, [0.0] + [sign * 20.0] * 5, draws, rng)
    assert r == pytest.approx(alpha, abs=tol)
    # the uncorrected rule: any of six at k = 2 fails, 12.9 % of null draws
    row = Row("x", "x1", "", "", "1", test, 0.0)
    single = [vd.tested(row, v, 1.0, 2.0).verdict for v in rng.normal(0.0, 1.0, (draws, 6)).ravel()]
    worst = np.array(single).reshape(draws, 6)
    uncorrected = float(np.mean((worst == NOT_REPRODUCED).any(axis=1)))
    assert uncorrected == pytest.approx(1 - (1 - alpha) ** 6, abs=4 * math.sqrt(0.13 * 0.87 / draws))


def test_one_state_point_is_the_single_test():
    row = Row("x", "x1", "", "", "1", ">", 0.0)
    for v in (-2.1, -1.9, 1.9, 2.1):
        one = vd.tested_all(row, ["s"], [v], [1.0], 2.0)
        assert one.verdict == vd.tested(row, v, 1.0, 2.0).verdict
    # at m = 3, a failure must clear k_3 = 2.43: -2.2 errors is no longer 'not reproduced'
    r = vd.tested_all(row, ["a", "b", "c"], [5.0, 5.0, -2.2], [1.0] * 3, 2.0)
    assert r.verdict == NOT_RESOLVED and "k_m = 2.43" in r.note
    r = vd.tested_all(row, ["a", "b", "c"], [5.0, 5.0, -2.6], [1.0] * 3, 2.0)
    assert r.verdict == NOT_REPRODUCED and r.upper == pytest.approx(-2.6 + vd.family_sigmas(2.0, 3))


# --------------------------------------------------------------------------- synthetic clusters files


def _staged(rng, n, stages):
    """Force-space MST lengths of n vertices: uniform in each (s_lo, s_hi, fraction) range, the last
    taking the rest; N_c(s*) falls by each fraction over its range."""
    parts, used = [], 0
    for lo, hi, frac in stages[:-1]:
        k = int(frac * n)
        parts.append(rng.uniform(lo, hi, k))
        used += k
    lo, hi, _ = stages[-1]
    parts.append(rng.uniform(lo, hi, n - 1 - used))
    return np.sort(np.concatenate(parts))


def _plateau(p_end=1.0):
    """The factor-2 plateau (N_c 1000 -> 100 over s* 0-0.3, -> 50 by p_end, -> 1 over 0.5 more):
    dip depth about 0.9, the hump at p_end + 0.5."""
    return [(0.0, 0.3, 0.9), (0.3, p_end, 0.05), (p_end, p_end + 0.5, 0.0)]


def _exponential(rng, n, scale=0.15):
    """No plateau: exponential lengths, a constant decay rate."""
    return np.sort(np.minimum(rng.exponential(scale, n - 1), 2.9))


def _inputs(force, sigmas=(2, 5, 10), real_shift=0.0, real_jitter=0.0, snapshots=12, seed=7):
    """clusters files at phi 0.76 and 0.8; force(rng, phi, sigma, k) gives snapshot k's force-space
    MST lengths (1000 vertices); real space as tests/test_claims.py's, shifted by real_shift at 0.8."""
    rng = np.random.default_rng(seed)
    clusters = {}
    for phi in PHIS:
        for sigma in sigmas:
            centre = 2.4 + (real_shift if phi == 0.8 else 0.0)
            real = _real(rng, centre, jitter=real_jitter, snapshots=snapshots)
            lengths = [force(rng, phi, sigma, k) for k in range(snapshots)]
            ds = _clusters_dataset(phi, sigma, real, lengths, 500, 1000)
            clusters[state_key(phi, sigma)] = (ds, f"phi{phi:g}_sigma{sigma:g}.nc")
    return Inputs(clusters=clusters)


def _dst_plateau(p_ends=None, cst=None):
    """The plateau at 0.8 in the DST range sigma >= 2 (ending at p_ends[sigma], default 1.0),
    exponential lengths at 0.76 (or `cst` stages there) and at 0.8 below sigma = 2."""

    def force(rng, phi, sigma, k):
        if phi == 0.8 and sigma >= 2:
            return _staged(rng, 1000, _plateau((p_ends or {}).get(sigma, 1.0)))
        return _staged(rng, 1000, cst) if cst else _exponential(rng, 1000)

    return force


# --------------------------------------------------------------------------- (c)


def test_dilation_distance_is_the_distance_to_the_dilated_lengths():
    """Two methods: the formula (1 - sqrt(phi_a/phi_b)) <L> (N - 1)/N against the curve distance
    between a run's N_c(s)/N and that of its lengths scaled by sqrt(phi_a/phi_b) (the trapezoid on
    the 0.01 a grid resolves a 0.06 a shift to 1e-3 of itself)."""
    rng = np.random.default_rng(2)
    lengths = _real(rng)
    ds = _clusters_dataset(0.76, 2, lengths, [_exponential(rng, 1000)] * 12, 500, 1000)
    c = math.sqrt(0.76 / 0.8)
    a, _ = curves.count_curves(lengths, [500] * 12, S_REAL)
    b, _ = curves.count_curves([x * c for x in lengths], [500] * 12, S_REAL)
    direct = curves.curve_distance(a / 500, b / 500, S_REAL)
    assert dilation_distance(ds, 0.76, 0.8) == pytest.approx(direct, rel=2e-3)
    assert dilation_distance(ds, 0.76, 0.8) == pytest.approx(0.0253 * 2.4, rel=0.02)


def test_c1_planted_null_and_drowned():
    """c1 in units of a uniform dilation's D (0.061 a for lengths around 2.4 a): planted = one
    real-space distribution at both phi (0 dilations); null = the lengths at 0.8 shifted by 0.1 a
    (1.6 dilations, a change the density alone cannot make); drowned = one distribution but every
    snapshot shifted by N(0, 0.15 a) (the mean of 12 uncertain by 0.04 a, 0.7 dilations)."""
    force = _dst_plateau()
    c1, _ = claim_c(_inputs(force, sigmas=(2, 5)), CFG)
    assert c1.verdict == REPRODUCED and abs(c1.value) < 0.1 and "dilation D 0.06" in c1.note
    c1, _ = claim_c(_inputs(force, sigmas=(2, 5), real_shift=0.1), CFG)
    assert c1.verdict == NOT_REPRODUCED and c1.value == pytest.approx(0.1 / 0.0608, rel=0.1)
    c1, _ = claim_c(_inputs(force, sigmas=(2, 5), real_jitter=0.15), CFG)
    assert (c1.verdict, c1.cause) == (NOT_RESOLVED, vd.ERROR_TOO_LARGE)


def _scales(s_cst, s_dst, jitter=0.0):
    """Exponential force-space lengths of scale s_cst at 0.76 and s_dst at 0.8, each snapshot's
    scale off by a factor 1 + N(0, jitter) (snapshot-to-snapshot fluctuations)."""

    def force(rng, phi, sigma, k):
        scale = s_cst if phi == 0.76 else s_dst
        return _exponential(rng, 1000, scale * max(0.2, 1 + jitter * rng.standard_normal()))

    return force


def test_c2_planted_null_and_drowned():
    """c2 (> 0.02 h*): planted = exponential scales 0.15 and 0.25 (W1 0.1 h*); null = one scale;
    drowned = scales 0.15 and 0.18 (W1 0.03 h*) with each snapshot's scale off by 20 % (the mean
    of 12 uncertain by about 0.01 h*). The note gives D in units of its half-run floor."""
    _, c2 = claim_c(_inputs(_scales(0.15, 0.25), sigmas=(2, 5)), CFG)
    assert c2.verdict == REPRODUCED and c2.value == pytest.approx(0.1, abs=0.02) and "floors of" in c2.note
    _, c2 = claim_c(_inputs(_scales(0.15, 0.15), sigmas=(2, 5)), CFG)
    assert c2.verdict == NOT_REPRODUCED and abs(c2.value) < 0.01
    _, c2 = claim_c(_inputs(_scales(0.15, 0.18, jitter=0.2), sigmas=(2, 5)), CFG)
    assert (c2.verdict, c2.cause) == (NOT_RESOLVED, vd.ERROR_TOO_LARGE)


# --------------------------------------------------------------------------- (d)


def _mixed(rng, n_snapshots, k):
    """Half the snapshots with the plateau, half without, in a random order (k picks from it): the
    mean has the plateau, but resampling 6 snapshots moves its depth by 0.2-0.3."""
    if k == 0:
        _mixed.order = rng.permutation(
            [True] * (n_snapshots // 2) + [False] * (n_snapshots - n_snapshots // 2)
        )
    return _staged(rng, 1000, _plateau()) if _mixed.order[k] else _exponential(rng, 1000)


def test_d1_planted_null_and_drowned():
    """d1 (depth > 0.5 at the highest DST stress of 0.8): planted = the factor-2 plateau (0.9);
    null = exponential lengths (about 0.05); drowned = the plateau in half of 6 snapshots."""
    d1, _, _ = claim_d(_inputs(_dst_plateau(), sigmas=(2, 5)), CFG)
    assert d1.verdict == REPRODUCED and d1.value > 0.8 and "decided by sigma=5" in d1.note
    d1, _, _ = claim_d(_inputs(lambda rng, phi, sigma, k: _exponential(rng, 1000), sigmas=(2, 5)), CFG)
    assert d1.verdict == NOT_REPRODUCED and d1.value < 0.2

    def drowned(rng, phi, sigma, k):
        return _mixed(rng, 6, k) if phi == 0.8 else _exponential(rng, 1000)

    d1, _, _ = claim_d(_inputs(drowned, sigmas=(2,), snapshots=6), CFG)
    assert (d1.verdict, d1.cause) == (NOT_RESOLVED, vd.ERROR_TOO_LARGE)


def test_d2_every_measured_hump_planted_null_drowned_and_its_direction():
    """d2 (slope of s_h against ln sigma < -0.05 h*): planted = the plateau ending at 1.2, 0.9, 0.7
    at sigma 2, 5, 10 (s_h = p_end + 0.5: -0.5 / ln 5 = -0.31 per e-fold); null = the same end at
    every stress; reversed = ends 0.7, 0.9, 1.2: not reproduced, and the note says the hump moves to
    larger s*; drowned = ends 1.1, 0.95, 0.85 (-0.16 per e-fold), each of 6 snapshots' off by up to
    0.4 h* (errors of the slope 0.1). No depth gate: a
    shallow plateau (depth near 0.4, below hump_min_depth) at sigma 2 still places its hump, while
    the structureless sigma = 0.5 (no dip resolved from 0) does not."""
    moving = {2: 1.2, 5: 0.9, 10: 0.7}
    _, d2, _ = claim_d(_inputs(_dst_plateau(moving), sigmas=(0.5, 2, 5, 10)), CFG)
    assert d2.verdict == REPRODUCED and d2.value == pytest.approx(-0.5 / math.log(5), abs=0.08)
    assert "moves to smaller s*" in d2.note and "(stresses 2, 5, 10)" in d2.note
    _, d2, _ = claim_d(_inputs(_dst_plateau(), sigmas=(2, 5, 10)), CFG)
    assert d2.verdict == NOT_REPRODUCED and abs(d2.value) < 0.03
    _, d2, _ = claim_d(_inputs(_dst_plateau({2: 0.7, 5: 0.9, 10: 1.2}), sigmas=(2, 5, 10)), CFG)
    assert d2.verdict == NOT_REPRODUCED and d2.value > 0.2 and "moves to larger s*" in d2.note

    slower, offsets = {2: 1.1, 5: 0.95, 10: 0.85}, {}

    def jittered(rng, phi, sigma, k):
        if k == 0:  # each stress's 6 snapshots: ends off by -0.4 to 0.4 h*, in a random order
            offsets[sigma] = rng.permutation([-0.4, 0.4, -0.2, 0.2, 0.0, 0.0])
        return _staged(rng, 1000, _plateau(slower[sigma] + offsets[sigma][k]))

    _, d2, _ = claim_d(_inputs(jittered, sigmas=(2, 5, 10), snapshots=6), CFG)
    assert (d2.verdict, d2.cause) == (NOT_RESOLVED, vd.ERROR_TOO_LARGE)
    assert d2.value == pytest.approx(-0.25 / math.log(5), abs=0.05) and d2.error > 0.06

    shallow = [(0.0, 0.3, 0.9), (0.3, 0.6, 0.08), (0.6, 1.1, 0.0)]

    def with_shallow(rng, phi, sigma, k):
        return _staged(rng, 1000, shallow if sigma == 2 else _plateau(moving[sigma]))

    _, d2, _ = claim_d(_inputs(with_shallow, sigmas=(2, 5, 10)), CFG)
    depth_2 = float(d2.note.split("sigma=2: depth ")[1].split(" ")[0])
    assert depth_2 < CFG.hump_min_depth and "(stresses 2, 5, 10)" in d2.note


def test_d3_paired_contrast_planted_null_drowned_and_a_small_plateau():
    """d3 (depth(0.8) - depth(0.76) > 0.1 at every common DST stress): planted = the plateau at 0.8,
    none at 0.76 (0.85); a small plateau at 0.76 (depth near 0.4, the paper's 'small plateau') is
    still reproduced; null = the same plateau at both (0); drowned = the plateau in half of 6
    snapshots at 0.8 (errors 0.2-0.3)."""
    _, _, d3 = claim_d(_inputs(_dst_plateau(), sigmas=(0.5, 2, 5)), CFG)
    assert d3.verdict == REPRODUCED and d3.value > 0.7
    assert [c[0] for c in d3.components] == ["sigma=2", "sigma=5"]  # the DST range only
    small = [(0.0, 0.3, 0.9), (0.3, 0.6, 0.08), (0.6, 1.1, 0.0)]
    _, _, d3 = claim_d(_inputs(_dst_plateau(cst=small), sigmas=(2, 5)), CFG)
    assert d3.verdict == REPRODUCED and "phi=0.76: sigma=2: depth 0.4" in d3.note
    both = _inputs(lambda rng, phi, sigma, k: _staged(rng, 1000, _plateau()), sigmas=(2, 5))
    _, _, d3 = claim_d(both, CFG)
    assert d3.verdict == NOT_REPRODUCED and abs(d3.value) < 0.05

    def drowned(rng, phi, sigma, k):
        return _mixed(rng, 6, k) if phi == 0.8 else _exponential(rng, 1000)

    _, _, d3 = claim_d(_inputs(drowned, sigmas=(2,), snapshots=6), CFG)
    assert (d3.verdict, d3.cause) == (NOT_RESOLVED, vd.ERROR_TOO_LARGE)


def test_hump_errors_are_never_below_the_half_run_floor():
    """A run whose first half has the plateau and second half not: the bootstrap over blocks of 2
    mixes the halves, the half-run floor |depth(first) - depth(second)| / 2 does not, and the
    error is the larger."""
    rng = np.random.default_rng(4)
    snaps = [_staged(rng, 1000, _plateau()) for _ in range(6)] + [_exponential(rng, 1000) for _ in range(6)]
    s = np.linspace(0, 3, 601)
    c, d = curves.count_curves(snaps, [1000] * 12, s, 0.05)
    r = curves.rate_hump(s, c, d, 0.05, 2.5, 2, 200, 1, CFG.hump_tail_fraction)
    assert r["depth_half_err"] > 0.3 and r["depth_err"] == max(r["depth_boot_err"], r["depth_half_err"])
    assert curves.half_run_error(0.9, 0.1) == pytest.approx(0.4) and math.isnan(
        curves.half_run_error(0.9, math.nan)
    )
