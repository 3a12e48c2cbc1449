"""Box, Lees-Edwards images and Verlet neighbour lists (cell lists) in 2D.

Box [0, Lx) x [0, Ly), x the flow and y the gradient direction. The Lees-Edwards `shift` is the
x offset of the image above (in a, kept in [0, Lx)); it grows by gammadot Ly per unit time. The
imposed flow is u_inf = gammadot (y - Ly/2, 0) and omega_inf = -gammadot/2, so velocities
relative to it (non-affine) are the same for a particle and all its images.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def min_image(dx, dy, lx, ly, shift):
    """Minimum-image vector (dx, dy) = r_j - r_i under Lees-Edwards; also the y crossing (-1, 0, 1).

    crossing = +1 means j's image above was used (j seen at y_j + Ly, x_j + shift)."""
    crossing = 0
    if dy > 0.5 * ly:
        dy -= ly
        dx -= shift
        crossing = -1
    elif dy < -0.5 * ly:
        dy += ly
        dx += shift
        crossing = 1
    dx -= lx * np.floor(dx / lx + 0.5)
    return dx, dy, crossing


@njit(cache=True)
def wrap_positions(pos, lx, ly, shift):
    """Bring positions back into the box in place, crossing y moves x by the shift."""
    for i in range(pos.shape[0]):
        while pos[i, 1] >= ly:
            pos[i, 1] -= ly
            pos[i, 0] -= shift
        while pos[i, 1] < 0.0:
            pos[i, 1] += ly
            pos[i, 0] += shift
        pos[i, 0] -= lx * np.floor(pos[i, 0] / lx)
        if pos[i, 0] >= lx:  # round-off at the upper edge
            pos[i, 0] -= lx


@njit(cache=True)
def _cell_lists(pos, lx, ly, ncx, ncy):
    n = pos.shape[0]
    head = -np.ones(ncx * ncy, np.int64)
    nxt = -np.ones(n, np.int64)
    for i in range(n):
        cx = min(int(pos[i, 0] / lx * ncx), ncx - 1)
        cy = min(int(pos[i, 1] / ly * ncy), ncy - 1)
        c = cy * ncx + cx
        nxt[i] = head[c]
        head[c] = i
    return head, nxt


@njit(cache=True)
def _pairs_brute(pos, radius, lx, ly, shift, xi_max, extra):
    n = pos.shape[0]
    out_i = []
    out_j = []
    for i in range(n):
        for j in range(i + 1, n):
            dx, dy, _ = min_image(pos[j, 0] - pos[i, 0], pos[j, 1] - pos[i, 1], lx, ly, shift)
            asum = radius[i] + radius[j]
            if np.sqrt(dx * dx + dy * dy) - asum < 0.5 * xi_max * asum + extra:
                out_i.append(i)
                out_j.append(j)
    return out_i, out_j


@njit(cache=True)
def _pairs_cells(pos, radius, lx, ly, shift, xi_max, extra, rc):
    n = pos.shape[0]
    ncx = int(lx / rc)
    ncy = int(ly / rc)
    wx = lx / ncx
    head, nxt = _cell_lists(pos, lx, ly, ncx, ncy)
    out_i = []
    out_j = []
    for i in range(n):
        cy = min(int(pos[i, 1] / ly * ncy), ncy - 1)
        for dcy in range(-1, 2):
            row = cy + dcy
            xc = pos[i, 0]
            if row >= ncy:  # neighbours are images above: x_j + shift near x_i
                row -= ncy
                xc -= shift
            elif row < 0:
                row += ncy
                xc += shift
            c0 = int(np.floor((xc - rc) / wx))
            c1 = int(np.floor((xc + rc) / wx))
            if c1 - c0 + 1 > ncx:
                c1 = c0 + ncx - 1
            for cc in range(c0, c1 + 1):
                col = cc % ncx
                j = head[row * ncx + col]
                while j >= 0:
                    if j > i:
                        dx, dy, _ = min_image(pos[j, 0] - pos[i, 0], pos[j, 1] - pos[i, 1], lx, ly, shift)
                        asum = radius[i] + radius[j]
                        if np.sqrt(dx * dx + dy * dy) - asum < 0.5 * xi_max * asum + extra:
                            out_i.append(i)
                            out_j.append(j)
                    j = nxt[j]
    return out_i, out_j


def neighbour_pairs(pos, radius, box, shift, xi_max, skin):
    """Pairs (i < j) whose surface gap is below xi_max (a_i + a_j)/2 + skin, sorted by (i, j).

    Cell list under Lees-Edwards (rows across the y boundary are searched at x shifted by the
    image offset); O(N). Falls back to all pairs when the box holds fewer than 3 cells a side.

    pos (N, 2), radius (N,) and box (2,) in a, shift, xi_max and skin in a; returns pi and pj (M,) ints.
    """
    lx, ly = float(box[0]), float(box[1])
    amax = float(np.max(radius))
    rc = 2 * amax * (1 + 0.5 * xi_max) + skin
    pos = np.ascontiguousarray(pos, dtype=np.float64)
    radius = np.ascontiguousarray(radius, dtype=np.float64)
    if int(lx / rc) >= 3 and int(ly / rc) >= 3:
        pi, pj = _pairs_cells(pos, radius, lx, ly, float(shift), float(xi_max), float(skin), rc)
    else:
        pi, pj = _pairs_brute(pos, radius, lx, ly, float(shift), float(xi_max), float(skin))
    pi = np.asarray(pi, dtype=np.int64).reshape(-1)
    pj = np.asarray(pj, dtype=np.int64).reshape(-1)
    order = np.lexsort((pj, pi))
    return pi[order], pj[order]


@njit(cache=True)
def pair_geometry(pos, radius, pi, pj, lx, ly, shift):
    """Separation d = r_j - r_i (minimum image), distance, unit normal i->j, surface gap, crossing."""
    m = pi.shape[0]
    sep = np.empty((m, 2))
    dist = np.empty(m)
    nrm = np.empty((m, 2))
    gap = np.empty(m)
    cross = np.empty(m, np.int64)
    for k in range(m):
        i = pi[k]
        j = pj[k]
        dx, dy, c = min_image(pos[j, 0] - pos[i, 0], pos[j, 1] - pos[i, 1], lx, ly, shift)
        r = np.sqrt(dx * dx + dy * dy)
        sep[k, 0] = dx
        sep[k, 1] = dy
        dist[k] = r
        nrm[k, 0] = dx / r
        nrm[k, 1] = dy / r
        gap[k] = r - radius[i] - radius[j]
        cross[k] = c
    return sep, dist, nrm, gap, cross
