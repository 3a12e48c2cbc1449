"""Honest run states and fit statuses (docs/contracts.md "Run states", "Fit status").

A run stopped by a wall-time or step budget is truncated, never jammed, through the flow curve, the
mean-field fit and the state diagram; a run whose shear rate collapsed is jammed. Fits say when they
are not resolved: a parameter at a bound, an error larger than its value, or a bump that is not
significant (then the well-only model is the result)."""

import io
import math

import numpy as np
import pytest

from forcespace import fitstatus
from forcespace.io import write_dataset
from forcespace.plotstyle import save
from forcespace.potential.fit import MODEL_FULL, MODEL_WELL, fit_lj_gauss, select_model
from forcespace.potential.model import MODEL
from forcespace.potential.plot import figure_potential
from forcespace.rheology import meanfield as mf
from forcespace.rheology.dataset import build_flowcurve_dataset
from forcespace.rheology.flowcurve import RUN_STATES
from forcespace.rheology.plot import plot_flow_curve, plot_flow_state_diagram
from forcespace.rheology.statediagram import beta_status, build_meanfield_dataset
from forcespace.rheology.synthetic import synthetic_sim
from forcespace.simulate.dataset import run_flags
from forcespace.simulate.params import IntegratorParameters, RunParameters
from forcespace.simulate.run import simulate
from forcespace.simulate.solver import cholmod_available

TRUE = np.array([0.78, 0.102, 0.173, 0.84, 0.79])
PHI, SIGMA = [0.74, 0.76, 0.78], [0.5, 1, 2, 5, 10]


def _state(ds, phi, sigma, name):
    k = int(np.flatnonzero((ds["phi"].values == phi) & (ds["sigma"].values == sigma))[0])
    return ds[name].values[k]


@pytest.fixture(scope="module")
def grid(tmp_path_factory):
    """A flowing mean-field grid in which (0.78, 5) stopped on its wall budget with enough strain,
    (0.76, 10) on its step budget with too little, and (0.74, 10) jammed."""
    root = tmp_path_factory.mktemp("states")
    paths = []
    for i, phi in enumerate(PHI):
        for j, sigma in enumerate(SIGMA):
            eta = float(mf.viscosity(phi, sigma, TRUE))
            kw = {"seed": 10 * i + j}
            if (phi, sigma) == (0.78, 5):
                kw["stop_reason"] = "wall-time budget"
            if (phi, sigma) == (0.76, 10):
                kw.update(stop_reason="step budget", n_samples=106)  # ~6 samples after the transient
            if (phi, sigma) == (0.74, 10):
                kw["jammed"] = True
            ds = synthetic_sim(phi, sigma, eta, **kw)
            paths.append(write_dataset(ds, root / f"phi{phi}_sigma{sigma}.nc"))
    fc = build_flowcurve_dataset(paths, transient_strain=1.0)
    return fc, build_meanfield_dataset(fc), root


def test_truncated_is_not_jammed_through_flow_curve_and_state_diagram(grid):
    fc, mfd, _ = grid
    state = dict(enumerate(RUN_STATES))
    assert state[_state(fc, 0.78, 5, "run_state")] == "truncated"
    assert _state(fc, 0.78, 5, "jammed") == 0
    assert state[_state(fc, 0.76, 10, "run_state")] == "too_few_samples"
    assert _state(fc, 0.76, 10, "jammed") == 0 and _state(fc, 0.76, 10, "status") & 8
    assert state[_state(fc, 0.74, 10, "run_state")] == "jammed"
    assert state[_state(fc, 0.74, 1, "run_state")] == "flowing"
    # the long truncated run is fitted with its own strain; the short one is excluded, never jammed
    assert _state(mfd, 0.78, 5, "used_in_fit") == 1
    assert _state(mfd, 0.78, 5, "flow_state") in (0, 1)
    assert _state(mfd, 0.76, 10, "flow_state") == 3  # excluded
    assert "truncated: step budget" in _state(mfd, 0.76, 10, "exclusion_reason")
    assert _state(mfd, 0.74, 10, "flow_state") == 2
    assert mfd.attrs["fit_status"] == "ok", mfd.attrs["fit_status_reason"]


def test_figures_draw_truncated_and_non_ok(grid, tmp_path):
    fc, mfd, _ = grid
    assert save(plot_flow_curve(fc, mfd).figure, [tmp_path / "f1.png"])
    assert save(plot_flow_state_diagram(mfd).figure, [tmp_path / "f2.png"])
    bad = mfd.copy()
    bad.attrs.update(fit_status="at_bound", fit_status_reason="parameters at a bound of the fit: alpha_0")
    ax = plot_flow_curve(fc, bad)
    assert any(t.get_text().startswith("mean-field fit at_bound: parameters at a bound") for t in ax.texts)
    assert save(ax.figure, [tmp_path / "f1b.png"])


def test_sim1_files_that_called_a_budget_stop_jammed_read_as_truncated():
    assert run_flags({"jammed": 1, "stop_reason": "wall-time budget"}) == (False, True)
    assert run_flags({"jammed": 1, "stop_reason": "shear rate collapsed"}) == (True, False)
    assert run_flags({"jammed": 0, "truncated": 1, "stop_reason": "step budget"}) == (False, True)


@pytest.mark.parametrize("jam_time", [20.0, 200.0])
def test_a_run_that_really_jams_is_jammed(jam_time):
    """phi = 0.82, above frictional jamming, at sigma = 10 with frictional contacts: the shear rate
    collapses and the run stops jammed, not truncated (its step budget is far away). The jammed
    network's step is tau_n / 2 = 0.06 (method ab2): 400 steps span jam_time = 20, but 200 only
    with slots of several steps (the ring of one step per slot never spanned it, and such a run
    ran on to its budget)."""
    p = RunParameters(
        n=100,
        phi=0.82,
        sigma=10.0,
        strain=2.0,
        transient_strain=0.0,
        integrator=IntegratorParameters(max_steps=20000, jam_window=400, jam_time=jam_time),
    )
    ds = simulate(p, progress=io.StringIO())
    assert ds.attrs["stop_reason"] == "shear rate collapsed", ds.attrs["stop_reason"]
    assert ds.attrs["jammed"] == 1 and ds.attrs["truncated"] == 0
    assert ds.attrs["final_time"] > jam_time


@pytest.mark.skipif(not cholmod_available(), reason="needs CHOLMOD (scikit-sparse) for the comparison")
def test_solver_independence_of_the_labels(tmp_path):
    """The same small grid with CHOLMOD and with SuperLU gives the same run states and flow states."""
    labels = {}
    for solver in ("cholmod", "superlu"):
        paths = []
        for phi in (0.76, 0.8):
            for sigma in (0.5, 5.0):
                p = RunParameters(
                    n=64,
                    phi=phi,
                    sigma=sigma,
                    strain=0.6,
                    transient_strain=0.2,
                    snapshot_interval=0.2,
                    integrator=IntegratorParameters(solver=solver),
                )
                out = tmp_path / solver / f"phi{phi}_sigma{sigma}.nc"
                out.parent.mkdir(exist_ok=True)
                simulate(p, out=out, progress=io.StringIO())
                paths.append(out)
        fc = build_flowcurve_dataset(paths, transient_strain=0.2)
        labels[solver] = (list(fc["run_state"].values), list(fc["jammed"].values))
    assert labels["cholmod"] == labels["superlu"]


# --------------------------------------------------------------------------- fits

H = np.linspace(1.1, 4.0, 59)
WELL = (1.2, 1.0)  # eps, s


def _noisy(V, seed, err=0.02):
    rng = np.random.default_rng(seed)
    e = np.full(V.shape, err)
    return V + rng.normal(0, err, V.shape), e


def _fit(V, e, lower=(1e-3, 0.5, -20, 0.5, 0.05), upper=(50, 5, 20, 8, 3)):
    full = fit_lj_gauss(
        H, V, e, [1.0, 1.0, 0.5, 2.0, 0.3], (lower, upper), 1.1, 4.0, h0_starts=(1.5, 2.5, 3.5)
    )
    return select_model(full, 11.34)


def test_potential_without_bump_gives_the_well_only_model_ok():
    V, e = _noisy(MODEL.V(H, *WELL, 0.0, np.nan, np.nan), seed=1)
    fit, model, status, reason, significance = _fit(V, e)
    assert model == MODEL_WELL and status == fitstatus.OK, reason
    assert fit.params[2] == 0 and np.isnan(fit.params[3]) and np.isnan(fit.params[4])
    # the well is recovered within a few of its errors (a linearised fit: 4 sigma)
    assert abs(fit.params[0] - WELL[0]) < 4 * fit.errors[0]
    assert significance < 11.34


def test_potential_with_a_clear_bump_keeps_it():
    V, e = _noisy(MODEL.V(H, *WELL, 0.6, 2.0, 0.25), seed=2)
    fit, model, status, reason, _ = _fit(V, e)
    assert model == MODEL_FULL and status == fitstatus.OK, reason
    assert abs(fit.params[2] - 0.6) < 4 * fit.errors[2]


def test_potential_bump_at_a_bound_is_not_ok_and_names_it():
    """A bump centred at 3.0 with h0 bounded above at 2.4: the optimum sits on the bound."""
    V, e = _noisy(MODEL.V(H, *WELL, 0.8, 3.0, 0.3), seed=3)
    fit, model, status, reason, _ = _fit(V, e, upper=(50, 5, 20, 2.4, 3))
    assert model == MODEL_FULL
    assert status == fitstatus.AT_BOUND and "h0" in reason


def test_potential_figure_draws_well_only_and_non_ok(tmp_path):
    import xarray as xr

    rows = []
    for k, (model, status) in enumerate(((MODEL_WELL, "ok"), (MODEL_FULL, "at_bound"))):
        V = MODEL.V(H, *WELL, 0.0 if model == MODEL_WELL else 0.5, 2.0, 0.3)
        p = [*WELL, 0.0, np.nan, np.nan] if model == MODEL_WELL else [*WELL, 0.5, 2.0, 0.3]
        ds = xr.Dataset(
            {
                "V": ("h", V),
                "V_err": ("h", np.full(H.size, 0.02)),
                "V_fit": ("h", V),
                "fit_parameters": ("parameter", p),
                "fit_parameters_err": ("parameter", [0.1, 0.01, 0.0, np.nan, np.nan]),
                "V_scaled": ("x", MODEL.V(np.linspace(0.9, 4, 20), *p) / WELL[0]),
            },
            coords={"h": H, "x": np.linspace(0.9, 4, 20)},
            attrs={
                "phi": 0.8,
                "sigma": float(k + 1),
                "fit_h_min": 1.1,
                "fit_h_max": 4.0,
                "fit_model": model,
                "fit_status": status,
                "fit_status_reason": "parameters at a bound of the fit: h0",
            },
        )
        rows.append(ds)
    fig = figure_potential(rows)
    left, _, right = fig.axes
    fits = [line.get_linestyle() for line in left.lines if line.get_zorder() == 5]  # the fits
    assert fits == ["-", ":"]  # a fit that is not ok dotted
    labels = right.get_legend_handles_labels()[1]
    assert "well only" in labels[0] and labels[1] == "$\\sigma/\\sigma_0$=2: fit at_bound (h0)"
    assert save(fig, [tmp_path / "f9.png"])


def test_fit_status_rules():
    assert fitstatus.fit_status(["a", "b"], [1.0, 2.0], [0.1, 0.5]) == ("ok", "")
    status, reason = fitstatus.fit_status(["A", "h0"], [-8.99, 8.0], [1305.0, 0.1], at_bound=["h0"])
    assert status == "at_bound" and "h0" in reason
    status, reason = fitstatus.fit_status(["A"], [-8.99], [1305.0])
    assert status == "unresolved" and "A = -8.99" in reason
    assert fitstatus.fit_status(["c2"], [math.nan], [0.1])[0] == "unresolved"
    assert beta_status(1.2, 0.1, 3) == ("ok", "")
    assert beta_status(0.05, 0.2, 3)[0] == "unresolved"
    assert beta_status(math.nan, math.nan, 1)[0] == "failed"


def test_a_run_slowed_by_a_concurrent_load_is_the_same_run():
    """Without a budget firing, a run's result depends on nothing but its parameters: the same run
    with a CPU hog beside it gives the same time series bit for bit, and the same state."""
    import multiprocessing as mp

    p = RunParameters(n=64, phi=0.8, sigma=5.0, strain=0.3, transient_strain=0.1, snapshot_interval=0.1)
    quiet = simulate(p, progress=io.StringIO())
    hog = mp.get_context("spawn").Process(target=_spin, daemon=True)
    hog.start()
    try:
        loaded = simulate(p, progress=io.StringIO())
    finally:
        hog.terminate()
    for name in ("strain", "time", "shear_rate", "viscosity"):
        np.testing.assert_array_equal(quiet[name].values, loaded[name].values)
    assert (quiet.attrs["jammed"], quiet.attrs["truncated"]) == (
        loaded.attrs["jammed"],
        loaded.attrs["truncated"],
    )


def _spin():
    while True:
        pass
