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
