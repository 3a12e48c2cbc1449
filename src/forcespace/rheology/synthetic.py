"""Synthetic sim.nc runs for tests and demonstrations of the rheology stages (no simulator needed).

The shear rate fluctuates around sigma / eta_r as an AR(1) process sampled at equal time steps:
gammadot_t = (sigma / eta_r) (1 + rel_noise x_t), x_t = rho x_{t-1} + sqrt(1 - rho^2) e_t, e_t ~ N(0, 1),
so its time average, autocorrelation time tau_int = (1 + rho) / (2 (1 - rho)) samples and the exact
error of the mean are known. The other series are simple functions of it; no snapshots are stored.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import lfilter

from forcespace.simulate.dataset import BUDGET_STOPS, TIMESERIES, build_sim_dataset


def ar1(n: int, rho: float, rng: np.random.Generator) -> np.ndarray:
    """Stationary AR(1) series with unit variance (the first value drawn from the stationary law).

    Returns (n,), dimensionless.
    """
    e = rng.normal(size=n) * np.sqrt(1 - rho**2)
    e[0] = rng.normal()
    return lfilter([1.0], [1.0, -rho], e)


def synthetic_sim(
    phi: float,
    sigma: float,
    eta_r: float,
    n_samples: int = 2000,
    dt: float | None = None,
    rho: float = 0.8,
    rel_noise: float = 0.05,
    jammed: bool = False,
    seed: int = 0,
    n_particles: int = 4,
    stop_reason: str | None = None,
):
    """A contract-conforming sim dataset whose mean shear rate is sigma / eta_r; `stop_reason`
    (default: 'shear rate collapsed' when jammed, else 'strain') sets `truncated` as the simulator does.

    phi dimensionless, sigma in sigma0, eta_r dimensionless, dt in 1/gammadot0; series (n_samples,) as in
    docs/contracts.md "sim.nc".
    """
    rng = np.random.default_rng(seed)
    g0 = sigma / eta_r
    x = ar1(n_samples, rho, rng)
    gd = g0 * (1 + rel_noise * x)
    dt = 0.01 / g0 if dt is None else dt  # about 0.01 strain per sample
    time = dt * np.arange(n_samples)
    strain = np.concatenate([[0.0], np.cumsum(0.5 * (gd[1:] + gd[:-1]) * dt)])
    ts = {name: np.zeros(n_samples) for name in TIMESERIES}
    ts.update(strain=strain, time=time, shear_rate=gd, stress_xy=np.full(n_samples, sigma))
    ts["viscosity"] = sigma / gd
    ts["stress_xy_hydro"] = gd
    ts["stress_xy_contact"] = sigma - gd
    ts["normal_stress_difference_1"] = -0.5 * sigma * (1 + rel_noise * ar1(n_samples, rho, rng))
    ts["pressure"] = 2.0 * sigma * (1 + rel_noise * x)
    ts["frictional_fraction"] = np.clip(np.exp(-1.0 / sigma) + 0.01 * ar1(n_samples, rho, rng), 0, 1)
    ts["max_overlap"] = np.full(n_samples, 0.01)
    reason = stop_reason or ("shear rate collapsed" if jammed else "strain")
    attrs = {
        "phi": float(phi),
        "sigma": float(sigma),
        "N": n_particles,
        "jammed": int(jammed),
        "truncated": int(reason in BUDGET_STOPS),
        "stop_reason": reason,
    }
    params = {"synthetic": True, "eta_r": eta_r, "rho": rho, "rel_noise": rel_noise}
    return build_sim_dataset(ts, [], np.ones(n_particles), attrs, params, seed, "forcespace synthetic sim")
