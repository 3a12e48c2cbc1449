"""Fig. 4: one snapshot's force network in real space beside its force tiling (from sim.nc, tiles.nc)."""

from __future__ import annotations

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.patches import Circle, Polygon

from forcespace.plotstyle import COLORS, figure, save

#: colour of a pair force by its largest part
KINDS = {"lubrication": COLORS[0], "repulsion": COLORS[2], "contact": COLORS[1]}


def _dominant(snap):
    mags = np.stack(
        [
            np.linalg.norm(f, axis=1)
            for f in (snap.force_lubrication, snap.force_repulsive, snap.force_contact)
        ]
    )
    return np.argmax(mags, axis=0) if mags.size else np.zeros(0, int)


def plot_force_tiling(sim_path, tiles_path, paths, snapshot=-1, requested=None):
    """Left: particles and pair forces (line width by |f|, colour by the dominant part); right: the
    tiling's edges (balanced forces, h*), the lattice parallelogram and its eight faded copies."""
    from forcespace.delaunay import lees_edwards_cell, wrap
    from forcespace.io import ragged_block
    from forcespace.simulate.dataset import read_sim
    from forcespace.simulate.dataset import snapshot as get_snapshot
    from forcespace.tiling.dataset import read_tiles

    sim, tiles = read_sim(sim_path), read_tiles(tiles_path)
    if sim.sizes.get("snapshot", 0) == 0:  # a run that stored no snapshot (jammed at once)
        fig, ax = figure(7.0, 3.4)
        ax.text(0.5, 0.5, f"{sim_path}: no snapshot stored (jammed = {sim.attrs.get('jammed')})", ha="center")
        ax.set_axis_off()
        return save(fig, paths)
    n_snap = sim.sizes["snapshot"]
    if not -n_snap <= int(snapshot) < n_snap:
        raise ValueError(f"{sim_path}: snapshot {snapshot} (tiling.figure_snapshot) not in {n_snap} stored")
    k = int(snapshot) % n_snap
    snap = get_snapshot(sim, k)
    radius = sim["radius"].values
    fig, (ax0, ax1) = figure(7.0, 3.4, ncols=2)

    lx, ly = snap.box
    cell = lees_edwards_cell(snap.box, snap.lees_edwards_shift)
    pos = wrap(snap.position, np.array([[lx, 0.0], [0.0, ly]]))  # the rectangle, for the picture
    for p, r in zip(pos, radius, strict=True):
        ax0.add_patch(Circle(p, r, fc="0.92", ec="0.6", lw=0.3))
    f = snap.pair_force
    mag = np.linalg.norm(f, axis=1)
    width = 0.2 + 2.8 * mag / mag.max() if len(mag) and mag.max() > 0 else np.zeros(len(mag))
    kind = _dominant(snap)
    seg = np.stack([pos[snap.pair_i], pos[snap.pair_i] + snap.separation], axis=1)
    colors = np.array(list(KINDS.values()))[kind] if len(kind) else []
    ax0.add_collection(LineCollection(seg, linewidths=width, colors=colors, capstyle="round"))
    for name, c in KINDS.items():
        share = np.mean(np.array(list(KINDS)).take(kind) == name) if len(kind) else 0
        ax0.plot([], [], color=c, lw=2, label=f"{name} ({100 * share:.0f}%)")
    ax0.add_patch(
        Polygon([[0, 0], cell[0], cell[0] + cell[1], cell[1]], fill=False, ls="--", lw=0.6, ec="0.3")
    )
    ax0.set_xlim(0, lx)
    ax0.set_ylim(0, ly)
    ax0.set_aspect("equal")
    ax0.set_xlabel("$x / a$ (flow)")
    ax0.set_ylabel("$y / a$ (gradient)")
    ax0.legend(loc="upper right", fontsize=6, framealpha=0.8, frameon=True)
    phi, sigma = sim.attrs["phi"], sim.attrs["sigma"]
    ax0.set_title(f"$\\phi$ = {phi:g}, $\\sigma_{{xy}}/\\sigma_0$ = {sigma:g}, strain {snap.strain:.2f}")

    edges = ragged_block(tiles, "edge_count", k, ["edge_start", "edge_vector"])
    start, vec = edges["edge_start"], edges["edge_vector"]
    heights = ragged_block(tiles, "vertex_count", k, ["height"])["height"]
    lattice = tiles["lattice"].values[k]
    centre = start.mean(axis=0) if len(start) else np.zeros(2)
    origin = centre - 0.5 * (lattice[0] + lattice[1])
    for m in (-1, 0, 1):
        for n in (-1, 0, 1):
            shift = m * lattice[0] + n * lattice[1]
            home = m == 0 and n == 0
            lines = np.stack([start + shift, start + vec + shift], axis=1)
            ax1.add_collection(
                LineCollection(lines, lw=0.4 if home else 0.3, colors="k", alpha=1.0 if home else 0.15)
            )
    ax1.plot(heights[:, 0], heights[:, 1], ".", ms=1.5, color=COLORS[3], label="height vertices")
    corners = origin + np.array([[0, 0], lattice[0], lattice[0] + lattice[1], lattice[1]])
    ax1.add_patch(Polygon(corners, fill=False, ec=COLORS[1], lw=1.0))
    for v, name in zip(lattice, ("\\Gamma_x", "\\Gamma_y"), strict=True):
        ax1.annotate("", origin + v, origin, arrowprops={"arrowstyle": "->", "color": COLORS[1], "lw": 1.0})
        ax1.text(*(origin + 0.55 * v), f"${name}$", color=COLORS[1], fontsize=8)
    span = np.abs(lattice).sum(axis=0).max() if np.any(lattice) else 1.0
    ax1.set_xlim(centre[0] - 1.1 * span, centre[0] + 1.1 * span)
    ax1.set_ylim(centre[1] - 1.1 * span, centre[1] + 1.1 * span)
    ax1.set_aspect("equal")
    ax1.set_xlabel("$h_x^*$")
    ax1.set_ylabel("$h_y^*$")
    diag = (
        f"{len(heights)} vertices; closure {tiles['closure_residual'].values[k]:.1e}, "
        f"lattice vs virial {tiles['lattice_residual'].values[k]:.1e}, "
        f"unplaced {tiles['unplaced_force_fraction'].values[k]:.1e}"
    )
    ax1.set_title("force tiling ($h^* = h\\,\\sigma_0/(F_0\\sigma_{xy})$)")
    ax1.text(0.01, 0.01, diag, transform=ax1.transAxes, fontsize=5.5, va="bottom")
    if requested is not None:
        phi_r, sigma_r = map(float, requested)
        if not (np.isclose(phi_r, sim.attrs["phi"]) and np.isclose(sigma_r, sim.attrs["sigma"])):
            fig.suptitle(
                f"(requested phi = {phi_r:g}, sigma = {sigma_r:g}: nearest state on the grid shown)",
                fontsize=7,
            )
    return save(fig, paths)
