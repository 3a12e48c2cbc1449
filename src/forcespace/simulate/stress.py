"""Particle stress of the pair model, split as LF_DEM does (docs/physics.md "Stress").

In sigma0 (= F0 / (6 pi a^2)), per unit area A = Lx Ly of the shear plane:

    sigma = gammadot [E_solvent + (6 pi / A) sum S(V_E, E)]        (hydrodynamic, rate-proportional)
          + (6 pi / A) [sum_pairs sym(d f_R) + sum S^GU(V_R)]     (repulsive)
          + (6 pi / A) [sum_pairs sym(d f_C) + sum S^GU(V_C)]     (contact)

with d the minimum-image vector from i to j, f the force on i from j, S^GU = -R_SU V the
lubrication stresslets of the velocities each part drives, and S(V_E, E) = R_SE : E - R_SU V_E
at unit shear rate. The solvent contributes viscosity 1 (2 eta0 E); there is no single-particle
stresslet (LF_DEM's 2D model). The lubrication of touching pairs (held at its contact values,
LF_DEM's separate "dashpot" column) is part of the hydrodynamic stress here; the force the
implicit tangential springs add over a step is part of the contact stress. Components are
returned as (xx, xy, yy).

LF_DEM's split (`lfdem_stress_parts`, docs/contact_model.md "Stress parts against LF_DEM"). LF_DEM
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

SIX_PI = 6.0 * math.pi


@njit(cache=True)
def stress_parts(
    pi, pj, coef, sep, sq, lg, frep, fn, ft, state, inter, vel, area, h_coefficient, k_eff, affine, radius
):
    """(4, 3) array: rows hydro per unit rate, repulsive, contact, implicit-spring contact per unit
    rate; columns xx, xy, yy (sigma0).

    vel (3N, 3): non-affine velocities (u_x, u_y, omega) per unit rate, from repulsion, from
    contacts. With implicit springs (k_eff > 0) the contact forces over the step include
    dt K (gap and stretch rates); their dipoles are split into the rate-proportional part (row 3,
    from column 0 and the imposed flow) and the rest (into row 2)."""
    out = np.zeros((4, 3))
    m = pi.shape[0]
    vi = np.empty(3)
    vj = np.empty(3)
    for k in range(m):
        if not inter[k]:
            continue
        i = pi[k]
        j = pj[k]
        c = coef[k]
        r = math.sqrt(sep[k, 0] ** 2 + sep[k, 1] ** 2)
        nx = sep[k, 0] / r
        ny = sep[k, 1] / r
        se = lub.stresslet_strain(c, sq[k], lg[k], nx, ny)
        out[0, 0] += se[0] + se[3]
        out[0, 1] += se[1] + se[4]
        out[0, 2] += se[2] + se[5]
        for col in range(3):
            for d in range(3):
                vi[d] = vel[3 * i + d, col]
                vj[d] = vel[3 * j + d, col]
            sv = lub.stresslet_velocity(c, sq[k], lg[k], nx, ny, vi, vj, h_coefficient)
            out[col, 0] += sv[0] + sv[3]
            out[col, 1] += sv[1] + sv[4]
            out[col, 2] += sv[2] + sv[5]
        # force dipoles d (x) f, symmetrised
        fx = -frep[k] * nx
        fy = -frep[k] * ny
        out[1, 0] += sep[k, 0] * fx
        out[1, 1] += 0.5 * (sep[k, 0] * fy + sep[k, 1] * fx)
        out[1, 2] += sep[k, 1] * fy
        if state[k] > 0:
            fx = -fn[k] * nx - ft[k] * ny
            fy = -fn[k] * ny + ft[k] * nx
            out[2, 0] += sep[k, 0] * fx
            out[2, 1] += 0.5 * (sep[k, 0] * fy + sep[k, 1] * fx)
            out[2, 2] += sep[k, 1] * fy
            if k_eff[k, 0] > 0 or k_eff[k, 1] > 0:
                tx = -ny
                ty = nx
                for col in range(3):
                    hr = 0.0
                    sr = 0.0
                    for d in range(2):
                        dv = vel[3 * j + d, col] - vel[3 * i + d, col]
                        hr += dv * (nx if d == 0 else ny)
                        sr += dv * (tx if d == 0 else ty)
                    sr -= radius[i] * vel[3 * i + 2, col] + radius[j] * vel[3 * j + 2, col]
                    row = 2
                    if col == 0:
                        hr += affine[k, 0]
                        sr += affine[k, 1]
                        row = 3
                    fx = k_eff[k, 0] * hr * nx + k_eff[k, 1] * sr * tx
                    fy = k_eff[k, 0] * hr * ny + k_eff[k, 1] * sr * ty
                    out[row, 0] += sep[k, 0] * fx
                    out[row, 1] += 0.5 * (sep[k, 0] * fy + sep[k, 1] * fx)
                    out[row, 2] += sep[k, 1] * fy
    for a in range(4):
        for q in range(3):
            out[a, q] *= SIX_PI / area
    out[0, 1] += 1.0  # solvent, viscosity 1
    return out


@njit(cache=True)
def lubrication_pair_forces(pi, pj, coef, sep, sq, lg, inter, vel, shear_rate):
    """Lubrication force on i from j (M, 2) for non-affine velocities vel (3N,) at `shear_rate`.

    f = -(R^pair v)_i + gammadot (R_FE : E)_i; the force on j from i is its negative (the
    leading-order Jeffrey-Onishi functions conserve momentum pairwise)."""
    m = pi.shape[0]
    out = np.zeros((m, 2))
    blocks = np.empty((4, 3, 3))
    for k in range(m):
        if not inter[k]:
            continue
        i = pi[k]
        j = pj[k]
        c = coef[k]
        r = math.sqrt(sep[k, 0] ** 2 + sep[k, 1] ** 2)
        nx = sep[k, 0] / r
        ny = sep[k, 1] / r
        lub.pair_blocks(c, sq[k], lg[k], nx, ny, blocks)
        fix, fiy, _, _, _, _ = lub.strain_forces(c, sq[k], lg[k], nx, ny)
        for a in range(2):
            acc = 0.0
            for b in range(3):
                acc += blocks[0, a, b] * vel[3 * i + b] + blocks[1, a, b] * vel[3 * j + b]
            out[k, a] = -acc
        out[k, 0] += shear_rate * fix
        out[k, 1] += shear_rate * fiy
    return out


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


def snapshot_lfdem_stress(snap, radius, sigma, model=None, solver="auto", kn=None) -> dict:
    """LF_DEM's stress groups (and ours) of a stored configuration: a sim.nc Snapshot (ours, or an
    LF_DEM import) re-evaluated explicitly under the imposed stress `sigma` (sigma0).

    The tangential springs are set from the stored contact forces (tangential part / (kt abar)), so
    the contact forces are those stored: for a run with implicit springs they include the step's
    increment, and the explicit evaluation then has that step's velocities and shear rate (its
    right-hand side holds the whole contact force). Returns {"lfdem": lfdem_stress_parts, "ours":
    {hydro, repulsive, contact}, "shear_rate", "velocity" (N, 3 non-affine)}. `kn`: the run's normal
    stiffness (sim.nc attribute kn) where the model's rule does not give it from sigma (tuned)."""
    from forcespace.simulate.integrator import System
    from forcespace.simulate.params import IntegratorParameters, ModelParameters, kn_of

    model = model or ModelParameters()
    if kn is not None:
        model = dataclasses.replace(model, contact_stiffness="fixed", kn=float(kn))
    radius = np.asarray(radius, float)
    pos = np.array(snap.position, float)
    system = System(radius, snap.box, sigma, model, IntegratorParameters(solver=solver))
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
