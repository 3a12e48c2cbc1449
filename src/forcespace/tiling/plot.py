"""Fig. 4: one snapshot's force network in real space beside its force tiling.

freud's habit: `plot_force_network(sim, ax=None)` and `plot_force_tiling(tiles, ax=None)` draw into
the Axes given (a new figure's when None) and return it; `figure_force_tiling` puts both side by
side and returns the Figure; the figure script saves it. Nothing here reads or writes a file.
"""

from __future__ import annotations

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.patches import Circle, Polygon

from forcespace.plotstyle import COLORS, axes, figure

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


def _index(count: int, snapshot: int, source) -> int:
    """Snapshot `snapshot` (negative from the end) of `count` stored, as 0..count-1."""
    if not -count <= int(snapshot) < count:
        raise ValueError(f"{source}: snapshot {snapshot} (tiling.figure_snapshot) not in {count} stored")
    return int(snapshot) % count


def plot_force_network(sim, snapshot: int = -1, ax=None):
    """Snapshot `snapshot` of a sim dataset (docs/contracts.md "sim.nc"; lengths in a, forces in
    F0) in real space: each particle a disc of its radius (N,), each interacting pair (M,) a line
    from i along its separation (M, 2), its width growing with |f| (M,) of the total pair force and
    its colour that of its largest part (lubrication, repulsion or contact; the legend gives their
    shares of the pairs), and the dashed Lees-Edwards cell. Returns the Axes."""
    from forcespace.delaunay import lees_edwards_cell, wrap
    from forcespace.simulate.dataset import snapshot as get_snapshot

    ax = axes(ax, 3.5, 3.4)
    snap = get_snapshot(
        sim, _index(sim.sizes.get("snapshot", 0), snapshot, sim.encoding.get("source", "sim"))
    )
    radius = sim["radius"].values
    lx, ly = snap.box
    cell = lees_edwards_cell(snap.box, snap.lees_edwards_shift)
    pos = wrap(snap.position, np.array([[lx, 0.0], [0.0, ly]]))  # the rectangle, for the picture
    for p, r in zip(pos, radius, strict=True):
        ax.add_patch(Circle(p, r, fc="0.92", ec="0.6", lw=0.3))
    f = snap.pair_force
    mag = np.linalg.norm(f, axis=1)
    width = 0.2 + 2.8 * mag / mag.max() if len(mag) and mag.max() > 0 else np.zeros(len(mag))
    kind = _dominant(snap)
    seg = np.stack([pos[snap.pair_i], pos[snap.pair_i] + snap.separation], axis=1)
    colors = np.array(list(KINDS.values()))[kind] if len(kind) else []
    ax.add_collection(LineCollection(seg, linewidths=width, colors=colors, capstyle="round"))
    for name, c in KINDS.items():
        share = np.mean(np.array(list(KINDS)).take(kind) == name) if len(kind) else 0
        ax.plot([], [], color=c, lw=2, label=f"{name} ({100 * share:.0f}%)")
    ax.add_patch(
        Polygon([[0, 0], cell[0], cell[0] + cell[1], cell[1]], fill=False, ls="--", lw=0.6, ec="0.3")
    )
    ax.set_xlim(0, lx)
    ax.set_ylim(0, ly)
    ax.set_aspect("equal")
    ax.set_xlabel("$x / a$ (flow)")
    ax.set_ylabel("$y / a$ (gradient)")
    ax.legend(loc="upper right", fontsize=6, framealpha=0.8, frameon=True)
    phi, sigma = sim.attrs["phi"], sim.attrs["sigma"]
    ax.set_title(f"$\\phi$ = {phi:g}, $\\sigma_{{xy}}/\\sigma_0$ = {sigma:g}, strain {snap.strain:.2f}")
    return ax


def plot_force_tiling(tiles, snapshot: int = -1, ax=None):
    """Snapshot `snapshot` of a tiles dataset (docs/contracts.md "tiles.nc"; heights in h* =
    h sigma0 / (F0 sigma_xy)): the tiling's edges, from edge_start (E, 2) along edge_vector (E, 2),
    with its eight periodic copies faded, the height vertices (V, 2), the lattice parallelogram of
    the two lattice vectors (2, 2), and the closure, virial and unplaced-force residuals (1).
    Returns the Axes."""
    from forcespace.io import ragged_block

    ax = axes(ax, 3.5, 3.4)
    k = _index(tiles.sizes.get("snapshot", 0), snapshot, tiles.encoding.get("source", "tiles"))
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
            ax.add_collection(
                LineCollection(lines, lw=0.4 if home else 0.3, colors="k", alpha=1.0 if home else 0.15)
            )
    ax.plot(heights[:, 0], heights[:, 1], ".", ms=1.5, color=COLORS[3], label="height vertices")
    corners = origin + np.array([[0, 0], lattice[0], lattice[0] + lattice[1], lattice[1]])
    ax.add_patch(Polygon(corners, fill=False, ec=COLORS[1], lw=1.0))
    for v, name in zip(lattice, ("\\Gamma_x", "\\Gamma_y"), strict=True):
        ax.annotate("", origin + v, origin, arrowprops={"arrowstyle": "->", "color": COLORS[1], "lw": 1.0})
        ax.text(*(origin + 0.55 * v), f"${name}$", color=COLORS[1], fontsize=8)
    span = np.abs(lattice).sum(axis=0).max() if np.any(lattice) else 1.0
    ax.set_xlim(centre[0] - 1.1 * span, centre[0] + 1.1 * span)
    ax.set_ylim(centre[1] - 1.1 * span, centre[1] + 1.1 * span)
    ax.set_aspect("equal")
    ax.set_xlabel("$h_x^*$")
    ax.set_ylabel("$h_y^*$")
    diag = (
        f"{len(heights)} vertices; closure {tiles['closure_residual'].values[k]:.1e}, "
        f"lattice vs virial {tiles['lattice_residual'].values[k]:.1e}, "
        f"unplaced {tiles['unplaced_force_fraction'].values[k]:.1e}"
    )
    ax.set_title("force tiling ($h^* = h\\,\\sigma_0/(F_0\\sigma_{xy})$)")
    ax.text(0.01, 0.01, diag, transform=ax.transAxes, fontsize=5.5, va="bottom")
    return ax


def figure_force_tiling(sim, tiles, snapshot: int = -1, requested=None):
    """Fig. 4 of a sim dataset and its tiles dataset (docs/contracts.md "sim.nc", "tiles.nc"):
    the force network (left, plot_force_network) beside the force tiling (right,
    plot_force_tiling) of snapshot `snapshot`; `requested` (phi, sigma/sigma0), the state the
    config asked for, is noted above when the run shown is another (the grid's nearest). A run that
    stored no snapshot (jammed at once) gives a figure that says so. Returns the Figure."""
    if sim.sizes.get("snapshot", 0) == 0:
        fig, ax = figure(7.0, 3.4)
        source = sim.encoding.get("source", "sim")
        ax.text(0.5, 0.5, f"{source}: no snapshot stored (jammed = {sim.attrs.get('jammed')})", ha="center")
        ax.set_axis_off()
        return fig
    from forcespace.store.segments import matching_snapshot

    fig, (ax0, ax1) = figure(7.0, 3.4, ncols=2)
    # the same snapshot in both: a store may hold other snapshots of the run in each
    plot_force_network(
        sim, matching_snapshot(tiles, snapshot, sim, sim.encoding.get("source", "sim")), ax=ax0
    )
    plot_force_tiling(tiles, snapshot, ax=ax1)
    if requested is not None:
        phi_r, sigma_r = map(float, requested)
        if not (np.isclose(phi_r, sim.attrs["phi"]) and np.isclose(sigma_r, sim.attrs["sigma"])):
            fig.suptitle(
                f"(requested phi = {phi_r:g}, sigma = {sigma_r:g}: nearest state on the grid shown)",
                fontsize=7,
            )
    return fig
