"""The LJ + Gaussian model of the effective potential (forcespace.potential.model).

dV/dh and the Jacobian dV/dp against central differences, within the error a central difference
has at its step (truncation d^2/6 |f'''| plus rounding); halving a large step quarters the error
(the analytic derivatives are the O(d^2) limit); the LJ part has its minimum -eps at 2^(1/6) s; the
well-only variant is A = 0; the constants are those potential.nc and the stage options use.
"""

import dataclasses

import numpy as np
import pytest

from forcespace.potential.model import MODEL, LJGauss
from forcespace.units import HEIGHT_UNIT

TRUE = np.array([0.8, 1.0, 0.5, 2.0, 0.3])  # eps, s, A, h0, w
H = np.linspace(0.9, 4.0, 50)
ULP = np.finfo(float).eps
STEP = 1e-6


def _central(f, x, d):
    return (f(x + d) - f(x - d)) / (2 * d)


def _third(f, x, D=1e-2):
    """|f'''(x)| from the five-point third difference (error O(D^2), far below its factor 2 below)."""
    return np.abs(f(x + 2 * D) - 2 * f(x + D) + 2 * f(x - D) - f(x - 2 * D)) / (2 * D**3)


def _magnitude(h, eps, s, A, h0, w):
    """Size of the terms of V (the 12 and 6 terms cancel): V's rounding error is a few ulps of it."""
    x6 = (s / h) ** 6
    return 4 * abs(eps) * (x6 * x6 + x6) + abs(A)


def _tolerance(f, x, d, magnitude, slope):
    """Error bound of the central difference of f at x with step d: truncation d^2/6 |f'''| (twice
    the estimate) plus rounding, 8 ulps of the values and of the shifted argument (|x| |f'|), / d."""
    return d**2 / 6 * 2 * _third(f, x) + 8 * ULP * (magnitude + np.abs(x) * np.abs(slope)) / d


def _in_parameter(k, p=TRUE, h=H):
    """V(h) as a function of parameter k alone."""

    def f(t):
        q = np.array(p, dtype=float)
        q[k] = t
        return MODEL.V(h, *q)

    return f


def test_dV_dh_against_a_central_difference():
    dV = MODEL.dV_dh(H, *TRUE)
    fd = _central(lambda h: MODEL.V(h, *TRUE), H, STEP)
    tol = _tolerance(lambda h: MODEL.V(h, *TRUE), H, STEP, _magnitude(H, *TRUE), dV)
    assert np.all(np.abs(fd - dV) <= tol), np.max(np.abs(fd - dV) / tol)
    assert tol.max() < 1e-7 * np.abs(dV).max()  # the check is tight
    np.testing.assert_array_equal(MODEL.force(H, *TRUE), -dV)
    v, f = MODEL.energy_force(H, *TRUE)
    np.testing.assert_array_equal(v, MODEL.V(H, *TRUE))
    np.testing.assert_array_equal(f, -dV)


def test_jacobian_against_central_differences():
    J = MODEL.jacobian(H, *TRUE)
    assert J.shape == (H.size, len(MODEL.names))
    magnitude = _magnitude(H, *TRUE)
    for k, name in enumerate(MODEL.names):
        f = _in_parameter(k)
        fd = _central(f, TRUE[k], STEP)
        tol = _tolerance(f, TRUE[k], STEP, magnitude, J[:, k])
        assert np.all(np.abs(fd - J[:, k]) <= tol), (name, np.max(np.abs(fd - J[:, k]) / tol))
        assert tol.max() < 1e-7 * np.abs(J[:, k]).max(), name


def test_central_difference_error_is_second_order():
    """At steps where truncation dominates, halving the step quarters the largest error: the
    analytic derivative is the limit, not merely close to it."""
    cases = [("h", lambda x: MODEL.V(x, *TRUE), H, MODEL.dV_dh(H, *TRUE))]
    cases += [(MODEL.names[k], _in_parameter(k), TRUE[k], MODEL.jacobian(H, *TRUE)[:, k]) for k in (1, 3, 4)]
    for name, f, x, exact in cases:
        e1 = np.abs(_central(f, x, 1e-2) - exact).max()
        e2 = np.abs(_central(f, x, 5e-3) - exact).max()
        assert 3.5 < e1 / e2 < 4.5, (name, e1 / e2)


@pytest.mark.parametrize("eps, s", [(1.0, 1.0), (0.8, 1.3), (2.5, 0.7)])
def test_lj_part_has_its_minimum_minus_eps_at_two_to_the_sixth_s(eps, s):
    lj = (eps, s, 0.0, 2.0, 0.3)
    h_m = 2 ** (1 / 6) * s
    assert MODEL.V(h_m, *lj) == pytest.approx(-eps, rel=1e-14)
    assert MODEL.dV_dh(h_m, *lj) == pytest.approx(0.0, abs=1e-13 * eps / s)
    assert MODEL.V(s, *lj) == pytest.approx(0.0, abs=1e-14)
    # a minimum: V rises on both sides
    assert MODEL.V(h_m * (1 - 1e-3), *lj) > -eps and MODEL.V(h_m * (1 + 1e-3), *lj) > -eps
    np.testing.assert_allclose(MODEL.scaled([1.0, 2 ** (1 / 6)], lj), [0.0, -1.0], atol=1e-14)


def test_well_only_variant_is_A_zero_with_h0_and_w_undefined():
    eps, s = TRUE[:2]
    v = MODEL.well_V(H, eps, s)
    np.testing.assert_array_equal(v, MODEL.V(H, eps, s, 0.0, np.nan, np.nan))
    np.testing.assert_array_equal(v, MODEL.V(H, eps, s, 0.0, 2.0, 0.3))
    assert np.all(np.isfinite(MODEL.dV_dh(H, eps, s, 0.0, np.nan, np.nan)))
    np.testing.assert_array_equal(
        MODEL.well_jacobian(H, eps, s), MODEL.jacobian(H, eps, s, 0.0, 1.0, 1.0)[:, :2]
    )


def test_constants_of_the_model():
    assert MODEL.names == ("eps", "s", "A", "h0", "w")
    # the text of potential.nc's fit_parameters:parameter_units
    assert str(MODEL.unit_map) == (
        f"{{'eps': '1', 's': '{HEIGHT_UNIT}', 'A': '1', 'h0': '{HEIGHT_UNIT}', 'w': '{HEIGHT_UNIT}'}}"
    )
    assert MODEL.formula == "4 eps [(s/h)^12 - (s/h)^6] + A exp(-(h - h0)^2 / (2 w^2))"
    assert (MODEL.full, MODEL.well, MODEL.well_names) == ("lj_gauss", "lj", ("eps", "s"))
    assert MODEL.resolve_lower(MODEL.lower, 1.1) == pytest.approx([0.001, 0.75 * 1.1, -20.0, 0.5, 0.05])
    # the length bounds scale with l_bin: a shoulder at 1.8 l_bin is inside them at l_bin 0.2 too
    low = MODEL.resolve_lower(MODEL.lower, 0.2)
    assert low[3] < 1.8 * 0.2 and low[4] < 0.3 * 0.2 and low[1] < 0.2
    assert MODEL.resolve_lower([1.0, 0.2, 0.0, 0.0, 0.0], 1.1)[1] == 0.2  # a given bound is kept
    assert all(lo is None or lo < up for lo, up in zip(MODEL.lower, MODEL.upper, strict=True))
    with pytest.raises(dataclasses.FrozenInstanceError):
        MODEL.lower_over_l_bin = (None,) * 5
    assert LJGauss() == MODEL
