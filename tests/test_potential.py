"""V*(h) = -ln g*(h), the LJ + Gaussian fit, and the potential stage."""

import numpy as np
import pytest
import xarray as xr
from scipy import stats

from forcespace.cli import main
from forcespace.errors import ContractError
from forcespace.io import write_dataset
from forcespace.potential.dataset import read_potential, v_from_g
from forcespace.potential.fit import PARAMETERS, FitError, fit_lj_gauss
from forcespace.potential.model import MODEL
from tests.support.tiles import make_tiles

TRUE = np.array([0.8, 1.0, 0.5, 2.0, 0.3])  # eps, s, A, h0, w
LOWER = [1e-3, 0.5, -5.0, 0.5, 0.05]
UPPER = [20.0, 3.0, 5.0, 5.0, 2.0]
H = np.arange(1.0, 5.0, 0.05) + 0.025
# noise like a bootstrap error of g: relative error of g grows where pairs are rare
ERR = 0.03 + 0.02 * np.exp(-(H - 1.0))


def test_v_from_g():
    V, err = v_from_g([np.e, 1.0, 0.0], [0.1 * np.e, 0.2, 0.1])
    np.testing.assert_allclose(V[:2], [-1.0, 0.0])
    np.testing.assert_allclose(err[:2], [0.1, 0.2])
    assert np.isnan(V[2]) and np.isnan(err[2])


def _fit(V, p0=(1.0, 1.1, 0.3, 2.3, 0.4), **kw):
    return fit_lj_gauss(H, V, ERR, p0, (LOWER, UPPER), 1.0, 5.0, state="test", **kw)


def test_fit_recovers_parameters_within_two_standard_errors():
    """Over many noise realisations: each parameter within 2 standard errors as often as a Gaussian
    says (95.4%), the pulls have unit spread, and chi^2_red is chi^2 distributed."""
    rng = np.random.default_rng(42)
    n = 60
    pulls, chi2 = [], []
    for _ in range(n):
        res = _fit(MODEL.V(H, *TRUE) + rng.normal(0, ERR))
        pulls.append((res.params - TRUE) / res.errors)
        chi2.append(res.chi2_reduced * res.dof)
    pulls = np.array(pulls)
    within = (np.abs(pulls) < 2).mean(axis=0)
    # binomial(60, 0.954): mean 57.2, sd 1.6; 52 of 60 is 3 sd below
    assert np.all(within >= 52 / 60), dict(zip(PARAMETERS, within, strict=True))
    # the spread of the pulls is 1 (errors neither over- nor underestimated) within its sampling error
    np.testing.assert_allclose(pulls.std(axis=0), 1.0, atol=4 / np.sqrt(2 * n))
    assert stats.kstest(chi2, stats.chi2(res.dof).cdf).pvalue > 1e-3


def test_no_bump_gives_amplitude_consistent_with_zero():
    """Without a bump the fit converges, A scatters around zero (no systematic bump), and the
    bump does not improve chi^2 beyond chance (median Delta chi^2 below the 95% point of chi^2_3,
    which the free h0, w can only raise); with the bump Delta chi^2 is huge (the test can fail)."""
    rng = np.random.default_rng(7)
    lj = TRUE.copy()
    lj[2] = 0.0
    amps, delta, delta_bump = [], [], []
    for _ in range(20):
        res = _fit(MODEL.V(H, *lj) + rng.normal(0, ERR))  # converges: no FitError
        assert np.all(np.isfinite(res.errors))
        assert (
            abs(res.params[0] - lj[0]) < 3 * res.errors[0] and abs(res.params[1] - lj[1]) < 3 * res.errors[1]
        )
        amps.append(res.params[2])
        delta.append(res.extra["bump_delta_chi2"])
        delta_bump.append(_fit(MODEL.V(H, *TRUE) + rng.normal(0, ERR)).extra["bump_delta_chi2"])
    assert abs(np.mean(amps)) < 3 * np.std(amps, ddof=1) / np.sqrt(len(amps))
    assert np.median(delta) < stats.chi2(3).ppf(0.95)
    assert min(delta_bump) > 100


def test_h0_starts_escape_a_wrong_bump_position():
    """Started with the bump far from the true one, a single fit sticks in a local minimum
    (chi^2_red >> 1); extra starts of h0 over the fit range find the true bump."""
    rng = np.random.default_rng(3)
    V = MODEL.V(H, *TRUE) + rng.normal(0, ERR)
    wrong = (1.0, 1.1, 0.3, 4.5, 0.1)
    stuck = _fit(V, p0=wrong)
    res = _fit(V, p0=wrong, h0_starts=1.0 + 4.0 * (np.arange(4) + 0.5) / 4)
    assert stuck.chi2_reduced > 5
    assert stats.chi2(res.dof).sf(res.chi2_reduced * res.dof) > 1e-3
    assert np.all(np.abs(res.params - TRUE) < 3 * res.errors)


def test_non_converging_fit_names_the_state_point():
    V = MODEL.V(H, *TRUE)
    with pytest.raises(FitError, match="phi=0.8 sigma=10.*did not converge"):
        fit_lj_gauss(
            H,
            V,
            ERR,
            (5.0, 2.5, -3.0, 4.0, 1.5),
            (LOWER, UPPER),
            1.0,
            5.0,
            state="phi=0.8 sigma=10",
            max_nfev=3,
        )
    with pytest.raises(FitError, match="phi=0.8 sigma=10.*only 3 usable points"):
        fit_lj_gauss(H[:3], V[:3], ERR[:3], TRUE, (LOWER, UPPER), 1.0, 5.0, state="phi=0.8 sigma=10")


# --------------------------------------------------------------------------- the stage


@pytest.fixture(scope="module")
def stage_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("pot")
    lattice = np.array([[14.0, 1.0], [4.0, 12.0]])
    make_tiles(d / "tiles.nc", n_snapshots=10, lattice=lattice, n_clusters=120)
    assert (
        main(
            [
                "coarse-grain",
                str(d / "tiles.nc"),
                "--l-bin",
                "1.1",
                "--seed",
                "2",
                "--out",
                str(d / "coarse.nc"),
            ]
        )
        == 0
    )
    assert (
        main(
            [
                "potential",
                str(d / "coarse.nc"),
                "--tiles",
                str(d / "tiles.nc"),
                "--out",
                str(d / "potential.nc"),
                "--lower",
                "0.001,0.8,-20,0.5,0.05",
                "--n-q",
                "201",
            ]
        )
        == 0
    )
    return d


def test_stage_writes_the_contract(stage_files):
    ds = read_potential(stage_files / "potential.nc")
    for name, var in ds.variables.items():
        assert "units" in var.attrs, name
    assert list(ds["power"].values) == [0, 2, 4]
    assert ds.attrs["l_bin"] == 1.1 and ds.attrs["phi"] == 0.78 and ds.attrs["g_error_method"] == "bootstrap"
    C = ds["fit_covariance"].values
    np.testing.assert_allclose(C, C.T, atol=1e-12 * np.abs(C).max())
    assert np.all(np.linalg.eigvalsh(C) > -1e-10 * np.abs(C).max())
    np.testing.assert_allclose(np.sqrt(np.diag(C)), ds["fit_parameters_err"].values)
    np.testing.assert_allclose(ds["V_fit"].values, MODEL.V(ds["h"].values, *ds["fit_parameters"].values))
    ok = ds["g"].values > 0
    np.testing.assert_allclose(ds["V"].values[ok], -np.log(ds["g"].values[ok]))
    assert ds["q_min"].attrs["units"] and "WCA" in ds.attrs["fourier_core"]
    # the null model and the c2 of both models (docs/contracts.md)
    for name in ("g_null", "g_null_err", "V_null", "V_null_err", "V_excess", "V_excess_err"):
        assert ds[name].dims == ("h",), name
    both = np.isfinite(ds["V"].values) & np.isfinite(ds["V_null"].values)
    np.testing.assert_allclose(ds["V_excess"].values[both], (ds["V"] - ds["V_null"]).values[both])
    assert list(ds["model"].values) == ["lj_gauss", "lj"] and ds["c2_model"].dims == ("model",)
    chosen = list(ds["model"].values).index(ds.attrs["fit_model"])
    assert ds["c2_model"].values[chosen] == pytest.approx(float(ds["lowq_coefficients"].values[1]))
    assert ds.attrs["full_fit_status"] in ("ok", "unresolved", "at_bound", "failed")


def test_coarse_graining_removes_the_small_h_peak(stage_files):
    """Fig. 8 physics: no coarse-grained pair below l_bin, a clustered raw g peaked there."""
    ds = xr.open_dataset(stage_files / "potential.nc")
    h, g, g_raw = ds["h"].values, ds["g"].values, ds["g_raw"].values
    below = h + 0.025 <= 1.1  # bins entirely below l_bin
    assert np.all(g[below] == 0) and np.all(ds["pair_count"].values[below] == 0)
    # the synthetic clusters (Gaussian, spread 0.15 per axis) pile up at small h
    assert g_raw[h < 0.3].min() > 3
    # beyond the clusters and the coarse-graining scale both are those of uncorrelated points
    far = h > 3
    assert np.abs(np.mean(g[far]) - 1) < 4 * np.sqrt(np.mean(ds["g_err"].values[far] ** 2) / far.sum())


def test_stage_fit_failure_is_a_clear_error_and_writes_nothing(stage_files, capsys):
    out = stage_files / "fail.nc"
    argv = ["potential", str(stage_files / "coarse.nc"), "--out", str(out), "--max-evaluations", "2"]
    code = main([*argv, "--on-fit-failure", "error"])
    err = capsys.readouterr().err
    assert code == 2 and "phi=0.78 sigma=2" in err and "converge" in err
    assert not out.exists()


def test_stage_rejects_bad_options_and_files(stage_files, capsys):
    out = stage_files / "bad.nc"
    assert main(["potential", str(stage_files / "coarse.nc"), "--out", str(out), "--h-max", "5.03"]) == 2
    assert main(["potential", str(stage_files / "coarse.nc"), "--out", str(out), "--p0", "1,2"]) == 2
    ds = xr.open_dataset(stage_files / "coarse.nc").load()
    write_dataset(ds.drop_vars("point_count"), stage_files / "nocount.nc")
    assert main(["potential", str(stage_files / "nocount.nc"), "--out", str(out)]) == 2
    assert "nocount.nc" in capsys.readouterr().err and not out.exists()


def test_figures_are_written_from_the_files(stage_files):
    """Figs. 8, 9 and 11 from the stage's files, each as PNG and PDF."""
    from forcespace.plotstyle import save
    from forcespace.potential.dataset import read_coarse, read_points
    from forcespace.potential.plot import figure_coarse_graining, figure_fourier, figure_potential

    pot = read_potential(stage_files / "potential.nc")
    _, raw, lattices = read_points(stage_files / "tiles.nc")
    _, coarse, _ = read_coarse(stage_files / "coarse.nc")
    out = stage_files / "figs"
    jammed = {(0.78, 2.0)}  # drawn marked as a jammed run's final snapshot
    other = pot.copy()
    other.attrs["phi"] = 0.8
    pair = [(raw[0], coarse[0], lattices[0], pot), (raw[1], coarse[1], lattices[1], other)]
    for stem, call in (
        ("fig08", lambda: figure_coarse_graining(pair, window=(1.55, 2.1))),
        ("fig08one", lambda: figure_coarse_graining(pair[:1])),  # a grid of one phi
        ("fig08none", lambda: figure_coarse_graining([])),  # no stress where both flow
        ("fig09", lambda: figure_potential([pot], window=(1.55, 2.1))),
        ("fig11", lambda: figure_fourier([pot])),
        ("fig09j", lambda: figure_potential([pot], jammed=jammed)),
        ("fig11j", lambda: figure_fourier([pot], jammed=jammed)),
    ):
        paths = [out / f"{stem}.png", out / f"{stem}.pdf"]
        assert save(call(), paths) == paths
        assert all(p.stat().st_size > 1000 for p in paths)


def test_figs_8_9_11_panels_draw_into_the_axes_given_and_touch_no_file(stage_files, tmp_path, monkeypatch):
    """freud's habit for the potential figures: a panel draws its datasets into the Axes given and
    returns it (nine copies of a snapshot's vertices, one g* of the coarse-grained points per state,
    V*'s points up to h_max, a jammed run's transform grey and dashed); the figure functions lay out
    2 x 3, 3 per phi and 3 panels; no file is read or written."""
    import matplotlib.pyplot as plt

    from forcespace.potential.dataset import read_coarse, read_points
    from forcespace.potential.plot import (
        JAMMED,
        figure_coarse_graining,
        figure_fourier,
        figure_potential,
        plot_excess_potential,
        plot_lowq_coefficient,
        plot_pair_correlation,
        plot_potential,
        plot_potential_excess,
        plot_scaled_potential,
        plot_shifted_transforms,
        plot_transforms,
        plot_vertices,
    )

    pot = read_potential(stage_files / "potential.nc")
    _, raw, lattices = read_points(stage_files / "tiles.nc")
    _, coarse, _ = read_coarse(stage_files / "coarse.nc")
    monkeypatch.chdir(tmp_path)
    fig, panels = plt.subplots(3, 3)
    ax = panels.ravel()
    assert plot_vertices(raw[0], lattices[0], ax=ax[0]) is ax[0]
    assert len(ax[0].lines) == 9 + 1 and all(len(line.get_xdata()) == len(raw[0]) for line in ax[0].lines[:9])
    assert plot_pair_correlation([pot], ax=ax[1]) is ax[1]
    np.testing.assert_array_equal(ax[1].lines[1].get_ydata(), np.where(pot["g"] > 0, pot["g"], np.nan))
    assert plot_excess_potential([pot], ax=ax[2]) is ax[2]
    h_max = 2.0
    assert plot_potential([pot], ax=ax[3], h_max=h_max) is ax[3]
    shown = np.isfinite(pot["V"].values) & (pot["h"].values <= h_max)
    np.testing.assert_array_equal(ax[3].containers[0].lines[0].get_xdata(), pot["h"].values[shown])
    assert plot_potential_excess([pot], ax=ax[4], window=(1.55, 2.1)) is ax[4]
    assert plot_scaled_potential([pot], ax=ax[5]) is ax[5]
    jammed = {(round(float(pot.attrs["phi"]), 6), round(float(pot.attrs["sigma"]), 6))}
    assert plot_transforms([pot], ax=ax[6], jammed=jammed) is ax[6]
    assert (ax[6].lines[0].get_color(), ax[6].lines[0].get_linestyle()) == (JAMMED["color"], "--")
    assert plot_lowq_coefficient([pot], ax=ax[7]) is ax[7]
    assert plot_shifted_transforms([pot], ax=ax[8]) is ax[8]
    assert plot_vertices(raw[0], lattices[0]).figure is not fig  # no Axes given: a figure of its own
    pair = [(raw[0], coarse[0], lattices[0], pot)]
    assert len(figure_coarse_graining(pair).axes) == 6
    assert len(figure_potential([pot]).axes) == 3 and len(figure_fourier([pot]).axes) == 3
    assert list(tmp_path.iterdir()) == []
    plt.close("all")


def test_fig08_shows_two_flowing_runs_at_one_stress():
    """The highest stress at which both packing fractions flow; a configured jammed one is an error."""
    from forcespace.potential.plot import fig08_states

    pots = [xr.Dataset(attrs={"phi": p, "sigma": s}) for p in (0.76, 0.8) for s in (0.5, 2.0, 5.0)]
    jammed = {(0.8, 5.0)}
    assert fig08_states(pots, [0.76, 0.8], None, jammed) == [1, 4]
    assert fig08_states(pots, [0.76, 0.8], 0.5, jammed) == [0, 3]
    with pytest.raises(ValueError, match="phi = 0.8, sigma = 5 jammed"):
        fig08_states(pots, [0.76, 0.8], 5.0, jammed)
    assert fig08_states(pots, [0.76, 0.8], None, {(0.8, s) for s in (0.5, 2.0, 5.0)}) == []
    assert fig08_states(pots, [0.8], None, jammed) == [4]  # a grid of one packing fraction


def test_jammed_states_from_the_flow_curve():
    from forcespace.potential.plot import jammed_states

    fc = xr.Dataset(
        {"phi": ("state", [0.8, 0.8]), "sigma": ("state", [2.0, 5.0]), "run_state": ("state", [0, 1])}
    )
    assert jammed_states(fc) == {(0.8, 5.0)} and jammed_states(None) == set()


def test_null_model_of_uniform_points_is_their_own_v(tmp_path):
    """Uniform vertices in: V* - V*_null is consistent with 0 bin by bin (its paired bootstrap error
    covers the scatter: mean z^2 within 4 standard errors of 1 for independent bins, and the mean z
    within 4 / sqrt(bins)), while both g* and g*_null carry the peak just above l_bin that random
    sequential selection makes by itself (400 points per cell of area 38.5 reach its saturation)."""
    from tests.support.tiles import make_tiles

    make_tiles(tmp_path / "tiles.nc", n_snapshots=30, seed=5, n_clusters=400, per_cluster=1, spread=0.0)
    assert main(["coarse-grain", str(tmp_path / "tiles.nc"), "--out", str(tmp_path / "coarse.nc")]) == 0
    out = tmp_path / "potential.nc"
    assert main(["potential", str(tmp_path / "coarse.nc"), "--out", str(out)]) == 0
    ds = read_potential(out)
    h = ds["h"].values
    sel = (h > 1.2) & (h < 3.0) & np.isfinite(ds["V_excess"].values)
    z = ds["V_excess"].values[sel] / ds["V_excess_err"].values[sel]
    assert abs(z.mean()) < 4 / np.sqrt(z.size)
    assert abs(np.mean(z**2) - 1) < 4 * np.sqrt(2 / z.size)
    peak = (h > 1.1) & (h < 1.4)
    for name in ("g", "g_null"):
        assert np.max(ds[name].values[peak] - 3 * ds[f"{name}_err"].values[peak]) > 1, name
    assert ds.attrs["mean_points_null"] == pytest.approx(ds.attrs["mean_points"], rel=0.1)


# --------------------------------------------------------------------------- real data


@pytest.fixture(scope="module")
def lfdem_chain(lfdem_sim, lfdem_tiles):
    """LF_DEM sample (N = 500, phi = 0.78, sigma = 2) -> sim.nc -> tiles.nc (conftest) -> coarse.nc ->
    potential.nc, in the folder of the shared sim.nc and tiles.nc."""
    d = lfdem_sim.parent
    assert main(["coarse-grain", str(lfdem_tiles), "--out", str(d / "coarse.nc")]) == 0
    assert main(["potential", str(d / "coarse.nc"), "--out", str(d / "potential.nc")]) == 0
    return d


def test_lfdem_coarse_graining_invariants(lfdem_chain):
    from forcespace.potential.dataset import read_coarse, read_points
    from tests.support.tiles import periodic_distances

    _, raw, lattices = read_points(lfdem_chain / "tiles.nc")
    ds, coarse, _ = read_coarse(lfdem_chain / "coarse.nc")
    offsets = np.cumsum([0, *ds["point_count"].values])
    for k, (pts, lat) in enumerate(zip(raw, lattices, strict=True)):
        src = ds["source_vertex"].values[offsets[k] : offsets[k + 1]]
        dropped = np.setdiff1d(np.arange(len(pts)), src)
        d_kk = periodic_distances(pts[src], pts[src], lat)
        np.fill_diagonal(d_kk, np.inf)
        assert d_kk.min() >= 1.1
        assert periodic_distances(pts[dropped], pts[src], lat).min(axis=1).max() < 1.1


def test_lfdem_raw_vertices_cluster_and_coarse_graining_removes_it(lfdem_chain):
    """The paper's Fig. 8: all vertices cluster at h -> 0 (drag-force clusters): in every snapshot
    the pairs closer than 0.05 h* exceed the ideal-gas count by over 5 Poisson standard
    deviations; the coarse-grained g* has no pair below l_bin; both tend to 1 at large h (the
    snapshot-to-snapshot scatter of the peak is large, so the pooled g_raw(0) has a large error)."""
    from forcespace.potential.correlation import cell_area, ideal_pairs, pair_histogram
    from forcespace.potential.dataset import read_points

    _, raw, lattices = read_points(lfdem_chain / "tiles.nc")
    for pts, lat in zip(raw, lattices, strict=True):
        close = pair_histogram(pts, lat, 0.05, 1)[0]
        ideal = ideal_pairs(len(pts), cell_area(lat), [0.0, 0.05])[0]
        assert close - ideal > 5 * np.sqrt(ideal)
    ds = read_potential(lfdem_chain / "potential.nc")
    h = ds["h"].values
    assert ds["g_raw"].values[0] > 1
    assert np.all(ds["pair_count"].values[h + 0.025 <= 1.1] == 0)
    far = h > 3
    for name in ("g", "g_raw"):
        g, e = ds[name].values[far], ds[f"{name}_err"].values[far]
        assert abs(np.mean(g) - 1) < 4 * np.sqrt(np.sum(e**2)) / far.sum()
    # the model's parameters have finite errors (the well-only model leaves h0 and w undefined)
    defined = 2 if ds.attrs["fit_model"] == "lj" else 5
    assert np.all(np.isfinite(ds["fit_parameters_err"].values[:defined]))


def test_fit_failure_note_keeps_g_and_says_why(stage_files):
    """--on-fit-failure note: g* and V* kept, fit values NaN, fit_status names the reason; a file
    whose fit is NaN but claims status 'ok' breaks the contract."""
    out = stage_files / "noted.nc"
    argv = ["potential", str(stage_files / "coarse.nc"), "--out", str(out), "--max-evaluations", "2"]
    assert main([*argv, "--on-fit-failure", "note"]) == 0
    ds = read_potential(out)
    assert ds.attrs["fit_status"] == "failed" and "phi=0.78 sigma=2" in ds.attrs["fit_status_reason"]
    assert np.all(np.isnan(ds["fit_parameters"].values)) and np.all(np.isnan(ds["V_q"].values))
    good = read_potential(stage_files / "potential.nc")
    np.testing.assert_array_equal(ds["g"].values, good["g"].values)
    bad = ds.copy()
    bad.attrs["fit_status"] = "ok"
    write_dataset(bad, stage_files / "lying.nc")
    with pytest.raises(ContractError, match="lying.nc.*fit_parameters.*non-finite"):
        read_potential(stage_files / "lying.nc")


def test_the_figures_group_a_step_up_runs_round_off_phi_with_its_packing_fraction():
    import xarray as xr

    from forcespace.potential.plot import _by_phi

    runs = [
        xr.Dataset(attrs={"phi": phi, "sigma": s})
        for phi, s in ((0.7899999999999999, 2), (0.79, 0.5), (0.8, 1))
    ]
    phis, groups = _by_phi(runs)
    assert phis == [0.79, 0.8]
    assert [d.attrs["sigma"] for d in groups[0.79]] == [0.5, 2]
