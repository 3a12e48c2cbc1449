"""The time step's error: it shrinks with the step, and the second-order positions of ab2 beat
Euler's at the same step (docs/physics.md "Time stepping")."""

from dataclasses import replace

import numpy as np
import pytest

from forcespace.simulate.params import IntegratorParameters
from forcespace.simulate.trajectory import Trajectory, random_state

PHI, SIGMA, WINDOW = 0.6, 1.0, 0.1
#: a quarter of the default step and a 16th: steps small enough for the orders to show here (at
#: the default step ab2's error, 4e-4, is at the floor the contact events set)
METHODS, STEPS = ("implicit", "ab2"), (0.25, 0.0625)


def _integrator(method, s):
    """The default step scaled by s (gap_fraction never above the default's)."""
    d = IntegratorParameters()
    return replace(d, method=method, disp_max=d.disp_max * s, gap_fraction=d.gap_fraction * min(s, 1.0))


@pytest.fixture(scope="module")
def errors():
    """Relative error of eta_r over a 0.1 strain window against ab2 with a 128x smaller step, from
    six flowing states (N = 100, phi = 0.6, sigma = 1, seeds 1-6 after 0.1 strain, springs and
    all): {(method, s): array over the states}. One state's error mixes the step's error with the
    trajectory's sensitivity; the RMS over states is the step's."""
    out = {(m, s): [] for m in METHODS for s in STEPS}
    for seed in range(1, 7):
        state = (
            Trajectory(random_state(100, PHI, seed), SIGMA, IntegratorParameters()).run_to(0.1).state_now()
        )
        ref = Trajectory(state, SIGMA, _integrator("ab2", 1 / 128)).run_to(WINDOW).viscosity(WINDOW)
        for m, s in out:
            out[m, s].append(
                Trajectory(state, SIGMA, _integrator(m, s)).run_to(WINDOW).viscosity(WINDOW) / ref - 1
            )
    return {k: np.sqrt(np.mean(np.square(v))) for k, v in out.items()}


def test_error_shrinks_with_the_step(errors):
    """Two halvings of the step cut the RMS error by more than 2 for both methods (a first-order
    method's 4, less slack for the non-smooth contact events). Measured: 3.3 and 3.1."""
    for m in METHODS:
        assert errors[m, 0.0625] < errors[m, 0.25] / 2, (m, errors)


def test_ab2_positions_beat_euler_positions(errors):
    """At the same step, ab2's RMS error is below half of Euler positions' (second order against
    first; measured: 1/8)."""
    assert errors["ab2", 0.25] < errors["implicit", 0.25] / 2, errors


def test_ab2_resumes_bit_for_bit(tmp_path):
    """An ab2 checkpoint carries the previous step's rates: stopped after 15 steps and resumed, the
    run ends equal, value for value, to an uninterrupted one (an Euler first step after the resume
    would not)."""
    import io

    import xarray as xr

    from forcespace.simulate.params import RunParameters
    from forcespace.simulate.run import simulate

    def params():
        integ = IntegratorParameters(method="ab2")
        return RunParameters(n=100, phi=0.78, strain=0.3, transient_strain=0.1, snapshot_interval=0.1,
                             checkpoint_minutes=1e-9, integrator=integ)  # fmt: skip

    ref = simulate(params(), progress=io.StringIO())
    ckpt = tmp_path / "c.nc"
    simulate(params(), checkpoint=ckpt, stop_after_steps=15, progress=io.StringIO())
    with xr.open_dataset(ckpt) as c:
        assert 0 < c.attrs["ckpt_strain"] < 0.3 and c.attrs["ckpt_previous_dt"] > 0
    log = io.StringIO()
    resumed = simulate(params(), checkpoint=ckpt, resume=True, progress=log)
    assert "resuming" in log.getvalue()
    for name in ref.data_vars:
        assert np.array_equal(ref[name].values, resumed[name].values), name


def test_step_limit_names_the_smallest_bound():
    """`System.step_limit` names the bound that set each step (benchmarks/step_limits.py): the
    step equals that bound (or twice the step before, for "doubling"), and no bound is smaller."""
    traj = Trajectory(random_state(100, 0.78, 2), 2.0, IntegratorParameters())
    st, sy = traj.state, traj.system
    previous = None
    for _ in range(40):
        t0 = st["time"]
        traj.run_to(np.nextafter(st["strain"], np.inf))
        dt, limit, bounds = st["time"] - t0, sy.step_limit, sy.step_bounds
        assert limit in ("disp_max", "gap", "tau_n", "doubling", "dt_max"), limit
        assert dt <= min(bounds.values()) * (1 + 1e-12)
        if limit == "doubling":
            assert dt == pytest.approx(2 * previous, rel=1e-12)
        elif limit != "dt_max":
            assert dt == pytest.approx(bounds[limit], rel=1e-12)
        previous = dt


def test_tau_fraction_scales_the_normal_spring_bound():
    """The tau_n bound is tau_fraction times the stiffest contact's relaxation time: for ab2 the
    default is half of it, so tau_fraction 0.25 halves the bound from the same state, and 1 (the
    other methods' default) doubles it; a value outside (0, 2] is refused, naming the key."""
    from forcespace.errors import UserError

    traj = Trajectory(random_state(100, 0.8, 5), 5.0, IntegratorParameters()).run_to(0.05)
    sy, st = traj.system, traj.state
    ev = sy.evaluate(st["pos"], st["shift"], st["spring"])
    bound = {}
    for fraction in (None, 0.25, 1.0):  # the bounds of one evaluation under each fraction
        sy.integ = replace(IntegratorParameters(), tau_fraction=fraction)
        sy.time_step(ev)
        bound[fraction] = sy.dt_bounds["tau_n"]
    assert np.isfinite(bound[None])  # the state has contacts, so the test can tell the fractions
    assert bound[0.25] == pytest.approx(0.5 * bound[None], rel=1e-12)
    assert bound[1.0] == pytest.approx(2.0 * bound[None], rel=1e-12)
    for bad in (0.0, -1.0, 3.0):
        with pytest.raises(UserError, match="tau_fraction"):
            replace(IntegratorParameters(), tau_fraction=bad).validate()


@pytest.mark.parametrize("normal", ["explicit", "implicit", "trapezoidal"])
def test_a_pressed_pair_steps_as_its_normal_spring_rule_predicts(normal):
    """Two disks pressed 0.01 a into each other along x, no imposed stress (so no shear rate), one
    Euler-position step ("implicit") of 20 tau_n. With the pair's normal mobility m = g^T R^-1 g
    (R the lubrication and drag matrix, g the gap direction), the pushing force F = kn abar
    delta + F_R and theta the weight of the step's end in the spring force (0 explicit, 1
    backward Euler, 1/2 trapezoidal), the gap closes by dt F m / (1 + theta dt kn abar m): the
    explicit spring overshoots to about -19 delta (unstable past 2 tau_n), backward Euler stays
    between 0 and delta, trapezoidal within +-delta (A-stable, undamped)."""
    from forcespace.simulate.integrator import System
    from forcespace.simulate.params import ModelParameters
    from forcespace.simulate.repulsion import repulsive_magnitude
    from forcespace.simulate.resistance import assemble

    delta0, kn = 0.01, 1000.0
    radius, box = np.array([1.0, 1.0]), np.array([40.0, 40.0])
    pos = np.array([[10.0, 20.0], [12.0 - delta0, 20.0]])
    model = ModelParameters(contact_stiffness="fixed", kn=kn)
    sy = System(radius, box, 0.0, model, IntegratorParameters(method="implicit", normal_spring=normal))
    spring = sy.rebuild(pos, 0.0)
    ev = sy.evaluate(pos, 0.0, spring)
    (k,) = np.flatnonzero(ev.state > 0)
    tau = sy.coef[k, 0, 0] * ev.sq[k] / kn
    vals = assemble(
        pos, sy.radius, sy.pi, sy.pj, sy.coef, box[0], box[1], 0.0, model.lub_regularization,
        model.lub_max_gap, model.lub_shift, True, model.repulsion_length, True, spring, kn, sy.kt,
        model.mu, 0.0, np.zeros(sy.pi.size),
    )[0]  # fmt: skip
    g = np.array([-1.0, 0, 0, 1, 0, 0])
    m = g @ np.linalg.solve(sy.pattern.matrix(vals).toarray(), g)
    dt = 20 * tau
    state = dict(pos=pos.copy(), shift=0.0, strain=0.0, time=0.0, spring=spring, dt_next=dt)
    sy.step(state)
    assert state["strain"] == pytest.approx(0.0, abs=1e-14)
    delta1 = 2.0 - (state["pos"][1, 0] - state["pos"][0, 0])
    push = kn * delta0 + repulsive_magnitude(-delta0, 1.0, 1.0, model.repulsion_length, True)
    theta = {"explicit": 0.0, "implicit": 1.0, "trapezoidal": 0.5}[normal]  # stated here, not imported
    assert delta1 == pytest.approx(delta0 - dt * push * m / (1 + theta * dt * kn * m), rel=1e-9)
    if normal == "implicit":
        assert 0 < delta1 < delta0
    elif normal == "trapezoidal":
        assert -delta0 < delta1 < 0
    else:
        assert delta1 < -10 * delta0


def test_a_bad_normal_spring_rule_is_refused_naming_the_key():
    from forcespace.errors import UserError

    with pytest.raises(UserError, match="normal_spring must be one of"):
        replace(IntegratorParameters(), normal_spring="soft").validate()
    with pytest.raises(UserError, match="normal_spring 'implicit' needs an implicit method"):
        replace(IntegratorParameters(), method="euler", normal_spring="implicit").validate()
