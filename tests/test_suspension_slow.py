"""Expensive checks of the simulator (marked slow): time-step convergence and shear thickening."""

import io

import numpy as np
import pytest

from forcespace.simulate.params import IntegratorParameters, RunParameters
from forcespace.simulate.run import initial_from_sim, simulate

pytestmark = pytest.mark.slow


def _eta(ds, strain_from=0.0):
    keep = ds["strain"].values >= strain_from
    return float(ds.attrs["sigma"] / ds["shear_rate"].values[keep].mean())


@pytest.fixture(scope="module")
def sheared_state(tmp_path_factory):
    """N = 300, phi = 0.78, sigma = 2 after 0.5 strain (contacts and lubrication developed)."""
    path = tmp_path_factory.mktemp("pre") / "pre.nc"
    p = RunParameters(n=300, phi=0.78, sigma=2.0, strain=0.5, transient_strain=0.5, snapshot_interval=1.0)
    simulate(p, out=path, progress=io.StringIO())
    return initial_from_sim(path, -1)


def test_time_step_convergence(sheared_state):
    """eta_r over a 0.2 strain window with the default step is within 2% of a run with a 4x
    smaller step from the same state (the window is short enough for the trajectories to stay
    correlated); the first-order error halves-ish when the step halves."""
    eta = {}
    for disp in (0.01, 0.005, 0.0025):
        p = RunParameters(
            phi=0.78,
            sigma=2.0,
            strain=0.2,
            transient_strain=10.0,
            sample_interval=0.002,
            integrator=IntegratorParameters(disp_max=disp),
        )
        eta[disp] = _eta(simulate(p, initial=sheared_state, progress=io.StringIO()))
    assert abs(eta[0.01] / eta[0.0025] - 1) < 0.02
    assert abs(eta[0.005] / eta[0.0025] - 1) < abs(eta[0.01] / eta[0.0025] - 1) + 0.005


def test_shear_thickening_at_phi_076():
    """phi = 0.76: eta_r rises with sigma from 0.5 to 10 (beyond the block-averaging errors) and
    is of order 30-60 at sigma = 0.5 (published 2D LF-DEM values)."""
    eta, err = {}, {}
    for sigma in (0.5, 10.0):
        p = RunParameters(
            n=250, phi=0.76, sigma=sigma, strain=1.5, transient_strain=0.5, snapshot_interval=1.0
        )
        ds = simulate(p, progress=io.StringIO())
        g = ds["shear_rate"].values[ds["strain"].values >= 0.5]
        blocks = np.array([b.mean() for b in np.array_split(g, 5)])
        eta[sigma] = sigma / g.mean()
        err[sigma] = eta[sigma] * blocks.std(ddof=1) / np.sqrt(blocks.size) / g.mean()
    assert 30 <= eta[0.5] <= 60
    assert eta[10.0] - eta[0.5] > 3 * np.hypot(err[10.0], err[0.5])
