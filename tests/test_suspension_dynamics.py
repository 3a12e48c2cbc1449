"""Dynamics of the 2D LF-DEM simulator: balance, stress control, Lees-Edwards, contacts, hard cases."""

import io
import math

import numpy as np
import pytest

from forcespace.simulate import evaluate_configuration
from forcespace.simulate.dataset import read_sim, snapshot
from forcespace.simulate.integrator import System, Timers
from forcespace.simulate.params import IntegratorParameters, ModelParameters, RunParameters
from forcespace.simulate.resistance import assemble
from forcespace.simulate.run import SimulationError, simulate
from forcespace.simulate.solver import cholmod_available

SOLVERS = ["superlu"] + (["cholmod"] if cholmod_available() else [])


def _run(tmp_path=None, **kw):
    integ = kw.pop("integrator", {})
    p = RunParameters(
        **{
            "n": 150,
            "strain": 0.05,
            "transient_strain": 0.0,
            "sample_interval": 0.005,
            "snapshot_interval": 0.01,
            **kw,
        },
        integrator=IntegratorParameters(**integ),
    )
    out = None if tmp_path is None else tmp_path / "sim.nc"
    return simulate(p, out=out, progress=io.StringIO()), out


@pytest.fixture(scope="module", params=SOLVERS)
def dense_run(request, tmp_path_factory):
    """phi = 0.8, sigma = 10: frictional contacts form within a few percent strain."""
    ds, out = _run(
        tmp_path_factory.mktemp(request.param),
        phi=0.8,
        sigma=10.0,
        strain=0.06,
        integrator={"solver": request.param},
    )
    return ds, out


def test_sim_file_contract_balance_and_stress_control(dense_run):
    ds, out = dense_run
    ds = read_sim(out)  # the written file passes the contract reader
    assert ds.attrs["solver"] in SOLVERS
    # stress control: the measured shear stress is the imposed one in every sample
    assert np.allclose(ds["stress_xy"].values, 10.0, rtol=1e-10, atol=0)
    parts = ds["stress_xy_hydro"] + ds["stress_xy_repulsive"] + ds["stress_xy_contact"]
    assert np.allclose(parts.values, ds["stress_xy"].values, rtol=1e-12)
    assert ds.sizes["snapshot"] >= 5
    n_contacts = 0
    for k in range(ds.sizes["snapshot"]):
        s = snapshot(ds, k)
        scale = np.abs(s.pair_force).max()
        # body force + pair forces = 0 to solver tolerance (double precision direct solve)
        assert np.abs(s.force_balance_residual()).max() < 1e-9 * scale
        # Coulomb: |F_t| <= mu F_n for every contact, equality when sliding
        c = s.contact_state > 0
        n_contacts += c.sum()
        nrm = s.separation / np.linalg.norm(s.separation, axis=1)[:, None]
        fc = s.force_contact
        fn = -(fc * nrm).sum(axis=1)
        ft = np.abs(fc[:, 0] * -nrm[:, 1] + fc[:, 1] * nrm[:, 0])
        assert np.all(fn[c] > 0) and np.all(ft[c] <= 1.0 * fn[c] * (1 + 1e-12))
        sl = s.contact_state == 2
        assert np.allclose(ft[sl], fn[sl], rtol=1e-9)
        assert np.all(fc[~c] == 0)
        assert np.all(s.gap[c] < 0) and np.all(s.gap[~c] >= 0)
    assert n_contacts > 0  # the test exercised contacts


def test_linear_solve_residual_both_backends():
    """Force and torque balance of every particle = residual of R V = F, below solver tolerance;
    the two backends give the same velocities."""
    from forcespace.simulate.initial import random_configuration

    radius, box, pos = random_configuration(150, 0.78, seed=2)
    out = {}
    for name in SOLVERS:
        model, integ = ModelParameters(), IntegratorParameters(solver=name)
        system = System(radius, box, 2.0, model, integ)
        spring = system.rebuild(pos, 0.0)
        ev = system.evaluate(pos, 0.0, spring)
        vals, rhs = assemble(
            pos,
            system.radius,
            system.pi,
            system.pj,
            system.coef,
            box[0],
            box[1],
            0.0,
            model.lub_regularization,
            model.lub_max_gap,
            model.lub_shift,
            True,
            model.repulsion_length,
            True,
            spring,
            system.kn,
            system.kt,
            model.mu,
            0.0,
            np.zeros(system.pi.size),
        )[:2]
        R = system.pattern.matrix(vals)
        res = R @ ev.solutions - rhs
        assert np.abs(res).max() < 1e-10 * np.abs(rhs).max()
        out[name] = ev
    if len(out) == 2:
        a, b = out["superlu"], out["cholmod"]
        assert a.shear_rate == pytest.approx(b.shear_rate, rel=1e-10)
        assert np.allclose(a.velocity, b.velocity, rtol=0, atol=1e-10 * np.abs(a.velocity).max())


def _pair_config(shift, across, gap=0.05, angle=0.4):
    radius = np.array([1.0, 1.4, 1.0])
    box = np.array([30.0, 30.0])
    d = (2.4 + gap) * np.array([math.cos(angle), math.sin(angle)])
    if across:  # i just below the top edge, j's image above it
        ri = np.array([12.0, 29.5])
        rj = ri + d - np.array([shift, 30.0])
    else:
        ri = np.array([12.0, 14.0])
        rj = ri + d
    far = np.array([2.0, 7.0 if across else 22.0])
    pos = np.array([ri, rj, far])
    pos[:, 0] %= box[0]
    return radius, box, pos


@pytest.mark.parametrize("strain", [0.3, 1234.567])
def test_lees_edwards_pair_across_boundary_equals_inside(strain):
    """A pair straddling the Lees-Edwards boundary (after `strain` box lengths) feels exactly what
    the same pair feels inside the box: velocities, shear rate, stresses."""
    box_l = 30.0
    shift = math.fmod(strain * box_l, box_l)
    inside = evaluate_configuration(*_pair_config(shift, False), shift, 2.0)
    across = evaluate_configuration(*_pair_config(shift, True), shift, 2.0)
    assert across["shear_rate"] == pytest.approx(inside["shear_rate"], rel=1e-11)
    assert np.allclose(across["velocity"], inside["velocity"], atol=1e-12)
    for part in ("stress_hydro", "stress_repulsive"):
        assert np.allclose(across[part], inside[part], atol=1e-12)
    # and it stays so over steps
    states, systems = [], []
    for is_across in (False, True):
        radius, box, pos = _pair_config(shift, is_across)
        system = System(radius, box, 2.0, ModelParameters(), IntegratorParameters())
        st = {"pos": pos, "shift": shift, "strain": 0.0, "time": 0.0, "spring": system.rebuild(pos, shift)}
        for _ in range(20):
            system.step(st)
        systems.append(system)
        states.append(st)
    g = [systems[k].evaluate(states[k]["pos"], states[k]["shift"], states[k]["spring"]).gap for k in (0, 1)]
    assert g[0][0] == pytest.approx(g[1][0], abs=1e-10)


@pytest.mark.parametrize("gap", [0.0, -0.02])
def test_two_particles_touching_and_overlapping(gap):
    radius, box, pos = _pair_config(0.0, False, gap=gap)
    model = ModelParameters()
    res = evaluate_configuration(radius, box, pos, 0.0, 2.0, model)
    ev = res["evaluation"]
    k = 0  # pair (0, 1)
    assert ev.gap[k] == pytest.approx(gap, abs=1e-12)
    # repulsion held at its contact value a_i a_j / (a_i + a_j)
    assert ev.frep[k] == pytest.approx(1.4 / 2.4, rel=1e-12)
    # lubrication at contact values: squeeze 1/delta, log(1/delta)
    assert ev.sq[k] == pytest.approx(1 / model.lub_regularization, rel=1e-12)
    assert ev.lg[k] == pytest.approx(math.log(1 / model.lub_regularization), rel=1e-12)
    if gap < 0:
        assert ev.state[k] == 1
        assert ev.fn[k] == pytest.approx(200 * 2.0 * 1.2 * 0.02, rel=1e-12)  # kn abar overlap
    else:
        assert ev.state[k] == 0 and ev.fn[k] == 0
    assert np.all(np.isfinite(res["velocity"])) and np.isfinite(res["shear_rate"])
    system = res["system"]
    st = {"pos": pos.copy(), "shift": 0.0, "strain": 0.0, "time": 0.0, "spring": ev.spring}
    for _ in range(50):
        system.step(st)
    after = system.evaluate(st["pos"], st["shift"], st["spring"])
    assert np.all(np.isfinite(st["pos"]))
    assert after.gap[0] > -0.03  # spring and repulsion push the pair apart, no runaway


def test_sigma_small_has_no_contacts(tmp_path):
    ds, _ = _run(tmp_path, phi=0.78, sigma=0.1, strain=0.05)
    assert float(ds["max_overlap"].max()) == 0.0
    assert float(ds["frictional_fraction"].max()) == 0.0
    assert np.all(ds["contact_state"].values == 0)


def test_dense_high_stress_ends_cleanly():
    """phi = 0.82, sigma = 100: ends on its budget, flagged or flowing, never NaN."""
    ds, _ = _run(None, n=120, phi=0.82, sigma=100.0, strain=0.5, integrator={"max_steps": 150})
    assert ds.attrs["jammed"] == int(ds.attrs["stop_reason"] == "shear rate collapsed")
    assert ds.attrs["truncated"] == int(ds.attrs["stop_reason"] == "step budget")
    assert ds.attrs["stop_reason"] in ("strain", "step budget", "shear rate collapsed")
    for name in ("shear_rate", "stress_xy", "viscosity", "max_overlap"):
        assert np.all(np.isfinite(ds[name].values)), name
    assert float(ds["max_overlap"].max()) < 0.1


def test_jammed_on_collapse_truncated_on_budget():
    # a freely flowing run stopped by its step budget is truncated, not jammed
    ds, _ = _run(None, phi=0.78, sigma=2.0, strain=1.0, integrator={"max_steps": 20})
    assert ds.attrs["stop_reason"] == "step budget"
    assert ds.attrs["jammed"] == 0 and ds.attrs["truncated"] == 1
    assert float(ds["shear_rate"].values[-1]) > 0
    # the same on a wall-time budget (a safety net that fires at once): truncated, said in the log
    log = io.StringIO()
    p = RunParameters(n=150, phi=0.78, sigma=2.0, strain=1.0, max_wall_minutes=1e-6)
    ds = simulate(p, progress=log)
    assert ds.attrs["stop_reason"] == "wall-time budget"
    assert ds.attrs["jammed"] == 0 and ds.attrs["truncated"] == 1
    assert "TRUNCATED (not jammed)" in log.getvalue()
    # stopped before the transient ended: the final state is kept as the one snapshot, and flagged
    ds, _ = _run(None, phi=0.78, sigma=2.0, strain=1.0, transient_strain=0.5, integrator={"max_steps": 20})
    assert ds.sizes["snapshot"] == 1 and ds.attrs["snapshot_before_transient"] == 1
    # an absurd jamming threshold (eta_r > 1.5, the schema's range asks > 1; eta_r ~ 100 here) must
    # fire the collapse criterion
    ds, _ = _run(
        None,
        phi=0.78,
        sigma=2.0,
        strain=1.0,
        integrator={"jam_viscosity": 1.5, "jam_window": 5, "jam_time": 0.01},
    )
    assert ds.attrs["jammed"] == 1 and ds.attrs["stop_reason"] == "shear rate collapsed"
    assert ds.attrs["truncated"] == 0


def test_reproducible_from_seed():
    a, _ = _run(None, seed=5, strain=0.02)
    b, _ = _run(None, seed=5, strain=0.02)
    c, _ = _run(None, seed=6, strain=0.02)
    for name in ("shear_rate", "stress_xy_repulsive", "position"):
        assert np.array_equal(a[name].values, b[name].values), name
    assert not np.array_equal(a["position"].values[0], c["position"].values[0])


def test_blowup_names_step_strain_and_pair():
    with pytest.raises(SimulationError, match=r"step \d+, strain .*particles \d+ and \d+"):
        _run(None, phi=0.8, sigma=10.0, strain=0.05, integrator={"blowup_overlap": 1e-6})


def test_timers_cover_phases():
    tm = Timers()
    p = RunParameters(n=150, strain=0.01, transient_strain=0.0, snapshot_interval=0.005)
    simulate(p, timers=tm, progress=io.StringIO())
    assert tm.steps > 0 and tm.evaluations >= tm.steps
    assert all(tm[k] >= 0 for k in ("neighbour", "assembly", "factorization", "solve", "contacts", "output"))
    assert tm["factorization"] > 0
