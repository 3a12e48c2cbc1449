"""Claim (e), statistics version 3: V* - V*_null of the matched null over a window in units of
l_bin, planted in three directions at two l_bin; and the l_bin rule from the plateau of N_c(s*)."""

import math

import numpy as np
import pytest

from forcespace.claims.claim_potential import claim_e, shoulder_window
from forcespace.claims.inputs import Inputs
from forcespace.claims.settings import Settings
from forcespace.claims.verdict import INPUT_MISSING, NOT_REPRODUCED, NOT_RESOLVED, REPRODUCED
from forcespace.potential.lbin import l_bin_rule, plateau_start
from tests.test_claims import _potential_dataset, _potentials

CFG = Settings()


def _at(l_bin, **kw):
    return Inputs(potentials=_potentials(l_bin=l_bin, **kw))


@pytest.mark.parametrize("l_bin", [1.1, 0.1])
def test_claim_e_in_three_directions_at_each_l_bin(l_bin):
    """The shoulder planted at 1.82 l_bin (2 h* at l_bin 1.1), height 0.3, at 0.76 and none at
    0.8: e1, e2 reproduced; no shoulder (V* = V*_null): not reproduced; bin errors of 0.3, as large
    as the shoulder: not resolved. The window follows l_bin, so the verdicts are the same at both."""
    e1, e2 = claim_e(_at(l_bin), CFG)
    assert (e1.verdict, e2.verdict) == (REPRODUCED, REPRODUCED), e1.note
    e1, e2 = claim_e(_at(l_bin, shoulder_cst=0.0), CFG)
    assert (e1.verdict, e2.verdict) == (NOT_REPRODUCED, NOT_REPRODUCED)
    e1, e2 = claim_e(_at(l_bin, excess_err=0.3), CFG)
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
    starts, depths = [0.10, 0.12, 0.30, 0.09], [0.7, 0.6, 0.1, 0.8]  # 0.30: too shallow a plateau
    assert l_bin_rule(starts, depths, 0.5) == (pytest.approx(0.10), 3)
