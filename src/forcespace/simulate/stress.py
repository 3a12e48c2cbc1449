"""Particle stress of the pair model: its hydrodynamic, repulsive and contact parts (docs/physics.md
"Stress").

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
returned as (xx, xy, yy). LF_DEM's split of the same total: `forcespace.simulate.lfdem.stress`.
"""

from __future__ import annotations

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
