"""Figs. 6 and 7: cluster counts N_c(s) in real and force space of clusters datasets
(docs/contracts.md "clusters.nc").

freud's habit: each panel function draws the curves of one phi's datasets (one per stress) into the
Axes given (a new figure's when None) and returns it; `figure_clusters_real` and
`figure_clusters_force` lay the panels out per phi and return the Figure; the figure scripts read
the files and save. Nothing here reads or writes a file.
"""

from __future__ import annotations

import numpy as np

from forcespace.plotstyle import COLORS, axes, figure
from forcespace.statepoint import state_key


def _by_phi(datasets, phis) -> dict:
    """The datasets of each phi of `phis` that hold a curve (a run without snapshots has none), by
    stress; a dataset of another phi is left out."""
    groups = {float(p): [] for p in phis}
    for ds in datasets:
        key = min(groups, key=lambda p: abs(p - float(ds.attrs["phi"])))
        if abs(key - float(ds.attrs["phi"])) < 1e-9 and int(ds.attrs.get("n_snapshots", 1)) > 0:
            groups[key].append(ds)
    for key in groups:
        groups[key].sort(key=lambda d: float(d.attrs["sigma"]))
    return groups


def _band(ax, x, y, err, color, label):
    ax.plot(x, y, color=color, label=label)
    if np.isfinite(err).any():
        ax.fill_between(x, y - err, y + err, color=color, alpha=0.25, lw=0)


def _limits(ax, xs, ys, log=True):
    """x up to where the curves end (N_c = 1 reached), y over the plotted data (bands can go below 0)."""
    ys = [np.asarray(y) for y in ys]
    if not ys:
        ax.text(0.5, 0.5, "no data", transform=ax.transAxes, ha="center")
        return
    xs = [np.asarray(x) for x in xs]
    end = max((x[np.abs(y) > 1e-3 * np.abs(y).max()].max(initial=x[1]) for x, y in zip(xs, ys, strict=True)))
    ax.set_xlim(min(x[0] for x in xs), min(max(x[-1] for x in xs), 1.2 * end))
    top = max(np.nanmax(y) for y in ys)
    if log and top > 0:
        ax.set_ylim(max(top * 1e-4, 1e-2), top * 2)


def _label(ds):
    return f"$\\sigma_{{xy}}/\\sigma_0$ = {ds.attrs['sigma']:g} ({ds.attrs['n_snapshots']})"


def plot_counts_real(datasets, ax=None):
    """Fig. 6's panel of one phi: N_c(s) of the particle centres against s (a), the arrays
    s_real (s_real,) and n_clusters_real (s_real,) with its error band, one line per dataset (its
    stress), and the contact distances 2, 2.4 and 2.8 a of the two radii dotted. Returns the Axes."""
    ax = axes(ax, 3.2, 2.8)
    for k, ds in enumerate(datasets):
        _band(
            ax,
            ds["s_real"].values,
            ds["n_clusters_real"].values,
            ds["n_clusters_real_err"].values,
            COLORS[k % len(COLORS)],
            _label(ds),
        )
    _limits(
        ax,
        [d["s_real"].values for d in datasets],
        [d["n_clusters_real"].values - 1 for d in datasets],
        log=False,
    )
    for s in (2.0, 2.4, 2.8):  # contact distances of the two radii
        ax.axvline(s, color="0.7", lw=0.5, ls=":")
    ax.set_yscale("log")
    ax.set_xlabel("$s / a$")
    if datasets:
        phi, n = float(datasets[0].attrs["phi"]), datasets[0].attrs["N"]
        ax.set_title(f"$\\phi$ = {phi:g}, N = {n}")
        ax.legend(title="(snapshots)", title_fontsize=6)
    return ax


def _force_curves(ax, datasets, jammed, value, sign):
    """One line per dataset of `sign` * `value` (s_force,) against s_force (s_force,), its error
    band `value`_err; a run in `jammed` grey, dashed and labelled so."""
    for k, ds in enumerate(datasets):
        jam = state_key(ds.attrs["phi"], ds.attrs["sigma"]) in jammed
        c = "0.55" if jam else COLORS[k % len(COLORS)]
        label = _label(ds) + (" jammed run, no steady state" if jam else "")
        _band(ax, ds["s_force"].values, sign * ds[value].values, ds[f"{value}_err"].values, c, label)
        if jam:
            ax.lines[-1].set_linestyle("--")
    ax.set_yscale("log")


def plot_counts_force(datasets, ax=None, jammed=()):
    """Fig. 7's left panel of one phi: N_c(s*) of the height vertices against s* (h*, units of
    F0 sigma_xy / sigma0), the arrays s_force (s_force,) and n_clusters_force (s_force,) with its
    error band, one line per dataset; a run in `jammed` ((phi, sigma) pairs, 6 decimals) has no
    steady state: grey, dashed and labelled so. Returns the Axes."""
    ax = axes(ax, 3.2, 2.8)
    _force_curves(ax, datasets, set(jammed), "n_clusters_force", 1)
    xs = [d["s_force"].values for d in datasets]
    _limits(ax, xs, [d["n_clusters_force"].values - 1 for d in datasets], log=False)
    if datasets:
        ax.set_ylabel(f"$N_c(s^*)$, $\\phi$ = {float(datasets[0].attrs['phi']):g}")
        ax.legend(title="(snapshots)", title_fontsize=6)
    return ax


def plot_count_density_force(datasets, ax=None, jammed=()):
    """Fig. 7's right panel of one phi: -dN_c/ds* (1/h*), Gaussian-smoothed over smoothing_force
    (h*), the arrays s_force (s_force,) and dn_clusters_force_ds (s_force,) with its error band;
    `jammed` as plot_counts_force. Returns the Axes."""
    ax = axes(ax, 3.2, 2.8)
    _force_curves(ax, datasets, set(jammed), "dn_clusters_force_ds", -1)
    xs = [d["s_force"].values for d in datasets]
    _limits(ax, xs, [-d["dn_clusters_force_ds"].values for d in datasets])
    width = datasets[0].attrs["smoothing_force"] if datasets else float("nan")
    ax.set_ylabel(f"$-dN_c/ds^*$ (Gaussian {width:g})")
    return ax


def figure_clusters_real(datasets, phis):
    """Fig. 6: plot_counts_real of each phi of `phis` (one panel each, a shared N_c axis) from the
    clusters datasets (docs/contracts.md "clusters.nc"). Returns the Figure."""
    groups = _by_phi(datasets, phis)
    fig, panels = figure(3.2 * len(groups), 2.8, ncols=len(groups), squeeze=False, sharey=True)
    for ax, (phi, sets) in zip(panels[0], groups.items(), strict=True):
        plot_counts_real(sets, ax=ax)
        if not sets:
            ax.set_title(f"$\\phi$ = {phi:g}, N = -")
    panels[0, 0].set_ylabel("$N_c(s)$")
    return fig


def figure_clusters_force(datasets, phis, jammed=()):
    """Fig. 7: per phi of `phis` (rows) plot_counts_force (left) and plot_count_density_force
    (right) from the clusters datasets (docs/contracts.md "clusters.nc"). Returns the Figure."""
    groups = _by_phi(datasets, phis)
    fig, panels = figure(6.4, 2.5 * len(groups), nrows=len(groups), ncols=2, squeeze=False)
    for row, (phi, sets) in zip(panels, groups.items(), strict=True):
        plot_counts_force(sets, ax=row[0], jammed=jammed)
        plot_count_density_force(sets, ax=row[1], jammed=jammed)
        if not sets:
            row[0].set_ylabel(f"$N_c(s^*)$, $\\phi$ = {phi:g}")
    for ax in panels[-1]:
        ax.set_xlabel("$s^*$ (units of $F_0\\sigma_{xy}/\\sigma_0$)")
    return fig
