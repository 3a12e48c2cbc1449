"""Frictional contacts: linear springs with Coulomb friction (docs/physics.md "Contacts", LF_DEM's model).

For h < 0 (overlap -h): F_n = kn abar (-h) pushing i away from j, abar = (a_i + a_j)/2. In 2D the
tangential spring is a scalar stretch s along t = (-n_y, n_x) (it turns with the contact, which
is LF_DEM's advection/rotation of the spring in the plane); ds/dt = relative tangential velocity
of j's contact point with respect to i's; F_t on i = kt abar s t. Coulomb: |F_t| <= mu F_n, and
a sliding spring is shortened to the Coulomb length. No dashpot (lubrication at h = 0 damps).
"""

from __future__ import annotations

from numba import njit

#: contact_state values of the sim.nc contract
NONE, STICKING, SLIDING = 0, 1, 2


@njit(cache=True)
def contact_forces(gap, a_i, a_j, s, kn, kt, mu):
    """(F_n >= 0 magnitude, F_t along t on i, clipped s, state) of one pair."""
    if gap >= 0.0:
        return 0.0, 0.0, 0.0, NONE
    abar = 0.5 * (a_i + a_j)
    fn = kn * abar * (-gap)
    ft = kt * abar * s
    limit = mu * fn
    # at the limit (a spring shortened by sliding in the last step) the contact keeps sliding;
    # it sticks again when the slip reverses and the stretch drops below the limit
    if abs(ft) >= limit * (1.0 - 1e-12):
        ft = limit if ft > 0 else -limit
        s = ft / (kt * abar) if kt > 0 else 0.0
        return fn, ft, s, SLIDING
    return fn, ft, s, STICKING


@njit(cache=True)
def tangential_rate(dvx, dvy, nx, ny, a_i, a_j, w_i, w_j):
    """ds/dt: velocity of j's contact point relative to i's, along t.

    (dvx, dvy) = U_j - U_i including the imposed flow across the minimum image; w the full
    angular velocities. The contact point of i is r_i + a_i n, that of j is r_j - a_j n, and
    omega x n = omega t in 2D."""
    tx = -ny
    ty = nx
    return dvx * tx + dvy * ty - (a_i * w_i + a_j * w_j)
