"""Fig. 10: force-space MD state diagrams (temperature against density) with run snapshots.

Everything shown is read from state.nc (labels, order parameters) and the runs' netCDF files
(final-frame positions); nothing is recomputed.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from forcespace.io import open_dataset
from forcespace.plotstyle import COLORS, apply_style, save

#: label -> (marker, filled, colour, legend text)
STYLE = {
    0: ("o", False, COLORS[0], "non-clustered"),
    1: ("s", True, COLORS[1], "clustered"),
    2: ("^", True, COLORS[2], "percolated"),
}


def _title(ds: xr.Dataset) -> str:
    return f"$\\phi$ = {float(ds.attrs['phi']):g}, $\\sigma/\\sigma_0$ = {float(ds.attrs['sigma']):g}"


def draw_md_state_diagram(ax, state: xr.Dataset) -> None:
    """Markers per label on the (density, temperature) grid; S(q) pre-peak height printed beside."""
    rho, temp = state["density"].values, state["temperature"].values
    label = state["label"].values
    for value, (marker, filled, color, text) in STYLE.items():
        a, b = np.nonzero(label == value)
        ax.plot(rho[a], temp[b], marker, ms=7, color=color, mfc=color if filled else "none", label=text)
    if "label_slow_anneal" in state:
        slow = state["label_slow_anneal"].values
        same, changed = (slow >= 0) & (slow == label), (slow >= 0) & (slow != label)
        a, b = np.nonzero(same)
        ax.plot(rho[a], temp[b], "+", ms=5, color="k", label="slower anneal: same label")
        a, b = np.nonzero(changed)
        ax.plot(rho[a], temp[b], "x", ms=5, color="r", label="slower anneal: label changed")
    peak = state["s_q_peak"].values
    for a, d in enumerate(rho):
        for b, t in enumerate(temp):
            ax.annotate(f"{peak[a, b]:.1f}", (d, t), xytext=(5, 3), textcoords="offset points", fontsize=6)
    ax.set_xlabel(r"density $N/(L_x L_y)$ ($h^{*-2}$)")
    ax.set_ylabel(r"$k_B T / \epsilon_{\rm well}$")
    ax.set_title(_title(state))
    pad_x = 0.15 * (rho.max() - rho.min() or rho.max())
    pad_t = 0.15 * (temp.max() - temp.min() or temp.max())
    ax.set_xlim(rho.min() - pad_x, rho.max() + 2 * pad_x)
    ax.set_ylim(temp.min() - pad_t, temp.max() + pad_t)


def plot_snapshot(ax, run: xr.Dataset, state: xr.Dataset) -> None:
    """Final-frame positions of one run, titled with its state and label."""
    pos, box = run["position"].values[-1], run["box"].values
    rho, temp = float(run.attrs["density"]), float(run.attrs["temperature"])
    a = int(np.argmin(np.abs(state["density"].values - rho)))
    b = int(np.argmin(np.abs(state["temperature"].values - temp)))
    value = int(state["label"].values[a, b])
    marker, filled, color, text = STYLE[value]
    size = max(0.2, 2000.0 / len(pos))
    ax.scatter(pos[:, 0], pos[:, 1], s=size, color=color, linewidths=0)
    ax.set_xlim(0, box[0])
    ax.set_ylim(0, box[1])
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(f"$\\rho$ = {rho:g}, $T^*$ = {temp:g}: {text}", fontsize=7)


def plot_md_state(state_paths, snapshot_paths, paths):
    """Fig. 10: one row per potential (state diagram, then its snapshots); returns written paths."""
    import matplotlib.pyplot as plt

    apply_style()
    states = [open_dataset(p, required={"label": ("density", "temperature")}) for p in state_paths]
    n_snap = max((len(g) for g in snapshot_paths), default=0)
    fig, axes = plt.subplots(
        len(states), 1 + n_snap, figsize=(3.2 + 2.2 * n_snap, 2.8 * len(states)),
        squeeze=False, constrained_layout=True,
        gridspec_kw={"width_ratios": [1.4] + [1.0] * n_snap},
    )  # fmt: skip
    for row, (state, group) in enumerate(zip(states, snapshot_paths, strict=True)):
        draw_md_state_diagram(axes[row, 0], state)
        for col, path in enumerate(group):
            run = open_dataset(path, required={"position": ("frame", "particle", "xy")})
            plot_snapshot(axes[row, 1 + col], run, state)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    labels = [*labels, "numbers: low-q S(q) peak"]
    handles = [*handles, axes[0, 0].plot([], [], " ")[0]]
    fig.legend(handles, labels, loc="outside lower center", ncol=3, fontsize=7)
    return save(fig, paths)
