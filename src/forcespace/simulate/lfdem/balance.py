"""Force balance of an imported LF_DEM snapshot against LF_DEM's own one-body drag.

The files carry no body forces, so the import recomputes them from force balance,
body_i = -sum_j f_ij. The drag from the par velocities, -a_i (U_i - U_inf(r_i)) (`lfdem_drag`),
equals it to print precision on every particle without a contact, but not on a few in contact,
where the int file lacks part of the forces (most likely the contact dashpots): `drag_check`
measures the agreement, `infer_missing_normal_forces` finds the missing normal forces.
"""

from __future__ import annotations

import builtins

import numpy as np

from forcespace.simulate.dataset import Snapshot


def lfdem_drag(radius, velocity, position_lfdem, shear_rate):
    """One-body Stokes drag -a_i (U_i - U_inf(r_i)) in F0, U_inf = (gammadot z, 0) in LF_DEM's frame.

    radius (N,) in a, velocity (N, 2) in a gammadot0, position_lfdem (N, 2) in a (LF_DEM's x, z), shear_rate
    in gammadot0; returns (N, 2) in F0.
    """
    rel = np.array(velocity, dtype=float)
    rel[:, 0] -= shear_rate * position_lfdem[:, 1]
    return -radius[:, None] * rel


def drag_check(body_force, drag) -> dict:
    """Regression of the recomputed body force on LF_DEM's drag: slope (with its standard error)
    and correlation over all components.

    body_force and drag (N, 2) in F0; slope and correlation dimensionless.
    """
    x, y = np.ravel(drag), np.ravel(body_force)
    slope = float(x @ y / (x @ x))
    resid = y - slope * x
    slope_err = float(np.sqrt(resid @ resid / (len(x) - 1) / (x @ x)))
    corr = float(np.corrcoef(x, y)[0, 1]) if np.std(x) > 0 and np.std(y) > 0 else float("nan")
    return {"slope": slope, "slope_err": slope_err, "correlation": corr}


def infer_missing_normal_forces(snap: Snapshot, drag, rounding) -> tuple[np.ndarray, tuple[int, float]]:
    """Normal forces on contact pairs that make every particle balance LF_DEM's drag.

    The int file misses a purely normal force on a few contact pairs (found on the sample: 4 to 17
    barely touching pairs per snapshot, all attractive, most likely dashpots of separating
    contacts). A particle is unbalanced where |drag - body| exceeds `rounding` (N, 2), what the
    printed digits allow; the minimum-norm least-squares normal forces on the contact pairs between
    two unbalanced particles absorb their residuals, and forces within the rounding are dropped.
    Returns lambda per interaction (F0, compressive positive: the force on i is -lambda n), and the
    number of particles left above their rounding bound with the largest |drag - body| left (F0)."""
    import scipy.sparse as sps
    from scipy.sparse.linalg import lsqr

    n = len(drag)
    missing = snap.body_force - drag  # sum over j of the missing forces on i
    contact = snap.contact_state > 0
    lam = np.zeros(len(snap.pair_i))
    bad = np.any(np.abs(missing) > rounding, axis=1)
    cand = np.flatnonzero(contact & bad[snap.pair_i] & bad[snap.pair_j])  # a pair force unbalances both
    if cand.size:
        nrm = snap.separation[cand] / np.linalg.norm(snap.separation[cand], axis=1)[:, None]
        rows = np.concatenate([2 * snap.pair_i[cand], 2 * snap.pair_i[cand] + 1,
                               2 * snap.pair_j[cand], 2 * snap.pair_j[cand] + 1])  # fmt: skip
        vals = np.concatenate([-nrm[:, 0], -nrm[:, 1], nrm[:, 0], nrm[:, 1]])
        cols = np.tile(np.arange(cand.size), 4)
        a = sps.csr_matrix((vals, (rows, cols)), shape=(2 * n, cand.size))
        lam[cand] = lsqr(a, missing.ravel(), atol=1e-14, btol=1e-14, iter_lim=100 * cand.size)[0]
        tol = np.maximum(rounding[snap.pair_i[cand]].max(axis=1), rounding[snap.pair_j[cand]].max(axis=1))
        lam[cand] = np.where(np.abs(lam[cand]) <= tol, 0.0, lam[cand])  # fits only the rounding
    nrm_all = snap.separation / np.linalg.norm(snap.separation, axis=1)[:, None]
    extra = np.zeros((n, 2))
    np.add.at(extra, snap.pair_i, -lam[:, None] * nrm_all)
    np.add.at(extra, snap.pair_j, lam[:, None] * nrm_all)
    left = np.abs(missing - extra)
    return lam, (builtins.int(np.count_nonzero(np.any(left > rounding, axis=1))), float(left.max(initial=0)))
