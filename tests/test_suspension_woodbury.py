"""Coulomb re-solves by a Woodbury correction of the step's factorisation.

A re-solve changes only the tangential stiffness dt kt abar g_s g_s^T of the contacts whose
Coulomb state flips, so (A + C W C^T)^-1 can be had from the factor of A. Checked against an
independent dense solve, against a refactorisation of the re-assembled matrix, and between the
two backends."""

import numpy as np
import pytest

from forcespace.simulate.initial import random_configuration
from forcespace.simulate.integrator import System
from forcespace.simulate.params import IntegratorParameters, ModelParameters
from forcespace.simulate.solver import cholmod_available

SOLVERS = ["superlu"] + (["cholmod"] if cholmod_available() else [])
#: double-precision direct solves of these matrices agree to ~1e-13; the Woodbury path adds a
#: k x k capacitance solve (refined against the modified matrix), so 1e-10 has a wide margin
RTOL = 1e-10


def _dense_state(solver):
    """A sheared dense frictional packing (phi 0.8, sigma 10) at the start of a step whose Coulomb
    check needs re-solves; returns (system, pos, shift, spring, dt)."""
    radius, box, pos = random_configuration(150, 0.8, seed=3)
    system = System(radius, box, 10.0, ModelParameters(), IntegratorParameters(solver=solver))
    state = {"pos": pos, "shift": 0.0, "strain": 0.0, "time": 0.0, "spring": None, "dt_next": 0.0}
    for _ in range(3000):
        if system.pi is None or system.needs_rebuild():
            state["spring"] = system.rebuild(state["pos"], state["shift"], state["spring"])
        before = {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in state.items()}
        resolves = system.timers.coulomb_resolves
        system.step(state)
        # a step with two or more re-solves (the correction accumulates over iterations)
        if system.timers.coulomb_resolves - resolves >= 2 and system.pi is not None:
            return system, before["pos"], before["shift"], before["spring"], before["dt_next"]
    raise AssertionError("no step with two Coulomb re-solves within 3000 steps")


@pytest.fixture(scope="module", params=SOLVERS)
def resolved_step(request):
    system, pos, shift, spring, dt = _dense_state(request.param)
    f0, r0 = system.solver.factorizations, system.timers.coulomb_resolves
    ev = system.evaluate(pos, shift, spring, dt)
    assert system.timers.coulomb_resolves - r0 >= 2
    assert system.solver.factorizations - f0 == 1  # the re-solves reused the factor
    return request.param, system, pos, shift, spring, dt, ev


def _max_rel(a, b):
    return float(np.abs(a - b).max() / np.abs(b).max())


def test_woodbury_resolve_equals_refactorisation(resolved_step):
    """Same flags, matrix assembled and factorised afresh: same velocities, rates and stresses."""
    _, system, pos, shift, spring, dt, ev = resolved_step
    assert np.any(ev.slide != 0)
    ref = system._evaluate(pos, shift, spring, dt, ev.slide)  # refactorises
    assert np.array_equal(ref.state, ev.state)
    assert _max_rel(ev.solutions, ref.solutions) < RTOL
    assert _max_rel(ev.velocity, ref.velocity) < RTOL
    assert ev.shear_rate == pytest.approx(ref.shear_rate, rel=RTOL)
    assert _max_rel(ev.stress, ref.stress) < RTOL


def test_low_rank_solve_against_dense_solve(resolved_step):
    """Solver.solve_low_rank against numpy's dense LU of A + C W C^T, with stiffness removed
    (down-dates as large as the whole implicit spring) and added in the same call."""
    _, system, pos, shift, spring, dt, ev = resolved_step
    sticking = np.flatnonzero(ev.k_eff[:, 1] > 0)
    assert sticking.size >= 4
    rng = np.random.default_rng(5)
    k = rng.choice(sticking, size=min(12, sticking.size), replace=False)
    system._evaluate(pos, shift, spring, dt, ev.slide)  # factor of this step's matrix
    a = system.solver.matrix
    c = system._tangential_directions(ev.sep, k)
    w = ev.k_eff[k, 1] * np.where(np.arange(k.size) % 2 == 0, -1.0, 2.0)  # remove / triple
    rhs = np.c_[rng.standard_normal((a.shape[0], 2)), ev.solutions[:, 0]]
    x = system.solver.solve_low_rank(rhs, c, w)
    dense = a.toarray() + c @ np.diag(w) @ c.T
    x_ref = np.linalg.solve(dense, rhs)
    assert _max_rel(x, x_ref) < RTOL
    # zero rank is the plain solve
    assert (
        _max_rel(system.solver.solve_low_rank(rhs, c[:, :0], w[:0]), np.linalg.solve(a.toarray(), rhs)) < RTOL
    )


@pytest.mark.skipif(not cholmod_available(), reason="CHOLMOD (scikit-sparse) not installed")
def test_backends_agree_through_resolves():
    """The state reached with SuperLU, evaluated with CHOLMOD: same flags, same velocities."""
    system, pos, shift, spring, dt = _dense_state("superlu")
    other = System(
        system.radius, system.box, system.sigma, system.model, IntegratorParameters(solver="cholmod")
    )
    # both neighbour lists built at this state (the run's was built some steps before it)
    spring = system.rebuild(pos, shift, spring)
    other.rebuild(pos, shift, spring)
    assert np.array_equal(other.pi, system.pi) and np.array_equal(other.pj, system.pj)
    ev_lu = system.evaluate(pos, shift, spring, dt)
    ev_ch = other.evaluate(pos, shift, spring, dt)
    assert other.timers.coulomb_resolves >= 2 and other.solver.factorizations == 1
    assert np.array_equal(ev_ch.slide, ev_lu.slide)
    assert _max_rel(ev_ch.velocity, ev_lu.velocity) < RTOL
    assert ev_ch.shear_rate == pytest.approx(ev_lu.shear_rate, rel=RTOL)


@pytest.mark.parametrize("solver", SOLVERS)
def test_solution_independent_of_factorisation_history(solver):
    """The factor of a matrix does not depend on what was factorised before on the same pattern
    (SuperLU's cached ordering included), so a run resumed from a checkpoint repeats bit for bit."""
    radius, box, pos = random_configuration(150, 0.78, seed=2)
    model = ModelParameters()
    fresh, used = (System(radius, box, 2.0, model, IntegratorParameters(solver=solver)) for _ in range(2))
    spring = fresh.rebuild(pos, 0.0)
    used.rebuild(pos, 0.0)
    used.evaluate(pos, 0.0, spring, 0.0)
    used.evaluate(pos, 0.0, spring, 2e-3)
    a, b = fresh.evaluate(pos, 0.0, spring, 1e-3), used.evaluate(pos, 0.0, spring, 1e-3)
    assert used.solver.factorizations == 3 and fresh.solver.factorizations == 1
    assert np.array_equal(a.solutions, b.solutions)


@pytest.mark.skipif(not cholmod_available(), reason="CHOLMOD (scikit-sparse) not installed")
def test_cholmod_supernodal_and_simplicial_agree():
    """CHOLMOD's two factorisations (supernodal, chosen with a tuned BLAS, and simplicial) of the
    same resistance matrix solve it alike, with residuals at double-precision level."""
    from forcespace.simulate.solver import cholmod_blas, optimised_blas

    assert cholmod_blas() and optimised_blas("/usr/lib/x86_64-linux-gnu/openblas-serial/libblas.so.3")
    assert not optimised_blas("/usr/lib/x86_64-linux-gnu/blas/libblas.so.3.11.0")
    radius, box, pos = random_configuration(300, 0.78, seed=4)
    out = {}
    for tuned in (False, True):
        system = System(radius, box, 2.0, ModelParameters(), IntegratorParameters(solver="cholmod"))
        system.solver.tuned_blas = tuned
        spring = system.rebuild(pos, 0.0)
        ev = system.evaluate(pos, 0.0, spring, 1e-3)
        assert system.solver.cholmod_mode == ("supernodal" if tuned else "simplicial")  # 900 unknowns
        out[tuned] = ev.solutions
    assert _max_rel(out[True], out[False]) < 1e-12


def test_resolve_of_high_rank_refactorises(resolved_step, monkeypatch):
    """Past MAX_RANK flipped contacts a re-solve refactorises instead; same result."""
    from forcespace.simulate import integrator

    _, system, pos, shift, spring, dt, ev = resolved_step
    monkeypatch.setattr(integrator, "MAX_RANK", 0)
    f0, r0 = system.solver.factorizations, system.timers.coulomb_resolves
    again = system.evaluate(pos, shift, spring, dt)
    resolves = system.timers.coulomb_resolves - r0
    assert resolves >= 2 and system.solver.factorizations - f0 == 1 + resolves
    assert np.array_equal(again.slide, ev.slide)
    assert _max_rel(again.velocity, ev.velocity) < RTOL
