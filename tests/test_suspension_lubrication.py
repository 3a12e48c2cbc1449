"""Pair resistance, drag and dilute limit of the 2D LF-DEM model against analytic values.

The reference numbers are the classical two-sphere lubrication asymptotes written out here
independently of the package: squeeze F = (3 pi eta0 a^2 / 2h) dU for equal spheres (Reynolds),
tangential Y^A_11 = (1/6) ln(1/xi), and Stokes drag 6 pi eta0 a U; in the package units (F0,
a, a gammadot0) forces are divided by 6 pi eta0 a, so the squeeze resistance is a^2/(4 h).
"""

import math

import numpy as np
import pytest

from forcespace.simulate import lubrication as lub
from forcespace.simulate.integrator import System
from forcespace.simulate.params import IntegratorParameters, ModelParameters
from forcespace.simulate.resistance import assemble

DELTA = 1e-3


def _matrix_and_rhs(pos, radius, box=(40.0, 40.0), shift=0.0, model=None, spring=None):
    model = model or ModelParameters()
    system = System(radius, box, 1.0, model, IntegratorParameters())
    springs = system.rebuild(np.array(pos, float), shift)
    if spring is not None:
        springs = spring
    out = assemble(
        np.array(pos, float),
        system.radius,
        system.pi,
        system.pj,
        system.coef,
        box[0],
        box[1],
        shift,
        model.lub_regularization,
        model.lub_max_gap,
        model.lub_shift,
        model.lubrication_model == "tangential",
        model.repulsion_length,
        model.repulsion_scaled,
        springs,
        system.kn,
        system.kt,
        model.mu,
        0.0,
        np.zeros(system.pi.size),
    )
    return system.pattern.matrix(out[0]).toarray(), out[1], system


@pytest.mark.parametrize("h", [0.005, 0.02, 0.1])
def test_squeeze_equal_spheres_reynolds(h):
    a = 1.0
    pos = [[10.0, 10.0], [10.0 + 2 * a + h, 10.0]]
    R, _, _ = _matrix_and_rhs(pos, [a, a])
    xi = h / a
    # relative approach: particle 0 moves +x, particle 1 fixed; force on 0 = -F_squeeze - drag
    v = np.zeros(6)
    v[0] = 1.0
    f = R @ v
    squeeze = f[0] - a  # remove the one-body drag a * U
    # leading order a^2/(4h) with xi -> xi + delta
    assert squeeze == pytest.approx(a / (4 * (xi + DELTA)), rel=1e-12)
    assert squeeze == pytest.approx(a * a / (4 * h), rel=DELTA / xi + 1e-12)
    # momentum: the force on 1 is opposite to the squeeze on 0
    assert f[3] == pytest.approx(-squeeze, rel=1e-12)


def test_shear_and_rotation_equal_spheres():
    a, h = 1.0, 0.01
    xi = h / a
    pos = [[10.0, 10.0], [10.0 + 2 * a + h, 10.0]]
    R, _, _ = _matrix_and_rhs(pos, [a, a])
    v = np.zeros(6)
    v[1] = 1.0  # tangential translation of 0
    f = R @ v
    log_term = math.log(1 / (xi + DELTA))
    assert f[1] - a == pytest.approx(a / 6 * log_term, rel=1e-12)  # Y^A_11 = ln(1/xi)/6
    # the gap fluid drags 0's near-gap surface backwards: torque on 0 negative for +y motion
    # Y^B_11 = -(1/4) ln(1/xi) in units (2/3) a^2 of 6 pi eta0
    assert -f[2] == pytest.approx((2 / 3) * a * a * (-0.25) * log_term, rel=1e-12)
    w = np.zeros(6)
    w[2] = 1.0
    t = R @ w
    # Y^C_11 = (2/5)(1/2) ln(1/xi) in units (4/3) a^3 (8 pi eta0 a^3 / 6 pi eta0)
    assert t[2] - (4 / 3) * a**3 == pytest.approx((4 / 3) * a**3 * 0.2 * log_term, rel=1e-12)


def test_matrix_symmetric_positive_definite_and_cutoff():
    rng = np.random.default_rng(3)
    pos = [[5.0, 5.0], [7.1, 5.3], [5.2, 7.5], [8.0, 8.0]]
    radius = [1.0, 1.4, 1.0, 1.4]
    R, _, system = _matrix_and_rhs(pos, radius, box=(30.0, 30.0))
    assert np.allclose(R, R.T, rtol=0, atol=1e-13 * np.abs(R).max())
    assert np.linalg.eigvalsh(R).min() > 0
    # a pair beyond the cutoff contributes nothing: R is the drag only
    R_far, _, _ = _matrix_and_rhs([[5.0, 5.0], [5.0 + 2.4 + 0.7, 5.0]], [1.0, 1.4])
    assert np.allclose(R_far, np.diag([1, 1, 4 / 3, 1.4, 1.4, 4 / 3 * 1.4**3]))
    # pair momentum conservation of the lubrication forces for any velocity
    v = rng.normal(size=R.shape[0])
    f = R @ v
    drag = np.repeat(np.asarray(radius), 3) * v
    drag[2::3] = (4 / 3) * np.asarray(radius) ** 3 * v[2::3]
    lubf = f - drag
    assert abs(lubf[0::3].sum()) < 1e-12 * np.abs(lubf).max()
    assert abs(lubf[1::3].sum()) < 1e-12 * np.abs(lubf).max()


def test_single_particle_stokes_drag():
    """One particle: force F gives U = F / (6 pi eta0 a), torque T gives Omega = T / (8 pi eta0 a^3)."""
    a = 1.4
    R, _, system = _matrix_and_rhs([[10.0, 10.0]], [a])
    system.solver.factorize(system.pattern, system.pattern.matrix(R[:3, :3].ravel()))
    u = system.solver.solve(np.array([6 * math.pi * a * 2.0, 0.0, 8 * math.pi * a**3 * 0.5]) / (6 * math.pi))
    assert u == pytest.approx([2.0, 0.0, 0.5], rel=1e-12)


def test_rotation_invariance_of_pair_resistance():
    """R(Q n) = T R(n) T^T with T = diag(Q, 1): lubrication has no preferred direction."""
    c = lub.pair_coefficients(1.0, 1.4)
    sq, lg = lub.gap_functions(0.03, DELTA, 0.5, False, True)
    n = np.array([0.6, 0.8])
    b0 = np.empty((4, 3, 3))
    lub.pair_blocks(c, sq, lg, n[0], n[1], b0)
    for theta in (0.3, 1.7, -2.5):
        Q = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
        T = np.eye(3)
        T[:2, :2] = Q
        nq = Q @ n
        b1 = np.empty((4, 3, 3))
        lub.pair_blocks(c, sq, lg, nq[0], nq[1], b1)
        for ab in range(4):
            assert np.allclose(b1[ab], T @ b0[ab] @ T.T, atol=1e-13)


def test_coefficient_symmetry_of_unequal_pair():
    """Exchanging the particles (lam -> 1/lam, n -> -n) maps ii <-> jj and ij <-> ji."""
    c01 = lub.pair_coefficients(1.0, 1.4)
    c10 = lub.pair_coefficients(1.4, 1.0)
    sym = [lub.XA, lub.YA, lub.YC, lub.XM, lub.YM]
    anti = [lub.YB, lub.XG, lub.YG]
    assert np.allclose(c01[sym][:, [3, 2, 1, 0]], c10[sym])
    assert np.allclose(-c01[anti][:, [3, 2, 1, 0]], c10[anti])


def test_dilute_limit_is_solvent_viscosity():
    """The model has no single-particle stresslet (LF_DEM 2D): without pairs eta_r = 1 exactly,
    and a dilute suspension approaches 1 as phi -> 0 (pair terms ~ phi^2), not 1 + 2.5 phi."""
    from forcespace.simulate import evaluate_configuration
    from forcespace.simulate.initial import random_configuration

    res = evaluate_configuration([1.0, 1.4], (40.0, 40.0), [[10.0, 10.0], [25.0, 30.0]], 0.0, 1.0)
    assert res["viscosity"] == pytest.approx(1.0, abs=1e-14)
    radius, box, pos = random_configuration(200, 0.02, seed=4)
    res = evaluate_configuration(radius, box, pos, 0.0, 1.0)
    assert 1.0 <= res["viscosity"] < 1.0 + 2.5 * 0.02 / 4


def test_frame_rotation_invariance_of_assembled_system():
    """Rotating a cluster (away from the periodic images) by Q: R -> T R T^T and the repulsive and
    contact forces and torques rotate as vectors (T = diag(Q, 1) per particle)."""
    centre = np.array([20.0, 20.0])
    rel = np.array([[0.0, 0.0], [2.41, 0.05], [0.3, 2.38], [2.2, 2.6]])
    radius = [1.0, 1.4, 1.0, 1.0]
    # the pair (0, 1) overlaps by 0.04 with a stretched tangential spring
    rel[1] = [2.36, 0.0]
    for theta in (0.0, 0.9, 2.2):
        Q = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
        pos = centre + rel @ Q.T
        R, rhs, system = _matrix_and_rhs(pos, radius, spring=None)
        if theta == 0.0:
            spring = np.zeros(system.pi.size)
            spring[0] = 0.01
        R, rhs, system = _matrix_and_rhs(pos, radius, spring=spring)
        T = np.kron(np.eye(4), np.block([[Q, np.zeros((2, 1))], [np.zeros((1, 2)), np.ones((1, 1))]]))
        if theta == 0.0:
            R0, rhs0 = R, rhs
            assert np.abs(rhs0[:, 2]).max() > 0  # the contact column is exercised
            continue
        assert np.allclose(R, T @ R0 @ T.T, atol=1e-10 * np.abs(R0).max())
        for col in (1, 2):
            assert np.allclose(rhs[:, col], T @ rhs0[:, col], atol=1e-12 * np.abs(rhs0[:, col]).max())
