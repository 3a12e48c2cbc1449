"""Fig. 10: force-space MD state diagrams (temperature against density) with run snapshots.

freud's habit: `plot_md_state_diagram(state, replicas, ax=None)` and `plot_snapshot(run, state,
ax=None)` draw into the Axes given (a new figure's when None) and return it; `figure_md_state` lays
out a row per potential and returns the Figure; the figure script reads the files and saves.
Nothing here reads or writes a file.

Everything shown is from state datasets (labels, order parameters) and the runs' datasets
(final-frame positions); nothing is recomputed. With seed replicas (one state.nc per seed) a
potential's diagram draws the labels of its first seed, the replica its snapshots come from (a
label is one realisation's, not an average), rings the points whose label differs in another
replica (near a transition, within the spread between seeds), prints the S(q) pre-peak as the mean
over the replicas and marks a slower anneal as having changed a label when it did in any replica.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from forcespace.md.state import DEFAULTS
from forcespace.plotstyle import COLORS, axes, figure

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


def _bisected(state: xr.Dataset) -> bool:
    return state.attrs.get("md_scheme") == "bisect"


def _check_replicas(states) -> None:
    """Seed replicas of one potential share its state point and (density, T) grid (a bisection's
    replicas share the densities; each seed runs its own temperatures)."""
    first = states[0]
    coords = ("density",) if _bisected(first) else ("density", "temperature")
    for other in states[1:]:
        grid = all(
            other[c].shape == first[c].shape and np.allclose(other[c].values, first[c].values) for c in coords
        )
        point = all(np.isclose(float(other.attrs[k]), float(first.attrs[k])) for k in ("phi", "sigma"))
        if not (grid and point):
            raise ValueError(
                f"md state diagrams of seeds {first.attrs.get('seed')} and {other.attrs.get('seed')} are "
                "not replicas of one potential on one (density, T) grid"
            )


def clustering_temperature(state: xr.Dataset, a: int) -> float:
    """T_cl (k_B T / eps_well) of a state dataset (docs/contracts.md "state.nc") at density index
    a: where the S(q) pre-peak falls through the classifier's threshold on heating, linear between
    the runs that bracket it (claim (g)'s rule; NaN outside the runs)."""
    thr = _threshold(state, "s_q_threshold")
    t, p = state["temperature"].values, state["s_q_peak"].values[a] - thr
    keep = np.isfinite(p)
    t, p = t[keep], p[keep]
    for k in range(len(t) - 1):
        if p[k] > 0 >= p[k + 1]:
            return float(t[k] + (t[k + 1] - t[k]) * p[k] / (p[k] - p[k + 1]))
    return float("nan")


def plot_md_state_diagram(state: xr.Dataset, replicas=(), ax=None):
    """One potential's MD state diagram from its state dataset (docs/contracts.md "state.nc"): a
    marker per label (density, temperature) on the grid of density (1/h*^2) and k_B T / eps_well,
    the S(q) pre-peak height printed beside.

    `replicas`: the state datasets of the potential's other seeds (see the module docstring). A
    bisection's diagram (md_scheme bisect) draws the first seed's runs, the coarse temperatures
    large and the refined ones small, with T_cl(rho) as the mean over the seeds and its standard
    error between them; a run not settled by its cap is a grey '?', a point not run is empty.
    Returns the Axes."""
    ax = axes(ax, 3.2, 2.8)
    states = [state, *replicas]
    _check_replicas(states)
    bisected = _bisected(state)
    rho, temp = state["density"].values, state["temperature"].values
    label = state["label"].values
    coarse = {float(t) for t in np.atleast_1d(state.attrs.get("bisect_coarse", []))}
    if bisected and not coarse:
        coarse = set(temp)
    for value, (marker, filled, color, text) in STYLE.items():
        a, b = np.nonzero(label == value)
        big = np.array([temp[j] in coarse or not bisected for j in b], dtype=bool)
        ax.plot(
            rho[a[big]], temp[b[big]], marker, ms=7, color=color, mfc=color if filled else "none", label=text
        )
        if bisected and np.any(~big):
            ax.plot(rho[a[~big]], temp[b[~big]], marker, ms=4, color=color, mfc=color if filled else "none")
    if "settled" in state:
        a, b = np.nonzero(state["settled"].values == 0)
        ax.plot(
            rho[a],
            temp[b],
            ls="none",
            marker="$?$",
            ms=7,
            color="0.5",
            label="not settled by its cap (no label)",
        )
    if replicas and not bisected:
        differs = np.any([r["label"].values != label for r in replicas], axis=0)
        a, b = np.nonzero(differs)
        ax.plot(rho[a], temp[b], "o", ms=12, color="0.4", mfc="none", mew=0.8,
                label="label differs in another seed")  # fmt: skip
    if "label_slow_anneal" in state:
        slows = [
            (s["label_slow_anneal"].values, s["label"].values)
            for s in (states[:1] if bisected else states)
            if "label_slow_anneal" in s
        ]
        checked = np.any([slow >= 0 for slow, _ in slows], axis=0)
        changed = np.any([(slow >= 0) & (slow != lab) for slow, lab in slows], axis=0)
        a, b = np.nonzero(checked & ~changed)
        ax.plot(rho[a], temp[b], "+", ms=5, color="k", label="slower anneal: same label")
        a, b = np.nonzero(changed)
        ax.plot(rho[a], temp[b], "x", ms=5, color="r", label="slower anneal: label changed")
    if bisected:
        peak = state["s_q_peak"].values
        t_cl = np.array([[clustering_temperature(s, a) for a in range(len(rho))] for s in states])
        n = np.sum(np.isfinite(t_cl), axis=0)
        mean = np.array([np.nanmean(c) if k else np.nan for c, k in zip(t_cl.T, n, strict=True)])
        err = np.array(
            [np.nanstd(c, ddof=1) / np.sqrt(k) if k > 1 else np.nan for c, k in zip(t_cl.T, n, strict=True)]
        )
        ax.errorbar(rho, mean, yerr=err, color="k", lw=1.2, capsize=3, zorder=5,
                    label=rf"$T_{{\rm cl}}(\rho)$, mean $\pm$ error over {len(states)} seed(s)")  # fmt: skip
    else:
        peak = np.mean([s["s_q_peak"].values for s in states], axis=0)
    for a, d in enumerate(rho):
        for b, t in enumerate(temp):
            if np.isfinite(peak[a, b]) and (not bisected or t in coarse):
                ax.annotate(
                    f"{peak[a, b]:.1f}", (d, t), xytext=(5, 3), textcoords="offset points", fontsize=6
                )
    ax.set_xlabel(r"density $N/(L_x L_y)$ ($h^{*-2}$)")
    ax.set_ylabel(r"$k_B T / \epsilon_{\rm well}$")
    ax.set_title(_title(state, len(states)))
    pad_x = 0.15 * (rho.max() - rho.min() or rho.max())
    pad_t = 0.15 * (temp.max() - temp.min() or temp.max())
    ax.set_xlim(rho.min() - pad_x, rho.max() + 2 * pad_x)
    ax.set_ylim(temp.min() - pad_t, temp.max() + pad_t)
    return ax


def _threshold(state: xr.Dataset, name: str) -> float:
    return float(state.attrs.get(f"classifier_{name}", DEFAULTS[name]))


def _against(x: float, err: float, threshold: float, n_sigmas: float) -> str:
    """'x +- err > threshold', marked when the threshold lies within n_sigmas errors (undecided)."""
    sign = ">" if x > threshold else "<"
    undecided = f" (within {n_sigmas:g}$\\sigma$)" if not abs(x - threshold) > n_sigmas * err else ""
    return f"{x:.2f} $\\pm$ {err:.2f} {sign} {threshold:g}{undecided}"


def label_evidence(state: xr.Dataset, a: int, b: int) -> str:
    """What the label of grid point (a, b) of a state dataset (docs/contracts.md "state.nc") rests
    on (md.state.classify), so a reader can check it on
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


def plot_snapshot(run: xr.Dataset, state: xr.Dataset, ax=None):
    """Final-frame positions (frame, particle, xy) in h* of one MD run dataset (docs/contracts.md
    "MD runs: rho{rho}_T{T}.nc") in its box, coloured by its label in the state dataset `state`,
    titled with its state, its label and what the label rests on (label_evidence). Returns the
    Axes."""
    ax = axes(ax, 2.2, 2.8)
    pos, box = run["position"].values[-1], run["box"].values
    rho, temp = float(run.attrs["density"]), float(run.attrs["temperature"])
    a = int(np.argmin(np.abs(state["density"].values - rho)))
    b = int(np.argmin(np.abs(state["temperature"].values - temp)))
    value = int(state["label"].values[a, b])
    marker, filled, color, text = STYLE.get(value, ("$?$", False, "0.5", "not labelled"))
    size = max(0.2, 2000.0 / len(pos))
    ax.scatter(pos[:, 0], pos[:, 1], s=size, color=color, linewidths=0)
    ax.set_xlim(0, box[0])
    ax.set_ylim(0, box[1])
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(f"$\\rho$ = {rho:g}, $T^*$ = {temp:g}: {text}", fontsize=7)
    ax.text(0.02, -0.02, label_evidence(state, a, b), transform=ax.transAxes, fontsize=5.5, va="top")
    return ax


def figure_md_state(replicas, snapshots):
    """Fig. 10: one row per potential, its state diagram (plot_md_state_diagram) then its snapshots
    (plot_snapshot), the legend below.

    `replicas`: per potential the state datasets of its seeds (docs/contracts.md "state.nc"; the
    first is the seed drawn, and the snapshots' replica); `snapshots`: per potential its MD run
    datasets to show (docs/contracts.md "MD runs: rho{rho}_T{T}.nc"). Returns the Figure."""
    states = [group[0] for group in replicas]
    n_snap = max((len(g) for g in snapshots), default=0)
    fig, panels = figure(
        3.2 + 2.2 * n_snap, 2.8 * len(states), nrows=len(states), ncols=1 + n_snap,
        squeeze=False, gridspec_kw={"width_ratios": [1.4] + [1.0] * n_snap},
    )  # fmt: skip
    for row, (group, runs) in enumerate(zip(replicas, snapshots, strict=True)):
        plot_md_state_diagram(group[0], group[1:], ax=panels[row, 0])
        for col, run in enumerate(runs):
            plot_snapshot(run, group[0], ax=panels[row, 1 + col])
    handles, labels = panels[0, 0].get_legend_handles_labels()
    several = max(len(group) for group in replicas) > 1
    bisected = any(_bisected(s) for s in states)
    mean = (
        " (mean over seeds)" if several and not bisected else (" (first seed, coarse T)" if bisected else "")
    )
    labels = [*labels, "numbers: low-q S(q) peak" + mean]
    handles = [*handles, panels[0, 0].plot([], [], " ")[0]]
    fig.legend(handles, labels, loc="outside lower center", ncol=3, fontsize=7)
    return fig
