"""The simulator's fingerprint: a hash of a short deterministic reference trajectory.

A stored run is continued only by a simulator that would reproduce it. Its numerics (integrator,
solver, contact model and the code behind them) are summed up by a reference trajectory: N = 32
particles at phi 0.78, sigma 2 made with the run's own model and integrator parameters over a few
tens of steps, its time series and final positions hashed. A change of the code that moves the
trajectory changes the fingerprint; comments, refactorings and other stages do not. Values are
hashed as float32 (about 7 digits), so that the last bits of a BLAS or a compiler do not count: a
machine that drifts only in those reproduces the stored run to that precision too.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import io
import json

import numpy as np

#: the reference trajectory's state point and length (a tuned stiffness needs a transient past
#: its kn_start_strain, so that its adaptation is part of the fingerprint)
REFERENCE = dict(n=32, phi=0.78, sigma=2.0, sample_interval=0.01, seed=1, max_wall_minutes=10.0)
FIXED_STRAINS = dict(strain=0.1, transient_strain=0.05)
TUNED_MARGIN = 0.05  # strain past kn_start_strain: the transient, and as much production again

#: fingerprints are prefixed with their method's version (a new method is never compared to this)
METHOD = "traj1"


def reference_parameters(parameters: dict):
    """The reference run's RunParameters: `parameters` (a run's, RunParameters.to_dict) with the
    state point, size and strains of the reference. The reference's phi is dimensionless, sigma in sigma0,
    its strains dimensionless (gammadot0 t)."""
    from forcespace.simulate.params import from_dict

    params = from_dict(parameters)
    strains = dict(FIXED_STRAINS)
    if params.model.contact_stiffness == "tuned":
        start = params.model.kn_start_strain
        strains = dict(transient_strain=start + TUNED_MARGIN, strain=start + 2 * TUNED_MARGIN)
    snapshot = 2 * strains["strain"]  # no snapshot: the trajectory is the time series and the end state
    return dataclasses.replace(params, **REFERENCE, **strains, snapshot_interval=snapshot)


@functools.lru_cache(maxsize=32)
def _fingerprint(canonical: str) -> str:
    from forcespace.simulate.dataset import TIMESERIES
    from forcespace.simulate.run import simulate

    params = reference_parameters(json.loads(canonical))
    ds = simulate(params, progress=io.StringIO())
    digest = hashlib.sha256()
    for name in (*TIMESERIES, "radius"):
        digest.update(name.encode())
        digest.update(np.ascontiguousarray(ds[name].values, dtype=np.float32).tobytes())
    digest.update(str(int(ds.attrs["steps"])).encode())
    return f"{METHOD}:{digest.hexdigest()[:20]}"


def numerics_parameters(parameters: dict) -> dict:
    """The part of a run's parameters the reference trajectory uses: its model and integrator."""
    return {"model": parameters.get("model", {}), "integrator": parameters.get("integrator", {})}


def simulator_fingerprint(parameters: dict) -> str:
    """The fingerprint of this simulator for a run of `parameters` (RunParameters.to_dict)."""
    return _fingerprint(json.dumps(numerics_parameters(parameters), sort_keys=True))
