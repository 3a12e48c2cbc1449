"""Near-field lubrication between two discs of a monolayer (spheres in a plane), leading terms.

Jeffrey and Onishi (1984) two-sphere resistance functions, singular parts only: squeeze X^A, X^G,
X^M ~ 1/xi; shear/pump Y^A, Y^B, Y^C, Y^G, Y^H, Y^M ~ log(1/xi), with xi = 2 h / (a_i + a_j),
regularised xi -> xi + delta, zero beyond `lub_max_gap`, held at xi = 0 in contact. Coefficient
normalisations (lengths in a, resistances divided by 6 pi eta0): A by a_i, B by (2/3) a_i^2,
C by (4/3) a_i^3, G by (2/3) a_i^2, H by (4/3) a_i^3, M by (10/9) a_i^3; the "12" functions by the
corresponding powers of (a_i + a_j)/2, as in JO's Eqs. (1.5)-(1.7) and LF_DEM.

2D reduction: unknowns (u_x, u_y, omega_z) per particle, n = unit vector from i to j in the plane,
t = (-n_y, n_x). Force and torque on the pair from lubrication are -R v + R_FE : E with v the
velocities relative to the imposed flow; every function here is per unit shear rate of the
simple shear u = gammadot y e_x (E_xy = E_yx = 1/2).

Index convention of the 4-vectors: 0 = ii, 1 = ij, 2 = ji, 3 = jj (alpha beta of JO).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# rows of the coefficient table
XA, YA, YB, YC, XG, YG, YH, XM, YM = range(9)


@njit(cache=True)
def _g(lam):
    """Jeffrey-Onishi g-functions of the size ratio lam = a_j / a_i."""
    l1 = lam + 1.0
    g1_xa = 2 * lam * lam / l1**3
    g2_ya = (4.0 / 15) * lam * (2 + lam + 2 * lam * lam) / l1**3
    g2_yb = -(1.0 / 5) * lam * (4 + lam) / l1**2
    g2_yc = (2.0 / 5) * lam / l1
    g4_yc = (4.0 / 5) * lam * lam / l1**4
    g1_xg = 3 * lam * lam / l1**3
    g2_yg = (1.0 / 10) * lam * (4 - lam + 7 * lam * lam) / l1**3
    g2_yh = (1.0 / 10) * lam * (2 - lam) / l1**2
    g5_yh = (1.0 / 20) * lam * lam * (1 + 7 * lam) / l1**2
    g1_xm = (6.0 / 5) * lam * lam / l1**3
    g4_xm = (6.0 / 5) * lam**3 / l1**3
    g2_ym = (6.0 / 25) * lam * (1 - lam + 4 * lam * lam) / l1**3
    g5_ym = (3.0 / 50) * lam * lam * (7 - 10 * lam + 7 * lam * lam) / l1**3
    return (g1_xa, g2_ya, g2_yb, g2_yc, g4_yc, g1_xg, g2_yg, g2_yh, g5_yh, g1_xm, g4_xm, g2_ym, g5_ym)


@njit(cache=True)
def pair_coefficients(a0, a1):
    """Gap-independent coefficients c[function, alpha beta] (9 x 4) for radii a0 = a_i, a1 = a_j."""
    c = np.zeros((9, 4))
    lam = a1 / a0
    ro = a0 + a1
    ro12 = ro / 2
    lp1 = 1 + lam
    g = _g(lam)
    gi = _g(1 / lam)
    # X^A, Y^A: X_12 = -(2/(1+lam)) X_11 at leading order; X_22(lam) = X_11(1/lam)
    c[XA, 0] = a0 * g[0]
    c[XA, 1] = ro12 * (-2 / lp1) * g[0]
    c[XA, 2] = c[XA, 1]
    c[XA, 3] = a1 * gi[0]
    c[YA, 0] = a0 * g[1]
    c[YA, 1] = ro12 * (-2 / lp1) * g[1]
    c[YA, 2] = c[YA, 1]
    c[YA, 3] = a1 * gi[1]
    # Y^B: Y_21(lam) = -Y_12(1/lam), Y_22(lam) = -Y_11(1/lam)
    c[YB, 0] = a0 * a0 * (2.0 / 3) * g[2]
    c[YB, 1] = ro * ro / 6 * (-4 / lp1**2) * g[2]
    c[YB, 2] = ro * ro / 6 * (4 * lam * lam / lp1**2) * gi[2]
    c[YB, 3] = -a1 * a1 * (2.0 / 3) * gi[2]
    # Y^C
    c[YC, 0] = a0**3 * (4.0 / 3) * g[3]
    c[YC, 1] = ro**3 / 6 * g[4]
    c[YC, 2] = c[YC, 1]
    c[YC, 3] = a1**3 * (4.0 / 3) * gi[3]
    # X^G, Y^G (like B)
    c[XG, 0] = a0 * a0 * (2.0 / 3) * g[5]
    c[XG, 1] = ro * ro / 6 * (-4 / lp1**2) * g[5]
    c[XG, 2] = ro * ro / 6 * (4 * lam * lam / lp1**2) * gi[5]
    c[XG, 3] = -a1 * a1 * (2.0 / 3) * gi[5]
    c[YG, 0] = a0 * a0 * (2.0 / 3) * g[6]
    c[YG, 1] = ro * ro / 6 * (-4 / lp1**2) * g[6]
    c[YG, 2] = ro * ro / 6 * (4 * lam * lam / lp1**2) * gi[6]
    c[YG, 3] = -a1 * a1 * (2.0 / 3) * gi[6]
    # Y^H: Y_21(lam) = Y_12(1/lam)
    c[YH, 0] = a0**3 * (4.0 / 3) * g[7]
    c[YH, 1] = ro**3 / 6 * (8 / lp1**3) * g[8]
    c[YH, 2] = ro**3 / 6 * (8 * lam**3 / lp1**3) * gi[8]
    c[YH, 3] = a1**3 * (4.0 / 3) * gi[7]
    # X^M, Y^M
    c[XM, 0] = a0**3 * (10.0 / 9) * g[9]
    c[XM, 1] = ro**3 * (5.0 / 36) * (8 / lp1**3) * g[10]
    c[XM, 2] = c[XM, 1]
    c[XM, 3] = a1**3 * (10.0 / 9) * gi[9]
    c[YM, 0] = a0**3 * (10.0 / 9) * g[11]
    c[YM, 1] = ro**3 * (5.0 / 36) * (8 / lp1**3) * g[12]
    c[YM, 2] = c[YM, 1]
    c[YM, 3] = a1**3 * (10.0 / 9) * gi[11]
    return c


@njit(cache=True)
def gap_functions(xi, delta, xi_max, shift, tangential):
    """(1/xi, log 1/xi) factors of the squeeze and shear modes at reduced gap xi (clipped at 0).

    Zero at and beyond xi_max. With `shift` the squeeze factor is 1/(xi+delta) - 1/(xi_max+delta)
    (continuous at the cutoff, LF_DEM); the log factor is dropped where 1/(xi+delta) <= 1."""
    if xi >= xi_max:
        return 0.0, 0.0
    x = max(xi, 0.0)
    inv = 1.0 / (x + delta)
    sq = inv - 1.0 / (xi_max + delta) if shift else inv
    lg = math.log(inv) if (tangential and inv > 1.0) else 0.0
    return sq, lg


@njit(cache=True)
def pair_blocks(c, sq, lg, nx, ny, out):
    """Resistance blocks out[ab, 3, 3] (ab = ii, ij, ji, jj) on (u_x, u_y, omega) of the pair."""
    tx = -ny
    ty = nx
    for ab in range(4):
        xa = c[XA, ab] * sq
        ya = c[YA, ab] * lg
        yc = c[YC, ab] * lg
        # B couples U_alpha with Omega_beta through Y^B_{beta alpha}
        yb_ab = c[YB, ab] * lg
        ba = (0, 2, 1, 3)[ab]
        yb_ba = c[YB, ba] * lg
        out[ab, 0, 0] = xa * nx * nx + ya * (1 - nx * nx)
        out[ab, 0, 1] = (xa - ya) * nx * ny
        out[ab, 1, 0] = out[ab, 0, 1]
        out[ab, 1, 1] = xa * ny * ny + ya * (1 - ny * ny)
        out[ab, 0, 2] = -yb_ba * tx
        out[ab, 1, 2] = -yb_ba * ty
        out[ab, 2, 0] = -yb_ab * tx
        out[ab, 2, 1] = -yb_ab * ty
        out[ab, 2, 2] = yc


@njit(cache=True)
def strain_forces(c, sq, lg, nx, ny):
    """Force (2) and torque on i and on j from the imposed simple shear at unit rate (R_FE : E)."""
    nne = nx * ny
    en_x = 0.5 * ny
    en_y = 0.5 * nx
    xg_i = (c[XG, 0] + c[XG, 2]) * sq
    xg_j = (c[XG, 1] + c[XG, 3]) * sq
    yg_i = (c[YG, 0] + c[YG, 2]) * lg
    yg_j = (c[YG, 1] + c[YG, 3]) * lg
    yh_i = (c[YH, 0] + c[YH, 2]) * lg
    yh_j = (c[YH, 1] + c[YH, 3]) * lg
    ci = (xg_i - 2 * yg_i) * nne
    cj = (xg_j - 2 * yg_j) * nne
    fix = ci * nx + 2 * yg_i * en_x
    fiy = ci * ny + 2 * yg_i * en_y
    fjx = cj * nx + 2 * yg_j * en_x
    fjy = cj * ny + 2 * yg_j * en_y
    # -2 Y^H (n.E) x n, z component: (n.E) x n = (n_y^2 - n_x^2) / 2
    rot = nx * nx - ny * ny
    return fix, fiy, yh_i * rot, fjx, fjy, yh_j * rot


@njit(cache=True)
def stresslet_velocity(c, sq, lg, nx, ny, vi, vj, h_coefficient):
    """Stresslets (xx, xy, yy) on i and j from the non-affine velocities vi, vj = (u_x, u_y, omega).

    S = -R_SU v (JO's G and H). `h_coefficient` is YH (row 6, physical) or YM (row 8, the
    coefficient LF_DEM uses for the rotation term). Returns a 6-tuple (S_i, S_j)."""
    nn0 = nx * nx
    nn1 = nx * ny
    nn2 = ny * ny
    nvi = nx * vi[0] + ny * vi[1]
    nvj = nx * vj[0] + ny * vj[1]
    a_i = -(c[XG, 0] * nvi + c[XG, 1] * nvj) * sq
    a_j = -(c[XG, 2] * nvi + c[XG, 3] * nvj) * sq
    si0, si1, si2 = a_i * nn0, a_i * nn1, a_i * nn2
    sj0, sj1, sj2 = a_j * nn0, a_j * nn1, a_j * nn2
    if lg == 0.0:
        return si0, si1, si2, sj0, sj1, sj2
    # sym(n v) - (n.v) nn
    ti0 = nx * vi[0] - nvi * nn0
    ti1 = 0.5 * (nx * vi[1] + ny * vi[0]) - nvi * nn1
    ti2 = ny * vi[1] - nvi * nn2
    tj0 = nx * vj[0] - nvj * nn0
    tj1 = 0.5 * (nx * vj[1] + ny * vj[0]) - nvj * nn1
    tj2 = ny * vj[1] - nvj * nn2
    # sym(n, t) with t = (-n_y, n_x): (-n_x n_y, (n_x^2 - n_y^2)/2, n_x n_y)
    nt0 = -nx * ny
    nt1 = 0.5 * (nx * nx - ny * ny)
    nt2 = nx * ny
    gi0 = -2 * c[YG, 0] * lg
    gi1 = -2 * c[YG, 1] * lg
    gj0 = -2 * c[YG, 2] * lg
    gj1 = -2 * c[YG, 3] * lg
    hi = -2 * (c[h_coefficient, 0] * vi[2] + c[h_coefficient, 1] * vj[2]) * lg
    hj = -2 * (c[h_coefficient, 2] * vi[2] + c[h_coefficient, 3] * vj[2]) * lg
    si0 += gi0 * ti0 + gi1 * tj0 + hi * nt0
    si1 += gi0 * ti1 + gi1 * tj1 + hi * nt1
    si2 += gi0 * ti2 + gi1 * tj2 + hi * nt2
    sj0 += gj0 * ti0 + gj1 * tj0 + hj * nt0
    sj1 += gj0 * ti1 + gj1 * tj1 + hj * nt1
    sj2 += gj0 * ti2 + gj1 * tj2 + hj * nt2
    return si0, si1, si2, sj0, sj1, sj2


@njit(cache=True)
def stresslet_strain(c, sq, lg, nx, ny):
    """Stresslets (xx, xy, yy) on i and j from the imposed simple shear at unit rate (R_SE : E);
    a 6-tuple (S_i, S_j)."""
    nne = nx * ny
    nn0 = nx * nx
    nn1 = nx * ny
    nn2 = ny * ny
    en_x = 0.5 * ny
    en_y = 0.5 * nx
    # 2 (sym(n, E.n) - (nnE) nn)
    q0 = 2 * (nx * en_x - nne * nn0)
    q1 = 2 * (0.5 * (nx * en_y + ny * en_x) - nne * nn1)
    q2 = 2 * (ny * en_y - nne * nn2)
    xi_ = 1.5 * nne * (c[XM, 0] + c[XM, 1]) * sq
    xj_ = 1.5 * nne * (c[XM, 2] + c[XM, 3]) * sq
    yi_ = (c[YM, 0] + c[YM, 1]) * lg
    yj_ = (c[YM, 2] + c[YM, 3]) * lg
    return (
        xi_ * nn0 + yi_ * q0,
        xi_ * nn1 + yi_ * q1,
        xi_ * nn2 + yi_ * q2,
        xj_ * nn0 + yj_ * q0,
        xj_ * nn1 + yj_ * q1,
        xj_ * nn2 + yj_ * q2,
    )
