"""Random initial configurations: bidisperse discs at area fraction phi, seeded, without overlap.

Radii a = 1 and `size_ratio` with equal area fractions (N_small a_s^2 = N_large a_l^2 to the
nearest integer), square box of side L from phi = sum(pi a_i^2) / L^2. Centres are drawn
uniformly (numpy PCG64 from the seed), then overlaps are removed by steepest descent of the
harmonic overlap energy of slightly inflated discs (factor 1 + `margin`), so that every gap is
positive at the start; this is LF_DEM's own recipe in spirit. Deterministic for a given seed.
The descent stops once the inflated discs overlap by less than `RELAXED` (a), which leaves every
gap at least margin (a_i + a_j) - RELAXED: at phi = 0.8 that is 300-500 sweeps, where a descent
to exactly zero never ends (it stalls at round-off, 3e-13 a) and ran all 2,000 sweeps, 8 s at
N = 2000.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from forcespace.simulate.geometry import neighbour_pairs, wrap_positions


def bidisperse_radii(n: int, size_ratio: float = 1.4) -> np.ndarray:
    """Radii (a) of n discs: small first, equal area fractions of both sizes.

    Returns (n,) in a.
    """
    n_large = int(round(n / (1 + size_ratio**2)))
    return np.r_[np.ones(n - n_large), np.full(n_large, size_ratio)]


def box_side(radius, phi: float) -> float:
    """Side (a) of the square box holding discs of radii `radius` (N,) in a at area fraction phi
    (dimensionless)."""
    return math.sqrt(float(np.sum(np.pi * radius**2)) / phi)


#: overlap (a) of the inflated discs at which the descent stops
RELAXED = 1e-8


@njit(cache=True)
def _relax(pos, radius, pi, pj, lx, ly, inflate, iterations, tol):
    """Steepest descent on sum (overlap)^2 / 2 of the inflated discs over a fixed pair list, until
    the largest overlap is below `tol` (a); returns it."""
    n = pos.shape[0]
    worst = 0.0
    for _ in range(iterations):
        move = np.zeros((n, 2))
        worst = 0.0
        for k in range(pi.shape[0]):
            i = pi[k]
            j = pj[k]
            dx = pos[j, 0] - pos[i, 0]
            dy = pos[j, 1] - pos[i, 1]
            dx -= lx * np.floor(dx / lx + 0.5)
            dy -= ly * np.floor(dy / ly + 0.5)
            r = math.sqrt(dx * dx + dy * dy) + 1e-12
            ov = inflate * (radius[i] + radius[j]) - r
            if ov > 0:
                worst = max(worst, ov)
                fx = 0.5 * ov * dx / r
                fy = 0.5 * ov * dy / r
                move[i, 0] -= fx
                move[i, 1] -= fy
                move[j, 0] += fx
                move[j, 1] += fy
        if worst < tol:
            break
        for i in range(n):
            pos[i, 0] += move[i, 0]
            pos[i, 1] += move[i, 1]
    return worst


def random_configuration(
    n: int, phi: float, seed: int, size_ratio: float = 1.4, margin: float = 0.01, max_sweeps: int = 2000
):
    """(radius, box, positions) of a random non-overlapping configuration.

    radius (n,), box (2,) and positions (n, 2), all in a.
    """
    radius = bidisperse_radii(n, size_ratio)
    side = box_side(radius, phi)
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0.0, side, size=(n, 2))
    inflate = 1.0 + margin
    for _ in range(max_sweeps):
        pi, pj = neighbour_pairs(pos, radius * inflate, (side, side), 0.0, 0.0, 0.5)
        worst = _relax(pos, radius, pi, pj, side, side, inflate, 25, RELAXED)
        wrap_positions(pos, side, side, 0.0)
        if worst < RELAXED:
            break
    pi, pj = neighbour_pairs(pos, radius, (side, side), 0.0, 0.0, 0.0)
    if pi.size:
        raise RuntimeError(f"initial configuration at phi = {phi} still overlaps after {max_sweeps} sweeps")
    return radius, np.array([side, side]), pos
