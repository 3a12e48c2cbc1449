"""Claim (e), statistics version 3: V* - V*_null of the matched null over a window in units of
l_bin, planted in three directions at two l_bin; and the l_bin rule from the plateau of N_c(s*),
with claims e and f deciding at the l_bin table's entry nearest to it."""

import dataclasses
import math

import numpy as np
import pytest

from forcespace.claims.claim_potential import claim_e, claim_f, l_bin_of_rule, shoulder_window
from forcespace.claims.inputs import Inputs
from forcespace.claims.paper import lbin_table
from forcespace.claims.settings import Settings
from forcespace.claims.verdict import INPUT_MISSING, NOT_REPRODUCED, NOT_RESOLVED, REPRODUCED
from forcespace.errors import UserError
from forcespace.potential.lbin import l_bin_rule, plateau_start, plateau_start_with_error
from forcespace.statepoint import state_key
from tests.test_claims import (
    S_FORCE,
    _clusters_dataset,
    _force_null,
    _potential_dataset,
    _potentials,
    _real,
)

CFG = Settings(l_bin=1.1)  # the shoulder's own tests: at the potentials given


def _at(l_bin, **kw):
    return Inputs(potentials=_potentials(l_bin=l_bin, **kw))


@pytest.mark.parametrize("l_bin", [1.1, 0.1])
def test_claim_e_in_three_directions_at_each_l_bin(l_bin):
    """The shoulder planted at 1.82 l_bin (2 h* at l_bin 1.1), height 0.3, at 0.76 and none at
    0.8: e1, e2 reproduced; no shoulder (V* = V*_null): not reproduced; bin errors of 0.3, as large
    as the shoulder: not resolved. The window follows l_bin, so the verdicts are the same at both."""
    cfg = Settings(l_bin=l_bin)
    e1, e2 = claim_e(_at(l_bin), cfg)
    assert (e1.verdict, e2.verdict) == (REPRODUCED, REPRODUCED), e1.note
    e1, e2 = claim_e(_at(l_bin, shoulder_cst=0.0, excess_err=0.02), cfg)  # errors that decide
    assert (e1.verdict, e2.verdict) == (NOT_REPRODUCED, NOT_REPRODUCED)
    e1, e2 = claim_e(_at(l_bin, excess_err=0.3), cfg)
    assert (e1.verdict, e2.verdict) == (NOT_RESOLVED, NOT_RESOLVED)


def test_the_window_is_in_units_of_l_bin():
    """[1.55, 2.1] l_bin: the paper's [1.7, 2.3] h* at its l_bin 1.1; at l_bin 0.1 a shoulder at a
    fixed 2 h* lies far outside it and is not the coarse-grained points' second shell."""
    assert shoulder_window(1.1, CFG) == pytest.approx((1.705, 2.31))
    assert shoulder_window(0.1, CFG) == pytest.approx((0.155, 0.21))
    fixed = {}
    for key, (ds, path) in _potentials(l_bin=1.1).items():  # the shoulder at 2 h* ...
        ds = ds.copy()
        ds.attrs["l_bin"] = 0.1  # ... of points coarse-grained at 0.1
        fixed[key] = (ds, path)
    e1, e2 = claim_e(Inputs(potentials=fixed), CFG)
    assert (e1.verdict, e2.verdict) == (NOT_REPRODUCED, NOT_REPRODUCED)


def test_a_file_with_the_unmatched_null_is_not_used():
    old = {}
    for key, (ds, path) in _potentials().items():
        ds = ds.copy()
        del ds.attrs["null_model"]
        old[key] = (ds, path)
    e1, e2 = claim_e(Inputs(potentials=old), CFG)
    assert e2.cause == INPUT_MISSING and "not matched" in e2.note
    assert _potential_dataset(0.76, 2).attrs["null_model"] == "matched kept count"


# --------------------------------------------------------------------------- the l_bin rule


def _curves(rates, s, n0=700.0, snapshots=6):
    """Per-snapshot N_c(s*) and dN_c/ds* of a decay rate r(s*): N_c = n0 exp(-integral r)."""
    r = rates(s)
    log_n = np.concatenate([[0.0], np.cumsum(0.5 * (r[1:] + r[:-1]) * np.diff(s))])
    counts = n0 * np.exp(-log_n)
    return np.tile(counts, (snapshots, 1)), np.tile(-r * counts, (snapshots, 1))


def _step(s, at, width, high, low):
    return low + (high - low) * 0.5 * (1 - np.tanh((s - at) / width))


def _plateau_rate(s1, s0, hump=0.6):
    """A decay rate with a plateau between known scales: the fast decay (20 -> 2) half-way at s1
    (a tanh of width 0.01), the plateau's floor dipping to 1 at s0 (a Gaussian of width 0.08) and
    the hump where the meta-clusters merge, 2 + 8 at `hump` (a Gaussian of width 0.05)."""

    def rate(x):
        floor = 2.0 - np.exp(-(((x - s0) / 0.08) ** 2))
        return _step(x, s1, 0.01, 20.0, 0.0) + floor + 8.0 * np.exp(-(((x - hump) / 0.05) ** 2))

    return rate


@pytest.mark.parametrize(("s1", "s0"), [(0.1, 0.2), (0.1, 0.3), (0.15, 0.3)])
def test_plateau_start_bottom_and_end_of_an_analytic_rate(s1, s0):
    """The fast decay half-way down at s1, the floor's minimum at s0, the hump's Gaussian half-way
    up (from r(s0) = 1 to its top 10: 8 exp(-u^2) = 3.5) at 0.6 - 0.05 sqrt(ln(8/3.5)): all three
    on a 0.005 grid within the interpolation of their curves (the other terms' tails at each point
    are below 1e-3 of the rate)."""
    s = np.linspace(0.0, 3.0, 601)
    counts, deriv = _curves(_plateau_rate(s1, s0), s)
    found = plateau_start(s, counts, deriv, 0.05, 2.5)
    assert found["s_start"] == pytest.approx(s1, abs=0.003)
    assert found["s_dip"] == pytest.approx(s0, abs=0.0025)  # the grid point nearest the minimum
    assert found["s_end"] == pytest.approx(0.6 - 0.05 * math.sqrt(math.log(8 / 3.5)), abs=0.002)
    assert found["depth"] > 0.5


def test_plateau_start_is_where_the_fast_decay_has_half_ended():
    """r falls from 20 to 2 around s1 (a tanh of width 0.01: half-way exactly at s1), stays low on
    the plateau and rises to 10 at 0.6 (the merging of the meta-clusters): the plateau starts at s1
    (linear interpolation of a tanh on a 0.005 grid: off by far less than its width)."""
    s = np.linspace(0.0, 3.0, 601)
    for s1 in (0.1, 0.2):

        def rate(x, s1=s1):
            return _step(x, s1, 0.01, 20.0, 2.0) + _step(-x, -0.6, 0.05, 8.0, 0.0)

        counts, deriv = _curves(rate, s)
        found = plateau_start(s, counts, deriv, 0.05, 2.5)
        assert found["s_start"] == pytest.approx(s1, abs=0.002)
        assert found["depth"] > 0.5 and s1 < found["s_dip"] < 0.6


def test_no_plateau_no_l_bin():
    """A decay rate that only falls (no valley before a hump): no plateau, no l_bin from it."""
    s = np.linspace(0.0, 3.0, 601)
    counts, deriv = _curves(lambda x: 20.0 * np.exp(-x), s)
    assert math.isnan(plateau_start(s, counts, deriv)["s_start"])
    assert math.isnan(l_bin_rule([math.nan], [0.0], 0.5)[0])


def test_l_bin_rule_is_the_median_over_states_with_a_plateau():
    dips, depths = [0.20, 0.22, 0.50, 0.19], [0.7, 0.6, 0.1, 0.8]  # 0.50: too shallow a plateau
    rule, n, err = l_bin_rule(dips, depths, 0.5)
    assert (rule, n) == (pytest.approx(0.20), 3) and math.isnan(err)
    boot = np.array([[0.18, 0.22], [0.22, 0.22], [9.0, 9.0], [0.18, 0.20]])  # the shallow one unused
    assert l_bin_rule(dips, depths, 0.5, boot)[2] == pytest.approx(np.std([0.18, 0.22], ddof=1))


# --------------------------------------------------------------------------- e, f at the rule's l_bin


def _lengths(rate, rng, n=1000):
    """One snapshot's force-space MST lengths drawn from N_c(s*) = n exp(-integral of rate): the
    n - 1 lengths are quantiles of the CDF (n - N_c(s*)) / (n - 1)."""
    fine = np.linspace(0.0, 3.0, 3001)
    r = rate(fine)
    n_c = n * np.exp(-np.concatenate([[0.0], np.cumsum(0.5 * (r[1:] + r[:-1]) * np.diff(fine))]))
    cdf = np.clip((n - n_c) / (n - 1), 0.0, 1.0)
    return np.sort(np.interp(rng.uniform(0, cdf[-1], n - 1), cdf, fine))


def _rule_inputs(table, s0=0.3, shoulder_at=None, **kw):
    """Clusters at phi 0.76 and 0.8 (sigma 0.5, 2, 5) whose force-space plateau has its bottom at
    s0 (12 snapshots, `_plateau_rate`), and potentials at each l_bin of `table`, the shoulder of
    `_potentials` planted only at l_bin `shoulder_at` (none elsewhere)."""
    rng = np.random.default_rng(7)
    clusters = {}
    for phi in (0.76, 0.8):
        for sigma in (0.5, 2, 5):
            force = [_lengths(_plateau_rate(0.1, s0, 0.7), rng) for _ in range(12)]
            ds = _clusters_dataset(phi, sigma, _real(rng), force, 500, 1000)
            clusters[state_key(phi, sigma)] = (ds, "c.nc")
    by_lbin = {
        lb: _potentials(l_bin=lb, shoulder_cst=0.3 if lb == shoulder_at else 0.0, **kw) for lb in table
    }
    return Inputs(clusters=clusters, potentials=by_lbin[table[0]], potentials_by_lbin=by_lbin)


def test_the_rule_on_planted_clusters_finds_the_plateau_bottom():
    """MST lengths drawn from the analytic N_c(s*) through the clusters stage's smoothing (0.05):
    the rule lands on the floor's minimum s0 within half the smoothing width (the smoothed fast
    decay's tail pulls the minimum away from it, by 0.02 at s0 = 0.25), the plateau's range
    brackets it, and its bootstrap error over snapshots is below that tolerance."""
    for s0 in (0.25, 0.35):
        rule = l_bin_of_rule(_rule_inputs([1.1], s0=s0), Settings())
        assert rule["n"] == 6 and rule["l_bin"] == pytest.approx(s0, abs=0.025), rule
        assert rule["start"] < rule["l_bin"] < rule["end"]
        assert 0 <= rule["err"] < 0.025


def test_claims_e_f_decide_at_the_table_entry_nearest_the_rule():
    """The rule at 0.3 h*: of the table [1.1, 0.25, 0.5] the nearest in log is 0.25 (a factor 1.2
    vs 1.67 for 0.5). The shoulder planted only at 0.25 gives e1, e2 reproduced, planted only at 1.1
    not reproduced (the claims did not decide there), noise at 0.25 not resolved: e's three
    directions at the picked l_bin. The notes name the rule's value, the entry and the paper's 1.1."""
    table = [1.1, 0.25, 0.5]
    rows = claim_e(_rule_inputs(table, shoulder_at=0.25), Settings())
    assert [r.verdict for r in rows] == [REPRODUCED, REPRODUCED], rows[0].note
    assert "nearest l_bin = 0.25" in rows[1].note and "paper's l_bin 1.1" in rows[1].note
    assert "s* = 0.3" in rows[1].note
    rows = claim_e(_rule_inputs(table, shoulder_at=1.1, excess_err=0.02), Settings())
    assert [r.verdict for r in rows] == [NOT_REPRODUCED, NOT_REPRODUCED]
    rows = claim_e(_rule_inputs(table, shoulder_at=0.25, excess_err=0.3), Settings())
    assert [r.verdict for r in rows] == [NOT_RESOLVED, NOT_RESOLVED]
    f_rows = claim_f(_rule_inputs(table), Settings())
    assert all("nearest l_bin = 0.25" in r.note for r in f_rows if r.verdict != NOT_RESOLVED)
    # the l_bin table: each column at its own l_bin, not re-picked by the rule
    columns = lbin_table(_rule_inputs(table, shoulder_at=0.25, excess_err=0.02), Settings())
    e2 = {lb: rows[1].verdict for lb, rows in columns.items()}
    assert e2 == {1.1: NOT_REPRODUCED, 0.25: REPRODUCED, 0.5: NOT_REPRODUCED}


def test_a_rule_value_outside_the_table_is_refused_naming_the_l_bin_to_add():
    """The rule at 0.3 h* with the table [1.1, 0.5] (0.5 a factor 1.67 away, > 1.5): e and f are not
    resolved, input missing, naming 0.3 to add; a fixed claims.l_bin still decides at its own."""
    inp = _rule_inputs([1.1, 0.5], shoulder_at=0.5)
    for row in [*claim_e(inp, Settings()), *claim_f(inp, Settings())]:
        assert row.verdict == NOT_RESOLVED and row.cause == INPUT_MISSING
        assert "add l_bin = 0.3 to coarse.l_bin" in row.note, row.note
    fixed = dataclasses.replace(inp, potentials=inp.potentials_by_lbin[0.5])
    assert [r.verdict for r in claim_e(fixed, Settings(l_bin=0.5))] == [REPRODUCED, REPRODUCED]


def test_no_plateau_no_rule_value():
    """Clusters without a plateau (exponential MST lengths, claim d's null): e is not resolved,
    saying why."""
    rng = np.random.default_rng(3)
    inp = _rule_inputs([1.1, 0.2])
    for key, (_, path) in inp.clusters.items():
        force = [_force_null(rng) for _ in range(12)]
        inp.clusters[key] = (_clusters_dataset(*key, _real(rng), force, 500, 1000), path)
    e1, _ = claim_e(inp, Settings())
    assert e1.cause == INPUT_MISSING and "no state with a plateau" in e1.note


def test_claims_l_bin_is_rule_or_a_positive_number():
    assert Settings().l_bin == "rule" and Settings(l_bin="1.1").l_bin == 1.1  # the command line's text
    for bad in ("median", "0", -1.0):
        with pytest.raises(UserError, match="claims.l_bin"):
            Settings(l_bin=bad)


def test_plateau_errors_from_snapshot_bootstrap():
    """Identical snapshots: zero spread of every plateau point; per-replicate s_dip kept for the rule."""
    counts, deriv = _curves(_plateau_rate(0.1, 0.3), S_FORCE)
    found = plateau_start_with_error(S_FORCE, counts, deriv, n_boot=50)
    for point in ("s_start", "s_dip", "s_end"):
        assert found[f"{point}_err"] == pytest.approx(0.0, abs=1e-12)
    assert found["s_dip_boot"].shape == (50,)
