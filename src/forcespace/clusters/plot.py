"""Figs. 6 and 7: cluster counts N_c(s) in real and force space from clusters.nc files."""

from __future__ import annotations

import numpy as np

from forcespace.plotstyle import COLORS, figure, save
from forcespace.statepoint import state_key


def _by_phi(paths, phis):
    from forcespace.clusters.dataset import read_clusters

    groups = {float(p): [] for p in phis}
    for path in paths:
        ds = read_clusters(path)
        key = min(groups, key=lambda p: abs(p - float(ds.attrs["phi"])))
        if abs(key - float(ds.attrs["phi"])) < 1e-9 and int(ds.attrs.get("n_snapshots", 1)) > 0:
            groups[key].append(ds)  # a run without snapshots has no curve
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


def plot_clusters_real(paths, out, phis):
    """Fig. 6: N_c(s) of the particle centres, one panel per phi, one line per stress (band: error)."""
    groups = _by_phi(paths, phis)
    fig, axes = figure(3.2 * len(groups), 2.8, ncols=len(groups), squeeze=False, sharey=True)
    for ax, (phi, sets) in zip(axes[0], groups.items(), strict=True):
        for k, ds in enumerate(sets):
            _band(
                ax,
                ds["s_real"].values,
                ds["n_clusters_real"].values,
                ds["n_clusters_real_err"].values,
                COLORS[k % len(COLORS)],
                _label(ds),
            )
        _limits(
            ax, [d["s_real"].values for d in sets], [d["n_clusters_real"].values - 1 for d in sets], log=False
        )
        for s in (2.0, 2.4, 2.8):  # contact distances of the two radii
            ax.axvline(s, color="0.7", lw=0.5, ls=":")
        ax.set_yscale("log")
        ax.set_xlabel("$s / a$")
        ax.set_title(f"$\\phi$ = {phi:g}, N = {sets[0].attrs['N'] if sets else '-'}")
        if sets:
            ax.legend(title="(snapshots)", title_fontsize=6)
    axes[0, 0].set_ylabel("$N_c(s)$")
    return save(fig, out)


def plot_clusters_force(paths, out, phis, jammed=()):
    """Fig. 7: N_c(s*) (left) and -dN_c/ds* (right, Gaussian-smoothed as stated) per phi (rows). A
    run in `jammed` ((phi, sigma) pairs, 6 decimals) has no steady state (its snapshots, often one):
    drawn grey and dashed, and labelled so."""
    jammed = set(jammed)
    groups = _by_phi(paths, phis)
    fig, axes = figure(6.4, 2.5 * len(groups), nrows=len(groups), ncols=2, squeeze=False)
    for row, (phi, sets) in zip(axes, groups.items(), strict=True):
        for k, ds in enumerate(sets):
            jam = state_key(ds.attrs["phi"], ds.attrs["sigma"]) in jammed
            c = "0.55" if jam else COLORS[k % len(COLORS)]
            label = _label(ds) + (" jammed run, no steady state" if jam else "")
            s = ds["s_force"].values
            _band(row[0], s, ds["n_clusters_force"].values, ds["n_clusters_force_err"].values, c, label)
            _band(
                row[1], s, -ds["dn_clusters_force_ds"].values, ds["dn_clusters_force_ds_err"].values, c, label
            )
            if jam:
                for ax in row:
                    ax.lines[-1].set_linestyle("--")
        row[0].set_yscale("log")
        row[1].set_yscale("log")
        xs = [d["s_force"].values for d in sets]
        _limits(row[0], xs, [d["n_clusters_force"].values - 1 for d in sets], log=False)
        _limits(row[1], xs, [-d["dn_clusters_force_ds"].values for d in sets])
        row[0].set_ylabel(f"$N_c(s^*)$, $\\phi$ = {phi:g}")
        width = sets[0].attrs["smoothing_force"] if sets else float("nan")
        row[1].set_ylabel(f"$-dN_c/ds^*$ (Gaussian {width:g})")
        if sets:
            row[0].legend(title="(snapshots)", title_fontsize=6)
    for ax in axes[-1]:
        ax.set_xlabel("$s^*$ (units of $F_0\\sigma_{xy}/\\sigma_0$)")
    return save(fig, out)
