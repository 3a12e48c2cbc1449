"""The resistance matrix R_FU (3N x 3N, SPD) and its right-hand sides (the sparse solve and the
solver's BLAS probing: `forcespace.simulate.solver`).

R = one-body Stokes drag (a_i on u, (4/3) a_i^3 on omega) + the pair lubrication blocks. The
matrix is assembled directly into CSC with a fixed sparsity pattern per neighbour list: slot
values are computed in numba and scattered by a precomputed permutation; pairs of the list
outside the lubrication cutoff keep zero entries, so the solver's symbolic analysis (fill-reducing
ordering) is reused until the list is rebuilt.

Right-hand sides (columns): 0 = R_FE : E for the simple shear at unit rate, 1 = repulsive
forces, 2 = contact forces and torques; the solutions are the non-affine velocities per unit
shear rate and those driven by each force, as LF_DEM's stress decomposition needs.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numba import njit

from forcespace.simulate import lubrication as lub
from forcespace.simulate.contacts import contact_forces
from forcespace.simulate.geometry import min_image
from forcespace.simulate.repulsion import repulsive_magnitude


def coefficient_table(radius, pi, pj):
    """Jeffrey-Onishi coefficients c[pair, function, alpha beta] for the pairs of a list.

    radius (N,) in a, pi and pj (M,) ints; returns (M, 9, 4), each function's coefficients in its power of a
    (6 pi eta0 divided out, docs/physics.md "Units").
    """
    return _coefficient_table(np.asarray(radius, float), pi, pj)


@njit(cache=True)
def _coefficient_table(radius, pi, pj):
    m = pi.shape[0]
    out = np.empty((m, 9, 4))
    for k in range(m):
        out[k] = lub.pair_coefficients(radius[pi[k]], radius[pj[k]])
    return out


class Pattern:
    """CSC structure of R for one neighbour list: indptr, indices and slot -> data position."""

    def __init__(self, n, pi, pj):
        rows, cols = _slot_rows_cols(n, pi, pj)
        nslot = rows.size
        coo = sp.coo_matrix((np.arange(1, nslot + 1, dtype=float), (rows, cols)), shape=(3 * n, 3 * n))
        csc = coo.tocsc()
        csc.sort_indices()
        self.n = n
        self.shape = (3 * n, 3 * n)
        self.indptr = csc.indptr.astype(np.int32)
        self.indices = csc.indices.astype(np.int32)
        # data position of each slot
        self.position = np.empty(nslot, np.int64)
        self.position[csc.data.astype(np.int64) - 1] = np.arange(nslot)
        self.nslot = nslot

    def matrix(self, slot_values):
        data = np.empty(self.nslot)
        data[self.position] = slot_values
        return sp.csc_matrix((data, self.indices, self.indptr), shape=self.shape)


def _slot_rows_cols(n, pi, pj):
    bi, bj = np.meshgrid(np.arange(3), np.arange(3), indexing="ij")
    bi, bj = bi.ravel(), bj.ravel()
    p = np.arange(n)
    rows = [(3 * p[:, None] + bi).ravel()]
    cols = [(3 * p[:, None] + bj).ravel()]
    rows += [(3 * pi[:, None] + bi).ravel(), (3 * pj[:, None] + bi).ravel()]
    cols += [(3 * pj[:, None] + bj).ravel(), (3 * pi[:, None] + bj).ravel()]
    # order: diagonal blocks (9 per particle), then per pair 9 slots (i,j) and 9 slots (j,i)
    r_pair = np.stack([rows[1].reshape(-1, 9), rows[2].reshape(-1, 9)], axis=1).ravel()
    c_pair = np.stack([cols[1].reshape(-1, 9), cols[2].reshape(-1, 9)], axis=1).ravel()
    return np.concatenate([rows[0], r_pair]), np.concatenate([cols[0], c_pair])


@njit(cache=True)
def assemble(
    pos,
    radius,
    pi,
    pj,
    coef,
    lx,
    ly,
    shift,
    delta,
    xi_max,
    shift_sq,
    tangential,
    rep_length,
    rep_scaled,
    spring,
    kn,
    kt,
    mu,
    dt,
    slide,
    normal_weight=0.0,
):
    """Slot values of R, right-hand sides (3N, 3) and the pair state of one configuration.

    With dt > 0 the tangential springs are implicit (backward Euler over the step about to be
    taken): their stiffness dt kt abar g_s g_s^T joins R, with g_s the generalised direction of the
    tangential stretch, and the stretching by the imposed flow moves to the rate-proportional
    right-hand side. Sliding contacts (and those flagged in `slide`, +-1, which would pass the
    Coulomb limit within the step) have no tangential stiffness: their force is +-mu F_n; a
    sliding contact flagged 2 (its slip reverses) sticks with the spring at the limit. With
    `normal_weight` theta > 0 the normal springs are implicit too: their force over the step is
    F_n - theta dt kn abar dh/dt (1: backward Euler, 0.5: trapezoidal).

    The one-body drag comes first (`_add_drag`), then per pair within the lubrication cutoff, in
    this order: the lubrication blocks (`lub.pair_blocks`, `_add_pair_blocks`) and strain forces
    (`_add_strain_forces`), the repulsion (`_add_repulsion`), the contact force with the Coulomb
    flags (`_contact_state`, `_add_contact_forces`) and, with dt > 0, the implicit tangential
    spring (`_add_implicit_spring`). The helpers are inlined (numba IR inlining): as calls, or
    with `lub.pair_blocks` inside one of them, assembly is 3-33 % slower at N = 500.

    Returns vals, rhs, sep (M, 2), gap (M), sq (M), lg (M), f_rep (M, magnitude), f_n (M),
    f_t (M), spring (M, clipped), state (M), interacting (M, bool), k_eff (M, 2: normal and
    tangential stiffness times dt), affine (M, 2: gap and stretch rates per unit shear rate)."""
    n = pos.shape[0]
    m = pi.shape[0]
    vals = np.zeros(9 * n + 18 * m)
    rhs = np.zeros((3 * n, 3))
    sep = np.empty((m, 2))
    gap = np.empty(m)
    sq = np.zeros(m)
    lg = np.zeros(m)
    frep = np.zeros(m)
    fn = np.zeros(m)
    ft = np.zeros(m)
    s_out = np.zeros(m)
    state = np.zeros(m, np.int64)
    inter = np.zeros(m, np.bool_)
    k_eff = np.zeros((m, 2))
    affine = np.zeros((m, 2))
    _add_drag(n, radius, vals)
    blocks = np.empty((4, 3, 3))
    for k in range(m):
        i = pi[k]
        j = pj[k]
        ai = radius[i]
        aj = radius[j]
        dx, dy, _ = min_image(pos[j, 0] - pos[i, 0], pos[j, 1] - pos[i, 1], lx, ly, shift)
        r = np.sqrt(dx * dx + dy * dy)
        sep[k, 0] = dx
        sep[k, 1] = dy
        h = r - ai - aj
        gap[k] = h
        xi = 2.0 * h / (ai + aj)
        if xi >= xi_max:
            continue
        inter[k] = True
        nx = dx / r
        ny = dy / r
        s_q, l_g = lub.gap_functions(xi, delta, xi_max, shift_sq, tangential)
        sq[k] = s_q
        lg[k] = l_g
        base = 9 * n + 18 * k
        c = coef[k]
        lub.pair_blocks(c, s_q, l_g, nx, ny, blocks)
        _add_pair_blocks(vals, i, j, base, blocks)
        _add_strain_forces(rhs, i, j, c, s_q, l_g, nx, ny)
        fr = repulsive_magnitude(h, ai, aj, rep_length, rep_scaled)
        frep[k] = fr
        _add_repulsion(rhs, i, j, fr, nx, ny)
        f_n, f_t, s_k, st = _contact_state(h, ai, aj, spring[k], kn, kt, mu, slide[k])
        fn[k] = f_n
        ft[k] = f_t
        s_out[k] = s_k
        state[k] = st
        if st > 0:
            _add_contact_forces(rhs, i, j, ai, aj, f_n, f_t, nx, ny)
            if dt > 0:
                kn_implicit = normal_weight * kn
                _add_implicit_spring(
                    vals, rhs, k_eff, affine, k, i, j, base, ai, aj, nx, ny, dy, st, dt, kn_implicit, kt
                )
    return vals, rhs, sep, gap, sq, lg, frep, fn, ft, s_out, state, inter, k_eff, affine


@njit(cache=True, inline="always")
def _add_drag(n, radius, vals):
    """One-body Stokes drag on the diagonal blocks: a_i on u, (4/3) a_i^3 on omega."""
    for p in range(n):
        a = radius[p]
        vals[9 * p + 0] = a
        vals[9 * p + 4] = a
        vals[9 * p + 8] = (4.0 / 3.0) * a * a * a


@njit(cache=True, inline="always")
def _add_pair_blocks(vals, i, j, base, blocks):
    """The pair's lubrication blocks (`lub.pair_blocks`) into R: the diagonal ones added to i's
    and j's, the off-diagonal ones in the pair's 18 slots from `base`."""
    for a_ in range(3):
        for b_ in range(3):
            vals[9 * i + 3 * a_ + b_] += blocks[0, a_, b_]
            vals[9 * j + 3 * a_ + b_] += blocks[3, a_, b_]
            vals[base + 3 * a_ + b_] = blocks[1, a_, b_]
            vals[base + 9 + 3 * a_ + b_] = blocks[2, a_, b_]


@njit(cache=True, inline="always")
def _add_strain_forces(rhs, i, j, c, s_q, l_g, nx, ny):
    """The pair's R_FE : E (simple shear at unit rate) in right-hand side 0."""
    fix, fiy, ti, fjx, fjy, tj = lub.strain_forces(c, s_q, l_g, nx, ny)
    rhs[3 * i, 0] += fix
    rhs[3 * i + 1, 0] += fiy
    rhs[3 * i + 2, 0] += ti
    rhs[3 * j, 0] += fjx
    rhs[3 * j + 1, 0] += fjy
    rhs[3 * j + 2, 0] += tj


@njit(cache=True, inline="always")
def _add_repulsion(rhs, i, j, fr, nx, ny):
    """Repulsive force of magnitude fr along n (i -> j) in right-hand side 1."""
    rhs[3 * i, 1] -= fr * nx
    rhs[3 * i + 1, 1] -= fr * ny
    rhs[3 * j, 1] += fr * nx
    rhs[3 * j + 1, 1] += fr * ny


@njit(cache=True, inline="always")
def _contact_state(h, ai, aj, spring_k, kn, kt, mu, slide_k):
    """Contact forces f_n, f_t, the clipped spring and the state (0 none, 1 sticks, 2 slides),
    with the Coulomb flags of a re-solve applied."""
    f_n, f_t, s_k, st = contact_forces(h, ai, aj, spring_k, kn, kt, mu)
    if st == 1 and (slide_k == 1.0 or slide_k == -1.0):  # would pass mu F_n in the step
        f_t = slide_k * mu * f_n
        s_k = f_t / (kt * 0.5 * (ai + aj)) if kt > 0 else 0.0
        st = 2
    elif st == 2 and slide_k == 2.0:  # at the limit but its slip reverses: sticks
        st = 1
    return f_n, f_t, s_k, st


@njit(cache=True, inline="always")
def _add_contact_forces(rhs, i, j, ai, aj, f_n, f_t, nx, ny):
    """Contact forces and torques in right-hand side 2."""
    # on i: -F_n n + F_t t; on j the opposite; torques a_i F_t and a_j F_t
    tx = -ny
    ty = nx
    rhs[3 * i, 2] += -f_n * nx + f_t * tx
    rhs[3 * i + 1, 2] += -f_n * ny + f_t * ty
    rhs[3 * j, 2] -= -f_n * nx + f_t * tx
    rhs[3 * j + 1, 2] -= -f_n * ny + f_t * ty
    rhs[3 * i + 2, 2] += ai * f_t
    rhs[3 * j + 2, 2] += aj * f_t


@njit(cache=True, inline="always")
def _add_implicit_spring(vals, rhs, k_eff, affine, k, i, j, base, ai, aj, nx, ny, dy, st, dt, kn, kt):
    """Backward-Euler springs of contact k over the step: their stiffness times dt joins R, and
    the stretching by the imposed flow moves to right-hand side 0; k_eff[k] and affine[k] are set.
    kn = 0 keeps the normal spring explicit: the Coulomb bound mu F_n of the tangential force is
    then exact over the step, and the step stays below the normal spring's relaxation time."""
    tx = -ny
    ty = nx
    abar = 0.5 * (ai + aj)
    kn_dt = dt * kn * abar
    kt_dt = dt * kt * abar if st == 1 else 0.0
    k_eff[k, 0] = kn_dt
    k_eff[k, 1] = kt_dt
    # gap rate = g_h . v + gammadot h_aff; stretch rate = g_s . v + gammadot s_aff
    h_aff = nx * dy
    s_aff = tx * dy + abar
    affine[k, 0] = h_aff
    affine[k, 1] = s_aff
    gh = (-nx, -ny, 0.0, nx, ny, 0.0)
    gs = (-tx, -ty, -ai, tx, ty, -aj)
    dof = (3 * i, 3 * i + 1, 3 * i + 2, 3 * j, 3 * j + 1, 3 * j + 2)
    for a_ in range(6):
        rhs[dof[a_], 0] -= kn_dt * h_aff * gh[a_] + kt_dt * s_aff * gs[a_]
        for b_ in range(6):
            kv = kn_dt * gh[a_] * gh[b_] + kt_dt * gs[a_] * gs[b_]
            pa, pb = a_ // 3, b_ // 3
            ra, rb = a_ % 3, b_ % 3
            if pa == 0 and pb == 0:
                vals[9 * i + 3 * ra + rb] += kv
            elif pa == 1 and pb == 1:
                vals[9 * j + 3 * ra + rb] += kv
            elif pa == 0:
                vals[base + 3 * ra + rb] += kv
            else:
                vals[base + 9 + 3 * ra + rb] += kv
