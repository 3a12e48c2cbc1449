"""The step-bias statistic (benchmarks/step_bias.py) and its decision rule, on planted pairs: a
planted bias is found and called "biased", equal steps are "good enough", and pairs whose scatter
hides the difference are "not resolved"; the pairs run at the study's stiffness and keep one kn
per state."""

import json

import numpy as np
import pytest

from tests.support.scripts import load_script


def _step_bias():
    return load_script("benchmarks/step_bias.py")


def _rows(bias, scatter, block, seeds=8, rng_seed=3, fractions=(0.5, 0.25)):
    """Pairs of one seed's runs: the fine step's eta_r scattered over seeds by 20 % (what the
    pairing cancels), the coarse step's (1 + bias) times it with a paired scatter; every run
    with a relative block error `block`."""
    rng = np.random.default_rng(rng_seed)
    rows = []
    for seed in range(1, seeds + 1):
        fine = 3000 * (1 + 0.2 * rng.standard_normal())
        coarse = fine * (1 + bias) * (1 + scatter * rng.standard_normal())
        for f, eta in zip(fractions, (coarse, fine), strict=True):
            rows.append(dict(phi=0.79, sigma=10, seed=seed, tau_fraction=f, eta_r=eta,
                             eta_r_err=block * eta, jammed=0))  # fmt: skip
    return rows


def test_a_planted_bias_is_measured_over_seeds_and_called_biased():
    sb = _step_bias()
    b = sb.paired_bias(_rows(0.10, 0.02, 0.06), 0.79, 10)
    # the mean of 8 paired ratios: within 3 of its standard errors (2 % / sqrt 8) of the plant
    assert b["pairs"] == 8 and abs(b["bias"] - 0.10) < 3 * 0.02 / 8**0.5
    assert 0.3 * 0.02 / 8**0.5 < b["bias_err"] < 3 * 0.02 / 8**0.5
    assert b["block_err"] == 0.06
    assert sb.step_verdict(b) == "biased"


def test_equal_steps_are_good_enough_and_scatter_is_not_resolved():
    sb = _step_bias()
    assert sb.step_verdict(sb.paired_bias(_rows(0.0, 0.005, 0.09), 0.79, 10)) == "good enough"
    noisy = sb.paired_bias(_rows(0.03, 0.08, 0.09, seeds=4), 0.79, 10)
    assert sb.step_verdict(noisy) == "not resolved"


def test_the_pair_is_chosen_by_its_steps_and_a_jammed_pair_is_counted_apart():
    sb = _step_bias()
    rows = [dict(phi=0.79, sigma=10, seed=seed, tau_fraction=f, eta_r=eta * seed, eta_r_err=100, jammed=0,
                 steps=1, cpu_s=1.0, production_max_overlap=0.03)
            for seed in (1, 2, 3) for f, eta in ((0.5, 3300), (0.25, 3000), (0.125, 3000))]  # fmt: skip
    rows[0]["jammed"] = 1  # seed 1 at 0.5
    coarse, fine = sb.paired_bias(rows, 0.79, 10), sb.paired_bias(rows, 0.79, 10, 0.25, 0.125)
    assert (coarse["pairs"], coarse["jammed_pairs"]) == (2, 1) and abs(coarse["bias"] - 0.10) < 1e-12
    assert (fine["pairs"], fine["jammed_pairs"]) == (3, 0) and abs(fine["bias"]) < 1e-12
    assert "| 0.25 / 0.125 | 3 | 0 |" in sb.table(rows)


def test_the_study_kn_is_read_from_the_committed_store():
    """The pairs' stiffness is the study's: the seed-1 store's segment 0 (packed netCDF), at the
    two states near jamming the pairs run at; a state the store lacks is refused by name."""
    sb = _step_bias()
    for phi, sigma in ((0.79, 10), (0.8, 5)):
        ds, _ = sb.unpacked(sb.STORE / f"phi{phi:g}_sigma{sigma:g}.nc")
        assert sb.study_kn_per_sigma(phi, sigma) == float(ds.attrs["kn"]) / sigma
        assert 50 < sb.study_kn_per_sigma(phi, sigma) < 1000  # a tuned kn / sigma, not kn itself
    with pytest.raises(SystemExit, match="phi 0.7, sigma 3"):
        sb.study_kn_per_sigma(0.7, 3)


def test_later_pairs_keep_the_stiffness_of_the_states_first_rows(tmp_path):
    """A seed added after the study retuned its kn runs at the kn the state's rows already have;
    rows that disagree are refused rather than mixed."""
    sb = _step_bias()
    row = dict(phi=0.79, sigma=10, seed=1, tau_fraction=0.5, kn_per_sigma=123.25)
    (tmp_path / "a.json").write_text(json.dumps(row))
    assert sb.state_kn_per_sigma(tmp_path, 0.79, 10) == 123.25
    assert sb.state_kn_per_sigma(tmp_path, 0.8, 5) == sb.study_kn_per_sigma(0.8, 5)
    (tmp_path / "b.json").write_text(json.dumps(row | dict(seed=2, kn_per_sigma=125.0)))
    with pytest.raises(SystemExit, match="differ in kn_per_sigma"):
        sb.state_kn_per_sigma(tmp_path, 0.79, 10)
