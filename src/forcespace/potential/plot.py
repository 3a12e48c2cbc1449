"""Figures 8, 9 and 11 of the paper from tiles.nc, coarse.nc and potential.nc (nothing recomputed
but the wrapping of heights into their periodic cell for display)."""

from __future__ import annotations

import numpy as np

from forcespace.plotstyle import COLORS, figure, save
from forcespace.potential.correlation import fractional
from forcespace.potential.model import MODEL
from forcespace.statepoint import state_key

MARKERS = "osD^v<>p"
#: how a jammed run is drawn: its snapshots (often a single final one) are no steady state (docs/claims.md)
JAMMED = {"color": "0.55", "ls": "--", "lw": 0.8}


def jammed_states(flowcurve) -> set:
    """{(phi, sigma)} of the runs flowcurve.nc flags jammed (run_state 1, else status bit 1), rounded
    to 6 decimals; empty without a flow curve."""
    if flowcurve is None:
        return set()
    fc = flowcurve
    flags = fc["run_state"].values == 1 if "run_state" in fc else (fc["status"].values & 1) > 0
    return {
        (round(float(p), 6), round(float(s), 6))
        for p, s, j in zip(fc["phi"].values, fc["sigma"].values, flags, strict=True)
        if j
    }


def _is_jammed(ds, jammed) -> bool:
    return state_key(ds.attrs["phi"], ds.attrs["sigma"]) in jammed


def _state_label(ds):
    return f"$\\phi$={ds.attrs['phi']:g}, $\\sigma/\\sigma_0$={ds.attrs['sigma']:g}"


def _by_phi(datasets):
    """{phi: datasets by sigma}, phi as in the state key (a step-up run's phi carries round-off)."""
    phi_of = {id(d): state_key(d.attrs["phi"], d.attrs["sigma"])[0] for d in datasets}
    phis = sorted(set(phi_of.values()))
    by_sigma = sorted(datasets, key=lambda d: float(d.attrs["sigma"]))
    return phis, {p: [d for d in by_sigma if phi_of[id(d)] == p] for p in phis}


def _sigma_colors(datasets):
    sigmas = sorted({float(d.attrs["sigma"]) for d in datasets})
    return {s: COLORS[k % len(COLORS)] for k, s in enumerate(sigmas)}


def _cell(ax, lattice, **kw):
    corners = np.array([[0, 0], lattice[0], lattice[0] + lattice[1], lattice[1], [0, 0]])
    ax.plot(corners[:, 0], corners[:, 1], **kw)


def fig08_states(pots, phis, sigma, jammed) -> list[int]:
    """Indices into `pots` (potential.nc datasets) of Fig. 8's states: each of `phis` (two, or one on
    a grid of one packing fraction) at `sigma`, or with sigma None at the highest stress where all
    flow ([] when there is none). A jammed run is never shown (no steady state): a configured stress
    where one jammed is an error naming it."""
    at = {state_key(d.attrs["phi"], d.attrs["sigma"]): i for i, d in enumerate(pots)}
    pair = [round(float(p), 6) for p in phis]
    common = sorted(set.intersection(*({s for p, s in at if p == phi} for phi in pair)))
    flowing = [s for s in common if not any((phi, s) in jammed for phi in pair)]
    if sigma is None:
        if not flowing:
            return []
        sigma = flowing[-1]
    sigma = round(float(sigma), 6)
    for phi in pair:
        if (phi, sigma) not in at:
            raise ValueError(f"Fig. 8: no potential file of phi = {phi:g}, sigma = {sigma:g}")
        if (phi, sigma) in jammed:
            raise ValueError(
                f"Fig. 8: the run phi = {phi:g}, sigma = {sigma:g} jammed; choose a flowing stress"
            )
    return [at[(phi, sigma)] for phi in pair]


def _snapshot(ax, pts, lattice, title, color, size):
    """One snapshot's points wrapped into the cell, with its eight periodic copies faint."""
    pts = fractional(pts, lattice) @ lattice
    for i in (-1, 0, 1):
        for j in (-1, 0, 1):
            shift = i * lattice[0] + j * lattice[1]
            faint = (i, j) != (0, 0)
            ax.plot(
                pts[:, 0] + shift[0],
                pts[:, 1] + shift[1],
                ".",
                ms=size,
                color=color,
                alpha=0.2 if faint else 1.0,
                rasterized=True,
            )
    _cell(ax, lattice, color="k", lw=0.8)
    ax.set_aspect("equal")
    corners = np.array([[0.0, 0.0], lattice[0], lattice[1], lattice[0] + lattice[1]])
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    pad = 0.2 * (hi - lo)
    ax.set_xlim(lo[0] - pad[0], hi[0] + pad[0])
    ax.set_ylim(lo[1] - pad[1], hi[1] + pad[1])
    ax.set_title(title, fontsize=7)


def plot_coarse_graining(states, paths, snapshot: int = 0, window=None):
    """Fig. 8: the coarse-graining at two packing fractions and one stress, both runs flowing.

    states: [(raw points (n, 2), coarse-grained points (m, 2), lattice (2, 2), potential.nc)] of one
    snapshot per state (h*), the CST state first. Per state (a row): the snapshot's height vertices
    before and after coarse-graining; right, top: g*(h) of the coarse-grained points with their null
    model (dashed) and of all vertices (faint); right, bottom: V* - V*_null, where the two packing
    fractions differ near h* = 2, with claim (e)'s window (`window` = (x_min, x_max) in h*/l_bin)
    shaded. One state (a grid of one packing fraction) leaves the second row empty, none says that
    no stress flows. The caller keeps jammed runs out (a jammed run has no steady state to show)."""
    fig, plt_axes = figure(7.0, 4.6, nrows=2, ncols=3, gridspec_kw={"width_ratios": [1, 1, 1.5]})
    g_ax, x_ax = plt_axes[0, 2], plt_axes[1, 2]
    for ax in plt_axes[len(states) :, :2].ravel():
        ax.axis("off")
    if not states:
        g_ax.text(0.5, 0.5, "no stress at which the runs flow", transform=g_ax.transAxes, ha="center")
        return save(fig, paths)
    styles = ["-", "--"]
    for r, (raw, kept, lattice, pot) in enumerate(states):
        c = COLORS[r % len(COLORS)]
        _snapshot(plt_axes[r, 0], raw, lattice, f"{_state_label(pot)}: all vertices ({len(raw)})", "0.3", 1.5)
        _snapshot(plt_axes[r, 1], kept, lattice, f"coarse-grained ({len(kept)})", c, 4)
        plt_axes[r, 0].set_ylabel("$h_y^*$")
        h = pot["h"].values
        phi = f"$\\phi$={pot.attrs['phi']:g}"
        g_raw = np.where(pot["g_raw"].values > 0, pot["g_raw"].values, np.nan)
        g_ax.plot(h, g_raw, styles[r % 2], color="0.6", lw=0.7, label=f"{phi}: all vertices")
        g, e = pot["g"].values, pot["g_err"].values
        g = np.where(g > 0, g, np.nan)  # log axis: no pairs (h < l_bin) is left blank
        g_ax.plot(h, g, "-", color=c, lw=0.8, label=f"{phi}: coarse-grained")
        g_ax.fill_between(h, g - e, g + e, color=c, alpha=0.25, lw=0)
        if "g_null" in pot:
            g_null = np.where(pot["g_null"].values > 0, pot["g_null"].values, np.nan)
            g_ax.plot(h, g_null, "--", color=c, lw=1.4, zorder=5, label=f"{phi}: null model")
            x, xe = pot["V_excess"].values, pot["V_excess_err"].values
            x_ax.errorbar(
                h, x, yerr=xe, fmt="o-", ms=2, lw=0.7, elinewidth=0.5, capsize=0, color=c, label=phi
            )
    for ax in plt_axes[-1, :2]:
        ax.set_xlabel("$h_x^*$")
    l_bin = float(states[0][3].attrs["l_bin"])
    for ax in (g_ax, x_ax):
        ax.axvline(l_bin, color="k", ls=":", lw=0.8)
        if window is not None:
            ax.axvspan(window[0] * l_bin, window[1] * l_bin, color="0.88", lw=0, zorder=0)
        ax.set_xlim(0, min(5.0, float(states[0][3]["h"].values.max())))
    g_ax.axhline(1, color="k", lw=0.5)
    g_ax.set_yscale("log")
    g_ax.set_ylim(bottom=0.08)  # room for the legend below the curves
    g_ax.set_ylabel("$g^*(h)$")
    g_ax.set_title(f"$l_{{bin}}$ = {l_bin:g}, snapshot {snapshot}", fontsize=7)
    g_ax.legend(fontsize=5, ncol=2, loc="lower right")
    x_ax.axhline(0, color="k", lw=0.5)
    x_ax.set_xlabel("$h^*$")
    x_ax.set_ylabel("$V^* - V^*_{null}$")
    if window is not None:
        x_ax.text(
            window[0] * l_bin, 0.02, " claim (e) window", transform=x_ax.get_xaxis_transform(), fontsize=5
        )
    x_ax.legend(fontsize=6, loc="upper right")
    return save(fig, paths)


def _fit_label(d, p, e):
    """Legend text of one state's fit: its parameters, or the model or status that replaces them."""
    sig = f"$\\sigma/\\sigma_0$={d.attrs['sigma']:g}"
    status = str(d.attrs.get("fit_status", "ok"))
    if status != "ok":
        why = str(d.attrs.get("fit_status_reason", "")).rpartition(": ")[2][:30]  # the parameters named
        reason = "" if status == "failed" else f" ({why})"
        return f"{sig}: fit {status}{reason}"
    if str(d.attrs.get("fit_model", MODEL.full)) == MODEL.well:
        return f"{sig}: well only, $\\epsilon$={p[0]:.2f}$\\pm${e[0]:.2f}, s={p[1]:.2f}$\\pm${e[1]:.2f}"
    return (
        f"{sig}: $\\epsilon$={p[0]:.2f}$\\pm${e[0]:.2f}, s={p[1]:.2f}$\\pm${e[1]:.2f}, "
        f"A={p[2]:.2f}$\\pm${e[2]:.2f}, $h_0$={p[3]:.2f}, w={p[4]:.2f}"
    )


def plot_potential(datasets, paths, h_max: float | None = None, jammed=(), window=None):
    """Fig. 9, one row per phi: V* = -ln g* (points with errors), the LJ + Gaussian fits (solid) and
    each state's null model V*_null (dashed, same colour, drawn over the points); V* - V*_null with
    its errors and, given `window` = (x_min, x_max) in h*/l_bin, claim (e)'s shoulder window shaded;
    the scaled fits V/eps against h/s. The legends sit right of the panels. A run in `jammed` ((phi,
    sigma) pairs) is drawn grey and labelled so."""
    jammed = set(jammed)
    phis, rows = _by_phi(datasets)
    colors = _sigma_colors(datasets)
    fig, axes = figure(8.5, 2.0 * len(phis) + 0.3, nrows=len(phis), ncols=3, squeeze=False)
    for r, phi in enumerate(phis):
        left, mid, right = axes[r]
        for d in rows[phi]:
            c = colors[float(d.attrs["sigma"])]
            p, e = d["fit_parameters"].values, d["fit_parameters_err"].values
            h, V, Ve = d["h"].values, d["V"].values, d["V_err"].values
            sel = np.isfinite(V) & (h <= (h_max or d.attrs["fit_h_max"]))
            status = str(d.attrs.get("fit_status", "ok"))
            label = _fit_label(d, p, e)
            jam = _is_jammed(d, jammed)
            if jam:
                c, label = (
                    JAMMED["color"],
                    f"$\\sigma/\\sigma_0$={d.attrs['sigma']:g}: jammed run (no steady state)",
                )
            bars = {"ms": 2.5, "color": c, "elinewidth": 0.4, "capsize": 0}
            left.errorbar(h[sel], V[sel], yerr=Ve[sel], fmt="x" if jam else ".", alpha=0.35, **bars)
            if "V_null" in d:
                # black over the coloured points: the structure random sequential addition makes alone
                left.plot(h[sel], d["V_null"].values[sel], "--", color="k", lw=0.9, zorder=6)
                x, xe = d["V_excess"].values, d["V_excess_err"].values
                ok = sel & np.isfinite(x)
                mid.errorbar(h[ok], x[ok], yerr=xe[ok], fmt="x" if jam else ".", alpha=0.6, **bars)
            in_fit = (h >= d.attrs["fit_h_min"]) & (h <= d.attrs["fit_h_max"])
            left.plot(
                h[in_fit],
                d["V_fit"].values[in_fit],
                "--" if jam else "-" if status == "ok" else ":",  # a fit that is not ok is dotted
                color=c,
                lw=1.0,
                zorder=5,
            )
            right.plot(d["x"].values, d["V_scaled"].values, "--" if jam else "-", color=c, label=label)
        if window is not None and rows[phi]:
            l_bin = float(rows[phi][0].attrs["l_bin"])
            mid.axvspan(window[0] * l_bin, window[1] * l_bin, color="0.85", lw=0, zorder=0)
            mid.text(
                window[0] * l_bin,
                0.97,
                " claim (e)\n window",
                transform=mid.get_xaxis_transform(),
                va="top",
                fontsize=5,
            )
        right.plot([], [], "--", color="k", lw=0.9, label="$V^*_{null}$ of each state (left, black dashed)")
        for ax in (left, mid, right):
            ax.axhline(0, color="k", lw=0.5)
        left.set_ylabel("$V^*(h)$")
        left.set_title(f"$\\phi$ = {phi:g}")
        mid.set_ylabel("$V^* - V^*_{null}$")
        right.set_ylim(-1.3, 1.5)
        right.set_ylabel("$V/\\epsilon$")
        right.legend(fontsize=5, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0)
    axes[-1, 0].set_xlabel("$h^*$")
    axes[-1, 1].set_xlabel("$h^*$")
    axes[-1, 2].set_xlabel("$h/s$")
    return save(fig, paths)


def plot_fourier(datasets, paths, q_show: float = 6.0, q_low: float = 1.0, jammed=()):
    """Fig. 11: transforms of the fitted potentials (top), the q^2 coefficient of the low-q quartic
    fit against sigma for each phi (bottom left), the transforms at the highest phi shifted to zero
    at q = 0 (bottom right). A run in `jammed` is drawn grey, dashed, and kept off the c2 lines."""
    jammed = set(jammed)
    phis, rows = _by_phi(datasets)
    colors = _sigma_colors(datasets)
    fig, axes = figure(7.0, 5.2, nrows=2, ncols=2)
    top = axes[0, 0]
    gs = top.get_gridspec()
    top.remove()
    axes[0, 1].remove()
    top = fig.add_subplot(gs[0, :])
    styles = ["-", "--", ":", "-."]
    for r, phi in enumerate(phis):
        for d in rows[phi]:
            q, Vq = d["q"].values, d["V_q"].values
            sel = q <= q_show
            jam = _is_jammed(d, jammed)
            top.plot(
                q[sel],
                Vq[sel],
                "--" if jam else styles[r % len(styles)],
                color=JAMMED["color"] if jam else colors[float(d.attrs["sigma"])],
                lw=JAMMED["lw"] if jam else None,
                label=_state_label(d) + (" (jammed)" if jam else ""),
            )
    top.axhline(0, color="k", lw=0.5)
    top.set_xlabel("$q_h$")
    top.set_ylabel("$\\tilde V^*(q_h)$")
    top.legend(ncol=3, fontsize=5)
    bl, br = axes[1]
    for r, phi in enumerate(phis):
        sig = np.array([float(d.attrs["sigma"]) for d in rows[phi]])
        c2 = np.array([float(d["lowq_coefficients"].values[1]) for d in rows[phi]])
        c2e = np.array([float(d["lowq_coefficients_err"].values[1]) for d in rows[phi]])
        jam = np.array([_is_jammed(d, jammed) for d in rows[phi]], dtype=bool)
        bl.plot(sig[jam], c2[jam], "x", color=JAMMED["color"], ms=6)
        bl.errorbar(
            sig[~jam],
            c2[~jam],
            yerr=c2e[~jam],
            fmt=MARKERS[r % len(MARKERS)] + "-",
            color=COLORS[r % len(COLORS)],
            label=f"$\\phi$ = {phi:g}",
        )
        # a c2 whose status is not ok (unresolved, or from a fit that is not ok): a grey ring
        bad = np.array(
            [
                str(d.attrs.get("lowq_status", "ok")) != "ok" or str(d.attrs.get("fit_status", "ok")) != "ok"
                for d in rows[phi]
            ]
        )
        bad &= ~jam
        bl.plot(sig[bad], c2[bad], "o", ms=9, mfc="none", mec="0.5", mew=0.8)
        # the same coefficient from the other low-q fit ranges: how stable it is
        for d, s in zip(rows[phi], sig, strict=True):
            alt = d["lowq_stability"].values[:, 1]
            bl.plot(np.full(alt.size, 1.12 * s), alt, "_", color=COLORS[r % len(COLORS)], ms=5, alpha=0.8)
    bl.plot([], [], "_", color="0.4", label="other $q_h$ fit ranges (offset right)")
    bl.plot([], [], "o", ms=9, mfc="none", mec="0.5", mew=0.8, label="status not ok (unresolved)")
    if any(_is_jammed(d, jammed) for d in datasets):
        bl.plot([], [], "x", color=JAMMED["color"], label="jammed run (no steady state)")
    bl.set_xscale("log")
    bl.set_xlabel("$\\sigma_{xy}/\\sigma_0$")
    q_fit = datasets[0].attrs["q_fit_max"]
    bl.set_ylabel(f"$q_h^2$ coefficient ($q_h \\leq$ {q_fit:g})")
    bl.legend()
    phi_top = phis[-1]
    for d in rows[phi_top]:
        q, Vq = d["q"].values, d["V_q"].values
        sel = q <= q_low
        jam = _is_jammed(d, jammed)
        br.plot(
            q[sel],
            Vq[sel] - Vq[0],
            "--" if jam else "-",
            color=JAMMED["color"] if jam else colors[float(d.attrs["sigma"])],
            label=f"$\\sigma/\\sigma_0$={d.attrs['sigma']:g}" + (" (jammed)" if jam else ""),
        )
    br.set_xlabel("$q_h$")
    br.set_ylabel("$\\tilde V^*(q_h) - \\tilde V^*(0)$")
    br.set_title(f"$\\phi$ = {phi_top:g}")
    br.legend()
    return save(fig, paths)
