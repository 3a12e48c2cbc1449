"""T_cl by bisection on a shared anneal (md.adaptive): the settle test in its three directions, the
bisection against a planted boundary, state.nc with a bisection's holes read by claim (g), bad input
refused by name before LAMMPS starts, and (under lmp) a job end to end whose productions branch off
the very anneal a grid run of the same seed makes."""

import json
import math

import numpy as np
import pytest
import xarray as xr

from forcespace.claims.claim_md import clustering_temperatures
from forcespace.errors import ContractError, UserError
from forcespace.md.adaptive import bisect, bracket, interpolate_crossing, ladder, run_bisect, settle_test
from forcespace.md.dataset import NOT_LABELLED, build_state
from forcespace.md.inputs import MDParameters, build_inputs
from tests.support.potentials import KNOWN, write_potential

RNG_SEED = 11


def _noise(n, sigma=0.1, seed=RNG_SEED):
    return np.random.default_rng(seed).normal(0.0, sigma, n)


# ------------------------------------------------------------------ the settle test


def test_a_decided_statistic_has_settled_early_an_undecided_one_only_at_its_cap():
    """Planted: white noise about 1.2 (threshold 2, noise 0.1, 36 errors of a half's mean below it):
    decided, settled before the cap but where chance makes the second half look like a rise toward
    the threshold (a one-sided 2-sigma test with 5-block errors, t with 8 degrees of freedom: about
    4 %), so in at least 90 of 100 seeds. At 1.99 (half an error below) it is undecided in every
    seed: it runs on, and at its cap settles when its halves agree (two-sided: about 8 % false
    alarms, so at least 85 of 100)."""
    early = [settle_test(1.2 + _noise(40, seed=k), 2.0, 5, 2.0)[0] for k in range(100)]
    assert np.mean(early) >= 0.9
    assert not any(settle_test(1.99 + _noise(40, seed=k), 2.0, 5, 2.0)[0] for k in range(100))
    at_cap = [settle_test(1.99 + _noise(40, seed=k), 2.0, 5, 2.0, at_cap=True)[0] for k in range(100)]
    assert np.mean(at_cap) >= 0.85


def test_a_drift_toward_the_threshold_has_not_settled():
    """Planted: a slow rise 1.0 -> 1.9 toward the threshold 2 (a fluid starting to cluster), 10x
    its noise: not settled, neither early nor at the cap, though both halves lie below it."""
    x = np.linspace(1.0, 1.9, 40) + _noise(40, 0.09)
    assert not settle_test(x, 2.0, 5, 2.0)[0] and not settle_test(x, 2.0, 5, 2.0, at_cap=True)[0]


def test_a_drift_away_from_the_threshold_cannot_change_the_label():
    """A coarsening cluster state: the pre-peak grows 4 -> 8, far above 2: its label is settled
    early though its statistic drifts; the same drift across the threshold (1 -> 5) is not."""
    assert settle_test(np.linspace(4, 8, 40) + _noise(40), 2.0, 5, 2.0)[0]
    assert not settle_test(np.linspace(1, 5, 40) + _noise(40), 2.0, 5, 2.0, at_cap=True)[0]


def test_too_short_a_production_cannot_be_tested():
    ok, z = settle_test(1.5 + _noise(9), 2.0, 5, 2.0)
    assert not ok and math.isinf(z)


# ------------------------------------------------------------------ the bisection


def test_bisection_finds_a_planted_boundary_on_the_ladder():
    """Planted: a pre-peak falling linearly through the threshold 2 at T_c = 0.4625 (between
    ladder rungs). Coarse 0.2 0.4 0.8 1.5 bracket it in [0.4, 0.8]; halving to 0.05 takes
    log2(0.4 / 0.05) = 3 refinements; the linear interpolation inside the bracket is exact for a
    linear pre-peak (claim (g)'s interpolation, computed independently from the refined points)."""
    t_c, rungs = 0.4625, ladder(2.0, [0.2, 0.4, 0.8, 1.5], 0.025)
    runs = []

    def measure(t):
        runs.append(t)
        return 2.0 + 6.0 * (t_c - t)

    found, refined = bisect([0.2, 0.4, 0.8, 1.5], rungs, measure, 2.0, 0.05)
    assert len(refined) == 3 and found[1] - found[0] <= 0.05 + 1e-12
    assert found[0] < t_c <= found[1]
    t_cl = interpolate_crossing(found[0], measure(found[0]), found[1], measure(found[1]), 2.0)
    assert t_cl == pytest.approx(t_c, abs=1e-9)
    assert runs[:4] == [1.5, 0.8, 0.4, 0.2]  # coarse, hot to cold, then the refinements


def test_no_crossing_inside_the_coarse_grid_refines_nothing():
    """Null: a fluid everywhere (pre-peak 1.2) has no bracket, no refinement, no T_cl."""
    found, refined = bisect([0.2, 0.4, 0.8], ladder(2.0, [0.2], 0.1), lambda t: 1.2, 2.0, 0.05)
    assert found is None and refined == []


def test_an_unsettled_refinement_ends_the_bisection_with_its_bracket():
    """Noise: the refined run at 0.6 does not settle (NaN): the bracket [0.4, 0.8] stands, unlabelled."""
    found, refined = bisect(
        [0.4, 0.8], ladder(2.0, [0.4], 0.05), lambda t: math.nan if 0.4 < t < 0.8 else 2.5 - t, 2.0, 0.05
    )
    assert found == (0.4, 0.8) and refined == [0.6]


def test_unsettled_points_bracket_nothing():
    assert bracket([0.2, 0.3, 0.4], [3.0, math.nan, 1.0], 2.0) == (0.2, 0.4)
    assert bracket([0.2, 0.3], [1.0, 1.5], 2.0) is None


def test_coarse_temperatures_off_the_ladder_are_refused_by_name():
    with pytest.raises(UserError, match=r"coarse temperature 0.33 is not on the anneal's ladder"):
        ladder(2.0, [0.2, 0.33], 0.025)


# ------------------------------------------------------------------ state.nc with holes


def _run(density, t, peak, settled=1):
    q = np.array([0.5, 1.0])
    return {
        "density": density, "temperature": t, "label": int(peak > 2), "s_q_peak": peak, "s_q_peak_err": 0.05,
        "s_q_peak_q": 0.5, "cutoff": 1.5, "cutoff_rule": "fixed", "n": 100, "n_frames": 11, "q": q,
        "s_q": np.array([peak, 1.0]), "s_q_err": np.array([0.05, 0.05]), "size_bin": np.array([1, 2]),
        "p_w": np.array([0.5, 0.5]), "p_w_err": np.array([0.01, 0.01]),
        **{k: 1.0 for k in ("mass_peak_size", "mass_peak_fraction", "weight_average_size", "largest_fraction",
                            "monomer_fraction", "spanning_fraction", "null_weight_average_size",
                            "null_monomer_fraction", "null_spanning_fraction", "size_ratio")},
        **{f"{k}_err": 0.1 for k in ("mass_peak_fraction", "weight_average_size", "largest_fraction",
                                     "monomer_fraction", "spanning_fraction", "size_ratio")},
        "settled": settled,
        "attrs": {"seed": 1, "phi": 0.8, "sigma": 2.0, "anneal_rate": 0.002,
                  "parameters": json.dumps({"cutoff": 2.2, "timestep": 0.005, "skin": 0.3})},
    }  # fmt: skip


def test_a_bisections_state_has_holes_and_claim_g_reads_its_crossings():
    """Two densities at their own temperatures: the union grid, the points not run NOT_LABELLED
    with NaN statistics; claim (g)'s T_cl interpolates across the holes between the runs that
    bracket it (the same crossing as the bisection's own interpolation). A run unsettled at its cap
    keeps its pre-peak only as s_q_peak_at_cap and brackets nothing."""
    runs = [_run(0.1, 0.2, 4.0), _run(0.1, 0.4, 1.0), _run(0.1, 0.3, 2.5), _run(0.1, 0.35, 1.5)]
    runs += [_run(0.2, 0.2, 6.0), _run(0.2, 0.8, 1.1), _run(0.2, 0.5, 3.0), _run(0.2, 0.65, 1.8)]
    runs += [_run(0.2, 0.575, 2.2, settled=0)]
    settings = {"s_q_threshold": 2.0, "n_sigmas": 2.0}
    with pytest.raises(ValueError, match="full, unique"):
        build_state(runs, settings, {}, "test")
    ds = build_state(runs, settings, {}, "test", holes=True)
    assert list(ds["temperature"].values) == [0.2, 0.3, 0.35, 0.4, 0.5, 0.575, 0.65, 0.8]
    assert ds["label"].sel(density=0.1, temperature=0.5).item() == NOT_LABELLED
    assert ds["settled"].sel(density=0.1, temperature=0.5).item() == -1
    assert ds["label"].sel(density=0.2, temperature=0.575).item() == NOT_LABELLED
    assert ds["settled"].sel(density=0.2, temperature=0.575).item() == 0
    assert ds["s_q_peak_at_cap"].sel(density=0.2, temperature=0.575).item() == 2.2
    assert np.isnan(ds["s_q_peak"].sel(density=0.2, temperature=0.575).item())
    assert ds.attrs["md_cutoff"] == 2.2 and ds.attrs["md_timestep"] == 0.005
    t_cl = clustering_temperatures(ds.assign_attrs(classifier_s_q_threshold=2.0))
    assert t_cl[0.1] == pytest.approx(interpolate_crossing(0.3, 2.5, 0.35, 1.5, 2.0))
    assert t_cl[0.2] == pytest.approx(interpolate_crossing(0.5, 3.0, 0.65, 1.8, 2.0))


# ------------------------------------------------------------------ bad input, before LAMMPS


def test_bad_input_is_refused_before_lammps_starts_and_leaves_nothing(tmp_path):
    pot = write_potential(tmp_path / "p.nc")
    build_inputs(pot, tmp_path / "md", MDParameters(box=(30.0, 30.0), dump_interval=200))
    cfg = {"ladder_step": 0.05, "resolution": 0.1, "block_steps": 1000, "min_steps": 2000, "max_steps": 4000}
    args = (tmp_path / "md" / "in.lmp", tmp_path / "md" / "pair.table", tmp_path / "out", 100, 1)
    for coarse, message in (([0.0, 0.5], "temperature 0.0 must lie in"), ([-0.2, 0.5], "temperature -0.2"),
                            ([0.5], "at least two coarse"), ([0.3, 0.52], "0.52 is not on")):  # fmt: skip
        with pytest.raises(UserError, match=message):
            run_bisect(*args, coarse, {}, cfg, 2.0, lmp="/nonexistent/lmp")
    with pytest.raises(UserError, match="multiple of dump_interval"):
        run_bisect(*args, [0.3, 0.5], {}, {**cfg, "block_steps": 1100}, 2.0, lmp="/nonexistent/lmp")
    assert not (tmp_path / "out").exists()
    with pytest.raises(ContractError, match=r"fit_status.*'at_bound'"):
        with xr.open_dataset(pot) as ds:
            ds.load().assign_attrs(fit_status="at_bound").to_netcdf(tmp_path / "bound.nc")
        build_inputs(tmp_path / "bound.nc", tmp_path / "md2", MDParameters(fit_statuses=("ok",)))
    with pytest.raises(UserError, match="twice cutoff"):
        build_inputs(pot, tmp_path / "md3", MDParameters(box=(5.0, 5.0), cutoff="auto"))
    assert not (tmp_path / "md2").exists() and not (tmp_path / "md3").exists()


# ------------------------------------------------------------------ under lmp


def test_a_production_branches_off_the_anneal_a_grid_run_of_its_seed_makes(tmp_path):
    """The protocol is the grid's: md-run's run at T (its own anneal from t_start, same seed) and
    md-bisect's production at T (from the shared anneal's restart at T) start from the same state.
    The two anneals are the same integration but for rounding (the thermostat's target ramp ends
    elsewhere), which chaos amplifies: their first production frames agree to a twentieth of the
    particle size s, and their thermostat series to the branch; another seed's run (the control)
    differs by the box's scale."""
    from forcespace.cli import main

    pot = write_potential(tmp_path / "p.nc")
    p = MDParameters(box=(30.0, 30.0), anneal_rate=0.1, dump_interval=200, thermo_interval=100, cutoff="auto")
    in_path, table = build_inputs(pot, tmp_path / "md", p)
    grid = tmp_path / "grid.nc"
    argv = ["md-run", str(in_path), "--n-particles", "150", "--temperature", "0.6", "--seed", "3",
            "--log", str(tmp_path / "grid.log"), "--out", str(grid)]  # fmt: skip
    assert main(argv) == 0
    other = [
        *argv[:-6],
        "--seed",
        "5",
        "--log",
        str(tmp_path / "other.log"),
        "--out",
        str(tmp_path / "other.nc"),
    ]
    assert main(other) == 0
    cfg = {"ladder_step": 0.2, "resolution": 0.2, "block_steps": 1000, "min_steps": 2000, "max_steps": 2000}
    boundary = run_bisect(in_path, table, tmp_path / "bisect", 150, 3, [0.6, 1.4], {}, cfg, 2.0)
    with xr.open_dataset(grid) as a, xr.open_dataset(tmp_path / "bisect" / "T0.6.nc") as b:

        def distance(x, y):
            d = x["position"].values[0] - y["position"].values[0]
            return np.abs(d - 30.0 * np.round(d / 30.0)).max()

        assert distance(a, b) < 0.05 * KNOWN["s"]
        with xr.open_dataset(tmp_path / "other.nc") as c:
            assert distance(a, c) > 1.0
        ta, tb = (x["temperature"].values[x["stage"].values == 0] for x in (a, b))
        assert len(ta) == len(tb)
        np.testing.assert_allclose(ta, tb, rtol=0.01)
        assert b.attrs["settled"] in (0, 1) and b.attrs["production_steps_run"] == 2000
        assert b.attrs["cutoff"] == a.attrs["cutoff"]
    with xr.open_dataset(boundary) as ds:
        assert list(ds["temperature"].values) == [0.6, 1.4]
        assert ds["process"].values[0] == "anneal main" and np.all(ds["cpu_seconds"].values > 0)
        assert ds.attrs["lammps_cutoff"] == pytest.approx(read_cutoff(in_path))
    # nothing but the run files, their logs and boundary.nc is left
    left = sorted(x.name for x in (tmp_path / "bisect").iterdir())
    assert left == ["T0.6.lammps.log", "T0.6.nc", "T1.4.lammps.log", "T1.4.nc", "boundary.nc"]
    assert main(["md-state", "--boundaries", str(boundary), "--out", str(tmp_path / "state.nc")]) == 0
    with xr.open_dataset(tmp_path / "state.nc") as st, xr.open_dataset(boundary) as ds:
        assert st.attrs["md_scheme"] == "bisect" and st.attrs["md_cutoff_rule"].startswith("auto")
        assert set(np.unique(st["settled"].values)) <= {0, 1}
        # the bisection's pre-peak (from its settle test's frames) is md-state's (from the run file)
        for name in ("s_q_peak", "s_q_peak_at_cap"):
            mine = ds["s_q_peak"].values[ds["settled"].values == (name == "s_q_peak")]
            theirs = st[name].values[0][np.isfinite(st[name].values[0])]
            np.testing.assert_allclose(mine, theirs, rtol=1e-9)


def read_cutoff(in_path):
    from forcespace.md.inputs import read_input_parameters

    return read_input_parameters(in_path)["cutoff"]
