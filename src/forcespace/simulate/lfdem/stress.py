"""LF_DEM's stress groups of an evaluation of ours (docs/contact_model.md "Stress parts against
LF_DEM"): the total of `forcespace.simulate.stress`, booked as LF_DEM's st_ files do. LF_DEM
switches a pair's lubrication off when it touches and puts a contact dashpot of the same
resistance in its place (`contact_relaxation_time = -1`: 1/delta normal, log(1/delta) tangential;
ContactDashpot.cpp), whose stress is the force dipole -r F of the dashpot force on the pair's whole
motion, booked under "contact" (Stress.cpp, calcContactXFPerParticleStressControlled). Its
velocity components are those driven by each force (hydro = R_FE : E of the lubricated pairs,
dashpot = R_FU^dashpot U_inf of the touching pairs, contact, repulsion), and each group is the
lubrication stresslet of its velocities over the lubricated pairs plus its force dipoles. With the
leading-order Jeffrey-Onishi functions a touching pair's stresslets equal the dipole of its
lubrication force, and R_FE : E equals -R_FU U_inf, at r = a_i + a_j exactly
(tests/test_stress_decomposition.py), so the model is the same and only the bookkeeping differs:

    hydro     = gammadot [1 + (6 pi / A) sum_free (S(E) + S^GU(V_hyd))]
    dashpot   = gammadot (6 pi / A) sum_free S^GU(V_dash)
    repulsion = (6 pi / A) [sum_pairs sym(d f_R) + sum_free S^GU(V_R)]
    contact   = (6 pi / A) [sum_pairs sym(d f_C) + sum_free S^GU(V_C)
                            + sum_touching (gammadot S(E) + S^GU(gammadot V_E + V_R + V_C))]

with "free" the pairs not in contact, "touching" those in contact (state > 0), V_hyd and V_dash
the velocities driven by the strain forces of the free and of the touching pairs (V_E = V_hyd +
V_dash). The four parts add up to the same total stress.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from numba import njit

from forcespace.simulate import lubrication as lub
from forcespace.simulate.integrator import System
from forcespace.simulate.params import IntegratorParameters, ModelParameters, kn_of
from forcespace.simulate.stress import SIX_PI

#: LF_DEM's stress groups (its st_ file's columns after the total)
LFDEM_PARTS = ("contact", "dashpot", "hydro", "repulsion")


@njit(cache=True)
def stresslets_by_contact(pi, pj, coef, sep, sq, lg, state, inter, vel, h_coefficient):
    """Lubrication stresslet sums split by contact: (1 + ncol, 2, 3), not normalised.

    Row 0: S(E) = R_SE : E at unit rate; row 1 + c: S^GU = -R_SU v of the velocity column c of
    vel (3N, ncol). Axis 1: 0 = pairs not in contact, 1 = pairs in contact (state > 0). Columns
    xx, xy, yy."""
    ncol = vel.shape[1]
    out = np.zeros((1 + ncol, 2, 3))
    vi = np.empty(3)
    vj = np.empty(3)
    for k in range(pi.shape[0]):
        if not inter[k]:
            continue
        i = pi[k]
        j = pj[k]
        c = coef[k]
        side = 1 if state[k] > 0 else 0
        r = math.sqrt(sep[k, 0] ** 2 + sep[k, 1] ** 2)
        nx = sep[k, 0] / r
        ny = sep[k, 1] / r
        se = lub.stresslet_strain(c, sq[k], lg[k], nx, ny)
        for q in range(3):
            out[0, side, q] += se[q] + se[3 + q]
        for col in range(ncol):
            for d in range(3):
                vi[d] = vel[3 * i + d, col]
                vj[d] = vel[3 * j + d, col]
            sv = lub.stresslet_velocity(c, sq[k], lg[k], nx, ny, vi, vj, h_coefficient)
            for q in range(3):
                out[1 + col, side, q] += sv[q] + sv[3 + q]
    return out


@njit(cache=True)
def strain_forces_by_contact(pi, pj, coef, sep, sq, lg, state, inter, n):
    """R_FE : E at unit rate (3N, 2): column 0 from the pairs not in contact, 1 from those in contact."""
    out = np.zeros((3 * n, 2))
    for k in range(pi.shape[0]):
        if not inter[k]:
            continue
        i = pi[k]
        j = pj[k]
        col = 1 if state[k] > 0 else 0
        r = math.sqrt(sep[k, 0] ** 2 + sep[k, 1] ** 2)
        fix, fiy, ti, fjx, fjy, tj = lub.strain_forces(coef[k], sq[k], lg[k], sep[k, 0] / r, sep[k, 1] / r)
        out[3 * i, col] += fix
        out[3 * i + 1, col] += fiy
        out[3 * i + 2, col] += ti
        out[3 * j, col] += fjx
        out[3 * j + 1, col] += fjy
        out[3 * j + 2, col] += tj
    return out


def lfdem_stress_parts(system, ev) -> dict:
    """LF_DEM's stress groups (module docstring) of an explicit evaluation, in sigma0.

    `system` is the integrator.System that made `ev` (its factorisation must still be that of ev:
    call right after `system.evaluate(..., dt=0)`). Returns {part: (xx, xy, yy)} for LFDEM_PARTS
    at ev's shear rate, plus "total". One extra solve with two right-hand sides (V_hyd, V_dash);
    implicit evaluations (tangential springs in the matrix) are refused, since part of their
    contact force is not in the right-hand side: re-evaluate explicitly with the step's total
    contact forces (`snapshot_lfdem_stress`)."""
    if np.any(ev.k_eff != 0):
        raise ValueError(
            "lfdem_stress_parts needs an explicit evaluation (dt = 0): use snapshot_lfdem_stress"
        )
    args = (system.pi, system.pj, system.coef, ev.sep, ev.sq, ev.lg, ev.state, ev.interacting)
    rhs = strain_forces_by_contact(*args, system.n)
    x = system.solver.solve(rhs)
    v_e = ev.solutions[:, 0]
    scale = max(float(np.abs(v_e).max()), 1e-300)
    if float(np.abs(x[:, 0] + x[:, 1] - v_e).max()) > 1e-8 * scale:
        raise ValueError("the solver's factor is not that of this evaluation (evaluate again, then call)")
    vel = np.column_stack([ev.solutions, x])  # V_E, V_R, V_C, V_hyd, V_dash
    s = stresslets_by_contact(*args, vel, system.h_coefficient) * (SIX_PI / system.area)
    g = ev.shear_rate
    solvent = np.array([0.0, 1.0, 0.0])
    parts = {
        "hydro": g * (solvent + s[0, 0] + s[4, 0]),
        "dashpot": g * s[5, 0],
        "repulsion": ev.stress[1] - s[2, 1],
        # the dipoles of the contact forces (rows 2, 3 of ev.stress less the stresslets of V_C over the
        # touching pairs), the stresslets of V_C over the free pairs, and the touching pairs' lubrication
        # (LF_DEM's dashpot xF) on the whole motion
        "contact": ev.stress[2] + g * ev.stress[3] + g * (s[0, 1] + s[1, 1]) + s[2, 1],
    }
    parts["total"] = ev.stress_tensor()[0]
    return parts


def snapshot_lfdem_stress(snap, radius, sigma, model=None, solver=None, kn=None) -> dict:
    """LF_DEM's stress groups (and ours) of a stored configuration: a sim.nc Snapshot (ours, or an
    LF_DEM import) re-evaluated explicitly under the imposed stress `sigma` (sigma0).

    The tangential springs are set from the stored contact forces (tangential part / (kt abar)), so
    the contact forces are those stored: for a run with implicit springs they include the step's
    increment, and the explicit evaluation then has that step's velocities and shear rate (its
    right-hand side holds the whole contact force). Returns {"lfdem": lfdem_stress_parts, "ours":
    {hydro, repulsive, contact}, "shear_rate", "velocity" (N, 3 non-affine)}. `kn`: the run's normal
    stiffness (sim.nc attribute kn) where the model's rule does not give it from sigma (tuned). `solver`
    None: the integrator's (the schema's simulate.solver).

    The stresses are (xx, xy, yy) triples (3,) in sigma0, the shear rate in gammadot0.
    """
    model = model or ModelParameters()
    if kn is not None:
        model = dataclasses.replace(model, contact_stiffness="fixed", kn=float(kn))
    radius = np.asarray(radius, float)
    pos = np.array(snap.position, float)
    integ = IntegratorParameters() if solver is None else IntegratorParameters(solver=solver)
    system = System(radius, snap.box, sigma, model, integ)
    spring = system.rebuild(pos, float(snap.lees_edwards_shift))
    n = radius.size
    i0, j0 = np.asarray(snap.pair_i, np.int64), np.asarray(snap.pair_j, np.int64)
    flip = i0 > j0
    lo, hi = np.where(flip, j0, i0), np.where(flip, i0, j0)
    sep = np.where(flip[:, None], -snap.separation, snap.separation)
    fcon = np.where(flip[:, None], -snap.force_contact, snap.force_contact)
    nrm = sep / np.linalg.norm(sep, axis=1)[:, None]
    f_t = fcon[:, 0] * -nrm[:, 1] + fcon[:, 1] * nrm[:, 0]
    keys = system.pi * n + system.pj
    idx = np.searchsorted(keys, lo * n + hi)
    ok = (idx < keys.size) & (keys[np.minimum(idx, keys.size - 1)] == lo * n + hi)
    if not np.all(ok | (np.asarray(snap.contact_state) == 0)):
        raise ValueError("a pair in contact of the snapshot is not in the neighbour list")
    kt = model.kt_ratio * kn_of(model, sigma)
    touch = ok & (np.asarray(snap.contact_state) > 0)
    if kt > 0:
        spring[idx[touch]] = f_t[touch] / (kt * 0.5 * (radius[lo[touch]] + radius[hi[touch]]))
    ev = system.evaluate(pos, float(snap.lees_edwards_shift), spring)
    _, hyd, rep, con = ev.stress_tensor()
    return {
        "lfdem": lfdem_stress_parts(system, ev),
        "ours": {"hydro": hyd, "repulsive": rep, "contact": con},
        "shear_rate": ev.shear_rate,
        "velocity": ev.velocity,
        "evaluation": ev,
        "system": system,
    }
