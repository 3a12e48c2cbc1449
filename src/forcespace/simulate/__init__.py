"""Stress-controlled 2D suspension simulator: the LF-DEM model of docs/physics.md "Simulation".

N bidisperse discs (radii 1 and 1.4, equal area fractions) in a Lees-Edwards periodic box, 3
unknowns per particle (u_x, u_y, omega_z): one-body Stokes drag, leading-order Jeffrey-Onishi
lubrication (squeeze 1/xi, shear/pump log 1/xi, strain-driven X^G Y^G Y^H X^M Y^M), the
exponential repulsion, frictional linear-spring contacts, and stress control (the shear rate
of each step follows from sigma = gammadot eta_H + sigma_R + sigma_C with one factorisation).

Units and normalisations (fixed by the LF_DEM parity test, tests/test_suspension_lfdem_parity.py):
lengths in a, forces in F0, time in 1/gammadot0 = 6 pi eta0 a^2 / F0, stresses in
sigma0 = F0 / (6 pi a^2). The drag on particle i is a_i (U - U_inf) F0 per velocity unit
a gammadot0; the stress is 6 pi (force dipoles + lubrication stresslets) / (Lx Ly) plus the
solvent's viscosity 1. From LF_DEM's first snapshot of the sample run, the first evaluation gives
gammadot = 0.051111 (LF_DEM 0.0511122), eta_H = 39.89 (39.8881), eta_R = -0.7586 (-0.75848).

Time stepping (``IntegratorParameters.method``): "ab2" (default; backward-Euler tangential springs,
which remove the stiff spring mode that limits explicit steps, and second-order Adams-Bashforth
positions), "implicit" (the same springs, Euler positions), "heun", "euler" (LF_DEM's).
Their cost against their error, and the rule that picks the default step:
docs/physics.md "Time stepping" and benchmarks/README.md "Step error".

Public API (used by the workflow, the benchmark and the tests):

- ``run.simulate(params, out=None, checkpoint=None, resume=False, initial=None, timers=None,
  stop_after_steps=None) -> xarray.Dataset``: one run; the sim.nc dataset (contract of
  ``forcespace.simulate.dataset``), written atomically to ``out``. ``params`` is a
  ``params.RunParameters`` (with ``.model: ModelParameters`` and ``.integrator:
  IntegratorParameters``); ``initial`` = (radius, box, positions, shift), e.g. from
  ``run.initial_from_sim(path, k)`` (snapshot k of a sim.nc, or a configuration file of
  ``forcespace.simulate.configuration``); ``initial_attrs`` are output attributes describing it.
- ``evaluate_configuration(radius, box, positions, shift, sigma, model=None, solver=None,
  spring=None) -> dict``: ONE step's shear rate and stress parts (total, hydro, repulsive,
  contact; xx, xy, yy in sigma0), eta_H, the non-affine velocities, without time stepping.
- ``integrator.System``: the stepping engine (``rebuild``, ``evaluate``, ``step``) and
  ``integrator.Timers``: wall time per phase (``integrator.PHASES`` = neighbour, assembly,
  factorization, solve, stress, contacts, output) plus counters ``steps``, ``evaluations``,
  ``rebuilds``, ``coulomb_resolves``, ``factorizations``; pass ``timers=Timers()`` to ``simulate`` and read it
  afterwards (also stored as ``timing_*`` attributes of the dataset).
- ``initial.random_configuration(n, phi, seed)`` -> (radius, box, positions).
- ``solver.cholmod_available()``, ``solver.resolve_solver(name)``, ``solver.cholmod_blas()``
  (the BLAS library CHOLMOD runs on; a tuned one makes the factorisation supernodal).

Command line: ``python -m forcespace simulate --help`` (``simulate.cli``).
LF_DEM interop (its files read into ours, our stress in its groups): ``forcespace.simulate.lfdem``,
which imports this engine and is never imported by it.
"""

from __future__ import annotations

import numpy as np


def evaluate_configuration(
    radius, box, positions, shift, sigma, model=None, solver=None, spring=None, integrator=None
) -> dict:
    """Shear rate and stress parts of one configuration under imposed stress `sigma` (sigma0).

    Positions in [0, Lx) x [0, Ly) (a), `shift` the Lees-Edwards offset (a). Returns a dict with
    shear_rate, viscosity, eta_hydro (stress per unit rate), stress / stress_hydro /
    stress_repulsive / stress_contact (xx, xy, yy), velocity (N, 3) non-affine. `solver` None: the
    integrator's default (the schema's simulate.solver)."""
    from forcespace.simulate.integrator import System
    from forcespace.simulate.params import IntegratorParameters, ModelParameters

    model = model or ModelParameters()
    integ = integrator or (IntegratorParameters() if solver is None else IntegratorParameters(solver=solver))
    pos = np.array(positions, float)
    system = System(radius, box, sigma, model, integ)
    springs = system.rebuild(pos, shift)
    if spring is not None:
        springs = spring
    ev = system.evaluate(pos, float(shift), springs)
    tot, hyd, rep, con = ev.stress_tensor()
    return {
        "shear_rate": ev.shear_rate,
        "viscosity": tot[1] / ev.shear_rate,
        "eta_hydro": ev.stress[0, 1],
        "stress": tot,
        "stress_hydro": hyd,
        "stress_repulsive": rep,
        "stress_contact": con,
        "velocity": ev.velocity,
        "solver": system.solver.name,
        "evaluation": ev,
        "system": system,
    }
