"""Fig. 10: force-space MD state diagrams (temperature against density) with run snapshots.

Everything shown is read from state.nc (labels, order parameters) and the runs' netCDF files
(final-frame positions); nothing is recomputed. With seed replicas (one state.nc per seed) a
potential's diagram draws the labels of its first seed, the replica its snapshots come from (a
label is one realisation's, not an average), rings the points whose label differs in another
replica (near a transition, within the spread between seeds), prints the S(q) pre-peak as the mean
over the replicas and marks a slower anneal as having changed a label when it did in any replica.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from forcespace.io import open_dataset
from forcespace.md.state import DEFAULTS
from forcespace.plotstyle import COLORS, apply_style, save

#: label -> (marker, filled, colour, legend text)
STYLE = {
    0: ("o", False, COLORS[0], "non-clustered"),
    1: ("s", True, COLORS[1], "clustered"),
    2: ("^", True, COLORS[2], "percolated"),
    3: ("D", False, "0.45", "marginal (undecided)"),
}


def _title(ds: xr.Dataset, n_seeds: int = 1) -> str:
    seeds = f", {n_seeds} seeds" if n_seeds > 1 else ""
    return f"$\\phi$ = {float(ds.attrs['phi']):g}, $\\sigma/\\sigma_0$ = {float(ds.attrs['sigma']):g}{seeds}"


def _check_replicas(states) -> None:
    """Seed replicas of one potential share its state point and (density, T) grid."""
    first = states[0]
    for other in states[1:]:
        grid = all(np.allclose(other[c].values, first[c].values) for c in ("density", "temperature"))
        point = all(np.isclose(float(other.attrs[k]), float(first.attrs[k])) for k in ("phi", "sigma"))
        if not (grid and point):
            raise ValueError(
                f"md state diagrams of seeds {first.attrs.get('seed')} and {other.attrs.get('seed')} are "
                "not replicas of one potential on one (density, T) grid"
            )


def draw_md_state_diagram(ax, state: xr.Dataset, replicas=()) -> None:
    """Markers per label on the (density, temperature) grid; S(q) pre-peak height printed beside.

    `replicas`: the state.nc of the potential's other seeds (see the module docstring)."""
    states = [state, *replicas]
    _check_replicas(states)
    rho, temp = state["density"].values, state["temperature"].values
    label = state["label"].values
    for value, (marker, filled, color, text) in STYLE.items():
        a, b = np.nonzero(label == value)
        ax.plot(rho[a], temp[b], marker, ms=7, color=color, mfc=color if filled else "none", label=text)
    if replicas:
        differs = np.any([r["label"].values != label for r in replicas], axis=0)
        a, b = np.nonzero(differs)
        ax.plot(rho[a], temp[b], "o", ms=12, color="0.4", mfc="none", mew=0.8,
                label="label differs in another seed")  # fmt: skip
    if "label_slow_anneal" in state:
        slows = [
            (s["label_slow_anneal"].values, s["label"].values) for s in states if "label_slow_anneal" in s
        ]
        checked = np.any([slow >= 0 for slow, _ in slows], axis=0)
        changed = np.any([(slow >= 0) & (slow != lab) for slow, lab in slows], axis=0)
        a, b = np.nonzero(checked & ~changed)
        ax.plot(rho[a], temp[b], "+", ms=5, color="k", label="slower anneal: same label")
        a, b = np.nonzero(changed)
        ax.plot(rho[a], temp[b], "x", ms=5, color="r", label="slower anneal: label changed")
    peak = np.mean([s["s_q_peak"].values for s in states], axis=0)
    for a, d in enumerate(rho):
        for b, t in enumerate(temp):
            ax.annotate(f"{peak[a, b]:.1f}", (d, t), xytext=(5, 3), textcoords="offset points", fontsize=6)
    ax.set_xlabel(r"density $N/(L_x L_y)$ ($h^{*-2}$)")
    ax.set_ylabel(r"$k_B T / \epsilon_{\rm well}$")
    ax.set_title(_title(state, len(states)))
    pad_x = 0.15 * (rho.max() - rho.min() or rho.max())
    pad_t = 0.15 * (temp.max() - temp.min() or temp.max())
    ax.set_xlim(rho.min() - pad_x, rho.max() + 2 * pad_x)
    ax.set_ylim(temp.min() - pad_t, temp.max() + pad_t)


def _threshold(state: xr.Dataset, name: str) -> float:
    return float(state.attrs.get(f"classifier_{name}", DEFAULTS[name]))


def _against(x: float, err: float, threshold: float, n_sigmas: float) -> str:
    """'x +- err > threshold', marked when the threshold lies within n_sigmas errors (undecided)."""
    sign = ">" if x > threshold else "<"
    undecided = f" (within {n_sigmas:g}$\\sigma$)" if not abs(x - threshold) > n_sigmas * err else ""
    return f"{x:.2f} $\\pm$ {err:.2f} {sign} {threshold:g}{undecided}"


def label_evidence(state: xr.Dataset, a: int, b: int) -> str:
    """What the label of grid point (a, b) rests on (md.state.classify), so a reader can check it on
    the snapshot: the low-q S(q) pre-peak and the weight-average cluster size over that of uniform
    random points at the same density and cutoff, each with its error against its threshold; a
    statistic within n_sigmas errors of its threshold decides nothing (a run decided by neither is
    marginal). Then the largest cluster's fraction of the particles."""
    n_sigmas = _threshold(state, "n_sigmas")
    peak, err = float(state["s_q_peak"].values[a, b]), float(state["s_q_peak_err"].values[a, b])
    q = float(state["s_q_peak_q"].values[a, b])
    text = f"S(q={q:.2g}) {_against(peak, err, _threshold(state, 's_q_threshold'), n_sigmas)}"
    n_w, null = (float(state[v].values[a, b]) for v in ("weight_average_size", "null_weight_average_size"))
    ratio, ratio_err = float(state["size_ratio"].values[a, b]), float(state["size_ratio_err"].values[a, b])
    text += f"\nn$_w$/n$_w^{{\\rm Poisson}}$ {n_w:.3g}/{null:.3g} = "
    text += _against(ratio, ratio_err, _threshold(state, "size_ratio_threshold"), n_sigmas)
    text += f"\nlargest cluster {100 * float(state['largest_fraction'].values[a, b]):.1f} %"
    return text


def plot_snapshot(ax, run: xr.Dataset, state: xr.Dataset) -> None:
    """Final-frame positions of one run, titled with its state, its label and what the label rests
    on (label_evidence)."""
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
    ax.text(0.02, -0.02, label_evidence(state, a, b), transform=ax.transAxes, fontsize=5.5, va="top")


def plot_md_state(state_paths, snapshot_paths, paths):
    """Fig. 10: one row per potential (state diagram, then its snapshots); returns written paths.

    `state_paths`: per potential its state.nc, or the list of its seed replicas' (the first is the
    seed drawn, and the snapshots' replica)."""
    import matplotlib.pyplot as plt

    apply_style()
    required = {"label": ("density", "temperature")}
    groups = [[p] if isinstance(p, (str, Path)) else list(p) for p in state_paths]
    replicas = [[open_dataset(p, required=required) for p in group] for group in groups]
    states = [group[0] for group in replicas]
    n_snap = max((len(g) for g in snapshot_paths), default=0)
    fig, axes = plt.subplots(
        len(states), 1 + n_snap, figsize=(3.2 + 2.2 * n_snap, 2.8 * len(states)),
        squeeze=False, constrained_layout=True,
        gridspec_kw={"width_ratios": [1.4] + [1.0] * n_snap},
    )  # fmt: skip
    for row, (state, group) in enumerate(zip(states, snapshot_paths, strict=True)):
        draw_md_state_diagram(axes[row, 0], state, replicas[row][1:])
        for col, path in enumerate(group):
            run = open_dataset(path, required={"position": ("frame", "particle", "xy")})
            plot_snapshot(axes[row, 1 + col], run, state)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    several = max(len(group) for group in replicas) > 1
    labels = [*labels, "numbers: low-q S(q) peak" + (" (mean over seeds)" if several else "")]
    handles = [*handles, axes[0, 0].plot([], [], " ")[0]]
    fig.legend(handles, labels, loc="outside lower center", ncol=3, fontsize=7)
    return save(fig, paths)
