"""Force tilings with body forces (docs/physics.md "Force tiling", paper Sec. III).

Per snapshot: the planar periodic network is the weighted (radical) Delaunay triangulation of the
centres under Lees-Edwards; interacting pairs are its edges (pairs that are not are "unplaced",
their force joins the body force and is reported). The pair forces are split,
f_ij = f_bal_ij + (p_i - p_j) with L p = -b, L the unit-weight Laplacian of the placed pairs and
b = -sum_j f_ij the body force they must balance (equal to the one-body drag to the solver
tolerance of the input, reported), so f_bal is balanced at every particle to round-off.
Heights live on the faces: crossing a directed edge i -> j (f_bal the force on i from j) from the
face on its left to the face on its right adds f_bal, h_right - h_left = f_bal, no rotation (the
tile of particle i is its force polygon). Faces joined by zero-force edges are one void, one height
vertex. Going once along a box edge vector a_k raises the heights by the lattice vector
Gamma_k = (1/A) sum_pairs ((a_k x d_ij)_z) f_bal_ij, d_ij the separation from i to j: the balanced
virial stress times the box edges (with the Lees-Edwards tilt).

Units: heights and lattice raw in F0; h* = h / (F0 sigma/sigma0) with sigma the imposed stress.
The file format, tiles-1 (writer, reader, per-snapshot access), is `forcespace.tiling.dataset`.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components
from scipy.sparse.linalg import spsolve

from forcespace.delaunay import (
    TriangulationError,
    directed_edges,
    fractional,
    lees_edwards_cell,
    periodic_weighted_delaunay,
)
from forcespace.errors import ContractError

#: an interaction's separation must match a network edge to this many box lengths (round-off)
MATCH_TOL = 1e-6


@dataclass
class Tiling:
    """The force tiling of one snapshot (forces F0, lengths a)."""

    height: np.ndarray  # (V, 2) one height per void, F0
    lattice: np.ndarray  # (2, 2) rows Gamma_1, Gamma_2 for box edges (Lx, 0), (shift, Ly), F0
    lattice_virial: np.ndarray  # (2, 2) the same from the balanced virial stress
    balanced_force: np.ndarray  # (M,) -> (M, 2) f_bal per interaction (0 where unplaced)
    gradient: np.ndarray  # (N, 2) p, F0
    placed: np.ndarray  # (M,) bool: interaction is a network edge
    edge_pair: np.ndarray  # (E,) interaction index of each force edge of the tiling
    edge_start: np.ndarray  # (E, 2) height of the face left of pair_i -> pair_j, F0
    edge_vertex: np.ndarray  # (E, 2) void (vertex) left and right of the edge
    void_of_face: np.ndarray  # (F,) void of each triangle
    closure_residual: float  # max height mismatch over all dual cycles / mean |f_bal|
    lattice_residual: float  # max |Gamma - Gamma_virial| / max |Gamma_virial|
    balance_residual: float  # max |sum_j f_bal_ij| / mean |f_bal|
    unplaced_force_fraction: float  # sum |f| over unplaced pairs / sum |f|
    unrepresented_body_force_fraction: float  # sum |b| on particles without placed pairs / sum |b|
    input_balance_residual: float  # max |b + sum_j f_ij| / mean |f| of the input
    hidden_particles: int  # particles with no face in the weighted Delaunay triangulation


def _scale(values):
    s = float(np.mean(np.linalg.norm(values, axis=1))) if len(values) else 0.0
    return s if s > 0 else 1.0


def split_forces(n, pair_i, pair_j, force):
    """Balanced part of pair forces on a network: f_bal = f - (p_i - p_j), L p = sum_j f_ij.

    n particles, pair_i and pair_j (M,), force (M, 2) on i from j in F0 (any one unit: the parts
    come out in it). L is the Laplacian of the pairs, each of weight one; one grounded sparse solve
    per component (the components' blocks are solved together). Returns (f_bal (M, 2), p (N, 2)).
    """
    pair_i, pair_j = np.asarray(pair_i, np.int64), np.asarray(pair_j, np.int64)
    force = np.asarray(force, float).reshape(-1, 2)
    net = np.zeros((n, 2))
    np.add.at(net, pair_i, force)
    np.add.at(net, pair_j, -force)
    p = np.zeros((n, 2))
    if len(pair_i) == 0:
        return force.copy(), p
    ones = np.ones(len(pair_i))
    adj = sp.coo_matrix((ones, (pair_i, pair_j)), shape=(n, n)).tocsr()
    adj = adj + adj.T
    lap = (sp.diags(np.asarray(adj.sum(axis=1)).ravel()) - adj).tocsr()
    _, label = connected_components(adj, directed=False)
    ground = np.zeros(n, dtype=bool)
    _, first = np.unique(label, return_index=True)
    ground[first] = True  # one node per component (isolated particles included) held at p = 0
    free = np.flatnonzero(~ground)
    if len(free):
        sol = spsolve(lap[free][:, free].tocsc(), net[free])
        p[free] = np.asarray(sol).reshape(-1, 2)
    return force - (p[pair_i] - p[pair_j]), p


def tile_snapshot(position, radius, box, shift, pair_i, pair_j, separation, force, body_force=None) -> Tiling:
    """Force tiling of one snapshot; see the module docstring for conventions.

    position (N, 2) a; radius (N,) a; box (Lx, Ly) a; shift the Lees-Edwards offset a;
    pair_i, pair_j (M,); separation (M, 2) minimum-image vector i -> j, a; force (M, 2) on i
    from j, F0; body_force (N, 2) F0 or None. Raises ContractError on inconsistent input and
    TriangulationError when no planar periodic network can be built.
    """
    position = np.asarray(position, float)
    n = len(position)
    pair_i, pair_j = np.asarray(pair_i, np.int64), np.asarray(pair_j, np.int64)
    separation = np.asarray(separation, float).reshape(-1, 2)
    force = np.asarray(force, float).reshape(-1, 2)
    m = len(pair_i)
    if np.any(pair_i == pair_j):
        raise ContractError("snapshot", "pair_i", "a particle interacts with itself")
    cell_box = lees_edwards_cell(box, shift)
    _check_distinct(position, cell_box)
    tri = periodic_weighted_delaunay(position, cell_box, np.asarray(radius, float))
    edge_int, edge_sign = _match_interactions(tri, pair_i, pair_j, separation)
    placed = np.zeros(m, dtype=bool)
    placed[edge_int[edge_int >= 0]] = True

    f_bal = np.zeros((m, 2))
    fb, grad = split_forces(n, pair_i[placed], pair_j[placed], force[placed])
    f_bal[placed] = fb
    abs_f = np.linalg.norm(force, axis=1)
    unplaced = float(abs_f[~placed].sum() / abs_f.sum()) if abs_f.sum() > 0 else 0.0
    has_pair = np.zeros(n, dtype=bool)
    has_pair[pair_i[placed]] = has_pair[pair_j[placed]] = True
    if body_force is not None:
        body = np.asarray(body_force, float)
        abs_b = np.linalg.norm(body, axis=1)
        unrep = float(abs_b[~has_pair].sum() / abs_b.sum()) if abs_b.sum() > 0 else 0.0
        in_res = float(np.abs(body + _net(n, pair_i, pair_j, force)).max() / _scale(force))
    else:
        unrep, in_res = 0.0, float("nan")
    scale = _scale(f_bal[placed])
    balance_residual = float(np.abs(_net(n, pair_i, pair_j, f_bal)).max() / scale)

    padded = np.vstack([f_bal, np.zeros((1, 2))])  # index -1: no interaction, no force
    jump = edge_sign[..., None] * padded[edge_int]  # h_right - h_left across each directed edge
    nbr, nbr_shift = _face_neighbours(tri)
    face_h, gamma_red, mismatch = _integrate_heights(nbr, nbr_shift, jump)
    closure = float(mismatch / scale)
    lattice = np.linalg.solve(tri.unimodular.astype(float), gamma_red)  # reduced basis -> box edges
    # the same lattice from the balanced virial: Gamma_k = (J a_k) . S / A, S = sum d (x) f_bal
    virial = separation[placed].T @ f_bal[placed] if placed.any() else np.zeros((2, 2))
    normals = np.column_stack([-cell_box[:, 1], cell_box[:, 0]])
    lattice_virial = normals @ virial / abs(np.linalg.det(cell_box))
    denom = np.abs(lattice_virial).max()
    lattice_residual = float(np.abs(lattice - lattice_virial).max() / (denom if denom > 0 else scale))

    # voids: faces joined across zero-force edges, one height vertex each
    zero = edge_int < 0
    graph = sp.coo_matrix((np.ones(zero.sum()), (np.nonzero(zero)[0], nbr[zero])), shape=(len(nbr), len(nbr)))
    _, void = connected_components(graph, directed=False)
    _, rep = np.unique(void, return_index=True)

    # force edges, once each, from the face on the left of pair_i -> pair_j
    t_idx, v_idx = np.nonzero((edge_int >= 0) & (edge_sign > 0))
    order = np.argsort(edge_int[t_idx, v_idx], kind="stable")
    t_idx, v_idx = t_idx[order], v_idx[order]
    return Tiling(
        height=face_h[rep],
        lattice=lattice,
        lattice_virial=lattice_virial,
        balanced_force=f_bal,
        gradient=grad,
        placed=placed,
        edge_pair=edge_int[t_idx, v_idx],
        edge_start=face_h[t_idx],
        edge_vertex=np.column_stack([void[t_idx], void[nbr[t_idx, v_idx]]]),
        void_of_face=void,
        closure_residual=closure,
        lattice_residual=lattice_residual,
        balance_residual=balance_residual,
        unplaced_force_fraction=unplaced,
        unrepresented_body_force_fraction=unrep,
        input_balance_residual=in_res,
        hidden_particles=int(tri.hidden.sum()),
    )


def _net(n, pair_i, pair_j, force):
    """Sum of the pair forces on each particle (force on i from j, -force on j)."""
    out = np.zeros((n, 2))
    np.add.at(out, pair_i, force)
    np.add.at(out, pair_j, -force)
    return out


def _edge_code(a, b, o0, o1, n, lim):
    """One int64 per directed periodic edge (a, b, image offset of b relative to a)."""
    k = 2 * lim + 1
    return ((np.asarray(a, np.int64) * n + b) * k + (np.asarray(o0) + lim)) * k + (np.asarray(o1) + lim)


def _lookup(codes, table):
    """Index into `table` (unique codes) of each code, -1 where absent."""
    order = np.argsort(table, kind="stable")
    pos = np.searchsorted(table[order], codes)
    pos = np.minimum(pos, max(len(table) - 1, 0))
    found = (table[order][pos] == codes) if len(table) else np.zeros(np.shape(codes), bool)
    return np.where(found, order[pos] if len(table) else -1, -1)


def _match_interactions(tri, pair_i, pair_j, separation):
    """Interaction on each directed edge of each face (-1: none) and its orientation (+1 along i -> j).

    An interaction is keyed by (i, j, image of j relative to i in the reduced cell), the image from
    its separation; a separation that is no image of the positions is a contract error.
    """
    red, pos, n = tri.cell, tri.position, len(tri.position)
    frac = fractional(separation - (pos[pair_j] - pos[pair_i]), red)
    image = np.round(frac).astype(np.int64)
    if len(pair_i) and np.abs(frac - image).max() > MATCH_TOL:
        k = int(np.argmax(np.abs(frac - image).max(axis=1)))
        raise ContractError(
            "snapshot",
            "separation",
            f"interaction {k} ({pair_i[k]}, {pair_j[k]}): separation "
            f"{separation[k].tolist()} is not a periodic image of the positions (Lees-Edwards shift?)",
        )
    start, end, eshift = directed_edges(tri)
    lim = int(max(np.abs(image).max(initial=0), np.abs(eshift).max(initial=0)))
    # both orientations of every interaction, then one lookup per directed edge
    fwd = _edge_code(pair_i, pair_j, image[:, 0], image[:, 1], n, lim)
    rev = _edge_code(pair_j, pair_i, -image[:, 0], -image[:, 1], n, lim)
    canon = np.minimum(fwd, rev)
    uniq, counts = np.unique(canon, return_counts=True)
    if np.any(counts > 1):
        k = int(np.flatnonzero(np.isin(canon, uniq[counts > 1]))[0])
        raise ContractError("snapshot", "pair_i", f"pair ({pair_i[k]}, {pair_j[k]}) is listed twice")
    table = np.concatenate([fwd, rev])
    hit = _lookup(_edge_code(start, end, eshift[..., 0], eshift[..., 1], n, lim), table)
    m = len(pair_i)
    edge_int = np.where(hit >= 0, hit % max(m, 1), -1)
    edge_sign = np.where(hit < 0, 0.0, np.where(hit < m, 1.0, -1.0))  # +1 along pair_i -> pair_j
    return edge_int, edge_sign


def _face_neighbours(tri):
    """Face across each directed edge, and the image shift of its frame relative to this face's."""
    start, end, eshift = directed_edges(tri)
    n, lim = len(tri.position), int(np.abs(eshift).max(initial=0))
    codes = _edge_code(start, end, eshift[..., 0], eshift[..., 1], n, lim).ravel()
    twin = _lookup(_edge_code(end, start, -eshift[..., 0], -eshift[..., 1], n, lim).ravel(), codes)
    if np.any(twin < 0):
        raise TriangulationError("an edge of the periodic network has no twin")
    u, w = np.divmod(twin, 3)
    nbr = u.reshape(start.shape)
    # u's frame sits where its copy of the shared vertex (offset[u, w]) meets t's (offset[t, v+1])
    nbr_shift = np.roll(tri.offset, -1, axis=1) - tri.offset[u, w].reshape(start.shape + (2,))
    return nbr, nbr_shift


def _integrate_heights(nbr, nbr_shift, jump):
    """Face heights from the jumps across edges: breadth first, then the lattice from every cycle.

    A copy of face t at image C has height H_t; every directed edge gives
    H_t + jump = H_u + (C_t + shift - C_u) . Gamma. Tree edges fix H; the others (contractible
    cycles must close, winding ones fix Gamma by least squares). Returns the heights of the
    central copies, Gamma (reduced basis) and the largest mismatch.
    """
    n_face = len(nbr)
    big_h = np.full((n_face, 2), np.nan)
    big_c = np.zeros((n_face, 2), dtype=np.int64)
    big_h[0] = 0.0
    queue = deque([0])
    while queue:
        t = queue.popleft()
        for v in range(3):
            u = nbr[t, v]
            if np.isnan(big_h[u, 0]):
                big_h[u] = big_h[t] + jump[t, v]
                big_c[u] = big_c[t] + nbr_shift[t, v]
                queue.append(u)
    if np.isnan(big_h).any():
        raise TriangulationError("the faces of the periodic network are not connected")
    wind = (big_c[:, None, :] + nbr_shift - big_c[nbr]).reshape(-1, 2).astype(float)
    rhs = (big_h[:, None, :] + jump - big_h[nbr]).reshape(-1, 2)
    gamma = np.linalg.lstsq(wind, rhs, rcond=None)[0] if np.any(wind) else np.zeros((2, 2))
    mismatch = float(np.abs(wind @ gamma - rhs).max(initial=0.0))
    return big_h - big_c @ gamma, gamma, mismatch


def _check_distinct(position, cell, tol=1e-9):
    """Coincident centres leave no planar network: name them."""
    from forcespace.delaunay import delaunay_edges, periodic_distance

    if len(position) < 2:
        return
    i, j, _ = delaunay_edges(position, cell)
    d = periodic_distance(position[i], position[j], cell)
    bad = np.flatnonzero(d < tol)
    if len(bad):
        k = bad[0]
        raise ContractError(
            "snapshot",
            "position",
            f"particles {i[k]} and {j[k]} coincide at {position[i[k]].tolist()} "
            f"({len(bad)} coincident pairs): no planar network",
        )


def tile_sim(ds, max_unplaced_force_fraction=1.0, source="sim.nc"):
    """Tilings of every snapshot of a sim dataset (docs/contracts.md "sim.nc"): (list of Tiling,
    list of Snapshot), one of each per snapshot; the arrays of a Tiling and their units are its
    fields' (heights (V, 2) and lattice (2, 2) in F0)."""
    from forcespace.simulate.dataset import n_snapshots, snapshot

    radius = ds["radius"].values
    tilings, snaps = [], []
    for k in range(n_snapshots(ds)):
        snap = snapshot(ds, k)
        try:
            til = tile_snapshot(
                snap.position,
                radius,
                snap.box,
                snap.lees_edwards_shift,
                snap.pair_i,
                snap.pair_j,
                snap.separation,
                snap.pair_force,
                snap.body_force,
            )
        except (ContractError, TriangulationError) as err:
            raise ContractError(source, None, f"snapshot {k} (strain {snap.strain:g}): {err}") from err
        if til.unplaced_force_fraction > max_unplaced_force_fraction:
            raise ContractError(
                source,
                "force_lubrication",
                f"snapshot {k}: fraction {til.unplaced_force_fraction:.3g} of the "
                f"pair force is on pairs that are not edges of the planar network (limit "
                f"{max_unplaced_force_fraction:g})",
            )
        tilings.append(til)
        snaps.append(snap)
    return tilings, snaps
