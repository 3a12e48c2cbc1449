"""Synthetic periodic force networks with known heights (tests of the tiling, the clusters stage and
benchmarks/tiling.py): a random periodic point set, its periodic weighted Delaunay triangulation,
random heights on the faces plus two imposed lattice jumps; every edge carries the height
difference across it (h_right - h_left), so the network is exactly balanced."""

import numpy as np

from forcespace.delaunay import (
    cartesian,
    directed_edges,
    lees_edwards_cell,
    periodic_weighted_delaunay,
)
from forcespace.simulate.dataset import TIMESERIES, Snapshot, build_sim_dataset


def network(position, radius, box, shift, face_height, gamma, merge=None):
    """Interactions whose forces are differences of the given face heights (+ lattice jumps).

    merge(d) -> bool marks edges (by their vector d) whose two faces share one height: they carry
    no force and are left out of the interactions, so their faces form one void.
    """
    cell = lees_edwards_cell(box, shift)
    tri = periodic_weighted_delaunay(position, cell, radius)
    gam_red = tri.unimodular @ gamma
    start, end, shift_e = directed_edges(tri)
    twin = {(start[t, v], end[t, v], *shift_e[t, v]): (t, v) for t in range(len(start)) for v in range(3)}
    h = face_height(len(tri.triangle)) if callable(face_height) else face_height
    # faces joined across merged edges share a height: union-find with lattice offsets,
    # h[a] = h[root] + off[a] . Gamma (in the reduced basis of the triangulation)
    parent = np.arange(len(h))
    off = np.zeros((len(h), 2), dtype=np.int64)

    def find(a):
        o = np.zeros(2, dtype=np.int64)
        while parent[a] != a:
            o += off[a]
            a = parent[a]
        return a, o

    edges = []
    for t in range(len(start)):
        for v in range(3):
            a, b = start[t, v], end[t, v]
            d = (
                tri.position[b]
                + cartesian(tri.offset[t, (v + 1) % 3], tri.cell)
                - tri.position[a]
                - cartesian(tri.offset[t, v], tri.cell)
            )
            u, w = twin[(b, a, *(-shift_e[t, v]))]
            delta = tri.offset[t, (v + 1) % 3] - tri.offset[u, w]
            edges.append((t, a, b, d, u, delta))
            if merge is not None and merge(d):
                (rt, ot), (ru, ou) = find(t), find(u)
                if rt != ru:  # h_u + delta . Gamma = h_t
                    parent[ru], off[ru] = rt, ot - delta - ou
    roots, offs = zip(*(find(t) for t in range(len(h))), strict=True)
    roots, offs = np.array(roots), np.array(offs)
    h = h[roots] + offs @ gam_red
    pi, pj, sep, force = [], [], [], []
    for t, a, b, d, u, delta in edges:
        if a >= b:  # each pair once (a == b only for tiny cells)
            continue
        if (
            merge is not None
            and merge(d)
            and roots[t] == roots[u]
            and np.array_equal(offs[u] + delta, offs[t])
        ):
            continue  # inside one void: no force, not an interaction
        pi.append(a)
        pj.append(b)
        sep.append(d)
        force.append(h[u] + delta @ gam_red - h[t])
    net = dict(
        position=position,
        radius=radius,
        box=np.asarray(box, float),
        shift=shift,
        pair_i=np.array(pi),
        pair_j=np.array(pj),
        separation=np.array(sep).reshape(-1, 2),
        force=np.array(force).reshape(-1, 2),
    )
    return net, h, len(np.unique(roots))


def random_network(n=300, seed=0, shift_frac=0.3, scale=10.0, radius=None):
    rng = np.random.default_rng(seed)
    box = np.array([1.0, 1.1]) * np.sqrt(n * np.pi * 1.48 / 0.78)
    pos = rng.uniform(0, 1, (n, 2)) * box
    rad = rng.choice([1.0, 1.4], n) if radius is None else radius
    gamma = rng.normal(size=(2, 2)) * scale
    net, h, n_void = network(pos, rad, box, shift_frac * box[0], lambda f: rng.normal(size=(f, 2)), gamma)
    return net, h, gamma, n_void


def body_force_of(net, extra=None):
    n = len(net["position"])
    body = np.zeros((n, 2))
    np.add.at(body, net["pair_i"], -net["force"])
    np.add.at(body, net["pair_j"], net["force"])
    return body


def net_sum(n, pair_i, pair_j, force):
    out = np.zeros((n, 2))
    np.add.at(out, pair_i, force)
    np.add.at(out, pair_j, -force)
    return out


def as_snapshot(net, body, strain=0.0):
    m = len(net["pair_i"])
    z = np.zeros((m, 2))
    return Snapshot(
        strain=strain, box=net["box"], lees_edwards_shift=net["shift"], position=net["position"],
        body_force=body,
        pair_i=net["pair_i"], pair_j=net["pair_j"], separation=net["separation"], gap=np.zeros(m),
        force_lubrication=net["force"] * 0.25, force_repulsive=net["force"] * 0.75, force_contact=z,
        contact_state=np.zeros(m, int),
    )  # fmt: skip


def sim_dataset(snaps, radius, sigma=2.0):
    ts = {name: np.linspace(0, 1, 3) for name in TIMESERIES}
    attrs = {"phi": 0.78, "sigma": sigma, "N": len(radius), "jammed": 0}
    return build_sim_dataset(ts, snaps, radius, attrs, {}, 1, "test")
