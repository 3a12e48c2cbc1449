"""Figs. 8, 9 and 11 of the paper from tiles.nc, coarse.nc and potential.nc datasets (docs/contracts.md;
nothing recomputed but the wrapping of heights into their periodic cell for display).

freud's habit: each panel function draws its datasets into the Axes given (a new figure's when
None) and returns it; `figure_coarse_graining`, `figure_potential` and `figure_fourier` lay the
panels out and return the Figure; the figure scripts read the files and save. Nothing here reads
or writes a file.
"""

from __future__ import annotations

import numpy as np

from forcespace.plotstyle import COLORS, axes, figure
from forcespace.potential.correlation import fractional
from forcespace.potential.model import MODEL
from forcespace.statepoint import state_key

MARKERS = "osD^v<>p"
#: how a jammed run is drawn: its snapshots (often a single final one) are no steady state (docs/claims.md)
JAMMED = {"color": "0.55", "ls": "--", "lw": 0.8}


def jammed_states(flowcurve) -> set:
    """{(phi, sigma)} of the runs a flowcurve dataset (docs/contracts.md "flowcurve.nc") flags jammed
    (run_state 1, else status bit 1), rounded to 6 decimals; empty without a flow curve."""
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
    """Indices into `pots` (potential datasets, docs/contracts.md "potential.nc") of Fig. 8's
    states: each of `phis` (two, or one on a grid of one packing fraction) at `sigma`, or with
    sigma None at the highest stress where all flow ([] when there is none). A jammed run is never
    shown (no steady state): a configured stress where one jammed is an error naming it."""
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


def plot_vertices(points, lattice, ax=None, title: str = "", color="0.3", size: float = 1.5):
    """One snapshot's height vertices, points (n, 2) in h*, wrapped into the cell of the force
    tiling's lattice vectors (2, 2) in h*, with its eight periodic copies faint and the cell drawn;
    `size` is the marker size in points. Returns the Axes."""
    ax = axes(ax, 2.4, 2.3)
    pts = fractional(points, lattice) @ lattice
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
    ax.set_xlabel("$h_x^*$")
    ax.set_ylabel("$h_y^*$")
    return ax


def _h_axis(ax, pots, window):
    """Fig. 8's h* axis: l_bin dotted, claim (e)'s window (x_min, x_max in h*/l_bin) shaded, up to 5."""
    l_bin = float(pots[0].attrs["l_bin"])
    ax.axvline(l_bin, color="k", ls=":", lw=0.8)
    if window is not None:
        ax.axvspan(window[0] * l_bin, window[1] * l_bin, color="0.88", lw=0, zorder=0)
    ax.set_xlim(0, min(5.0, float(pots[0]["h"].values.max())))
    return l_bin


def plot_pair_correlation(pots, ax=None, window=None):
    """Fig. 8's top right panel from potential datasets (docs/contracts.md "potential.nc"), one
    colour each in order: g*(h) (h,) of the coarse-grained points with its error band, of all
    vertices (faint) and of the null model (dashed), against h* up to 5, with l_bin dotted and
    claim (e)'s window (`window` = (x_min, x_max) in h*/l_bin) shaded. Returns the Axes."""
    ax = axes(ax, 3.0, 2.3)
    styles = ["-", "--"]
    for r, pot in enumerate(pots):
        c = COLORS[r % len(COLORS)]
        h = pot["h"].values
        phi = f"$\\phi$={pot.attrs['phi']:g}"
        g_raw = np.where(pot["g_raw"].values > 0, pot["g_raw"].values, np.nan)
        ax.plot(h, g_raw, styles[r % 2], color="0.6", lw=0.7, label=f"{phi}: all vertices")
        g, e = pot["g"].values, pot["g_err"].values
        g = np.where(g > 0, g, np.nan)  # log axis: no pairs (h < l_bin) is left blank
        ax.plot(h, g, "-", color=c, lw=0.8, label=f"{phi}: coarse-grained")
        ax.fill_between(h, g - e, g + e, color=c, alpha=0.25, lw=0)
        if "g_null" in pot:
            g_null = np.where(pot["g_null"].values > 0, pot["g_null"].values, np.nan)
            ax.plot(h, g_null, "--", color=c, lw=1.4, zorder=5, label=f"{phi}: null model")
    l_bin = _h_axis(ax, pots, window)
    ax.axhline(1, color="k", lw=0.5)
    ax.set_yscale("log")
    ax.set_ylim(bottom=0.08)  # room for the legend below the curves
    ax.set_ylabel("$g^*(h)$")
    ax.set_title(f"$l_{{bin}}$ = {l_bin:g}", fontsize=7)
    ax.legend(fontsize=5, ncol=2, loc="lower right")
    return ax


def plot_excess_potential(pots, ax=None, window=None):
    """Fig. 8's bottom right panel from potential datasets (docs/contracts.md "potential.nc"), one
    colour each in order: V* - V*_null (h,) with its errors against h* up to 5, where the packing
    fractions differ near h* = 2, with l_bin dotted and claim (e)'s window (`window` = (x_min,
    x_max) in h*/l_bin) shaded. Returns the Axes."""
    ax = axes(ax, 3.0, 2.3)
    for r, pot in enumerate(pots):
        if "g_null" in pot:
            x, xe = pot["V_excess"].values, pot["V_excess_err"].values
            ax.errorbar(
                pot["h"].values, x, yerr=xe, fmt="o-", ms=2, lw=0.7, elinewidth=0.5, capsize=0,
                color=COLORS[r % len(COLORS)], label=f"$\\phi$={pot.attrs['phi']:g}",
            )  # fmt: skip
    l_bin = _h_axis(ax, pots, window)
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("$h^*$")
    ax.set_ylabel("$V^* - V^*_{null}$")
    if window is not None:
        ax.text(window[0] * l_bin, 0.02, " claim (e) window", transform=ax.get_xaxis_transform(), fontsize=5)
    ax.legend(fontsize=6, loc="upper right")
    return ax


def figure_coarse_graining(states, strains=None, window=None):
    """Fig. 8: the coarse-graining at two packing fractions and one stress, both runs flowing.

    states: [(raw points (n, 2), coarse-grained points (m, 2), lattice (2, 2), potential dataset)]
    of one snapshot per state (h*; docs/contracts.md "potential.nc"), the CST state first. Per
    state (a row): plot_vertices before and after coarse-graining; right, top:
    plot_pair_correlation; right, bottom: plot_excess_potential, with claim (e)'s window (`window`
    = (x_min, x_max) in h*/l_bin) shaded. One state (a grid of one packing fraction) leaves the
    second row empty, none says that no stress flows. The caller keeps jammed runs out (a jammed
    run has no steady state to show). `strains`: the strain of each state's snapshot (in its
    row's title; the snapshot's index depends on how much of the run a file holds). Returns the
    Figure."""
    fig, panels = figure(7.0, 4.6, nrows=2, ncols=3, gridspec_kw={"width_ratios": [1, 1, 1.5]})
    g_ax, x_ax = panels[0, 2], panels[1, 2]
    for ax in panels[len(states) :, :2].ravel():
        ax.axis("off")
    if not states:
        g_ax.text(0.5, 0.5, "no stress at which the runs flow", transform=g_ax.transAxes, ha="center")
        return fig
    for r, (raw, kept, lattice, pot) in enumerate(states):
        at = "" if strains is None else f", strain {float(strains[r]):.2f}"
        title = f"{_state_label(pot)}: all vertices ({len(raw)}){at}"
        plot_vertices(raw, lattice, ax=panels[r, 0], title=title, color="0.3", size=1.5)
        kept_title, color = f"coarse-grained ({len(kept)})", COLORS[r % len(COLORS)]
        plot_vertices(kept, lattice, ax=panels[r, 1], title=kept_title, color=color, size=4)
        panels[r, 1].set_ylabel("")
    for ax in panels[:-1, :2].ravel():  # the h_x* axes are labelled on the bottom row
        ax.set_xlabel("")
    pots = [pot for *_, pot in states]
    plot_pair_correlation(pots, ax=g_ax, window=window)
    plot_excess_potential(pots, ax=x_ax, window=window)
    g_ax.set_title(f"$l_{{bin}}$ = {float(pots[0].attrs['l_bin']):g}", fontsize=7)
    return fig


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


def _style(d, jammed, colors):
    """A state's colour and whether it jammed (grey then)."""
    jam = _is_jammed(d, jammed)
    return (JAMMED["color"] if jam else colors[float(d.attrs["sigma"])]), jam


def _shown(d, h_max):
    """The bins (h,) of V* shown: finite, and up to h_max (else the fit's upper end)."""
    h, V = d["h"].values, d["V"].values
    return np.isfinite(V) & (h <= (h_max or d.attrs["fit_h_max"]))


def _bars(c):
    return {"ms": 2.5, "color": c, "elinewidth": 0.4, "capsize": 0}


def plot_potential(datasets, ax=None, h_max: float | None = None, jammed=(), colors=None):
    """Fig. 9's left panel from potential datasets of one phi (docs/contracts.md "potential.nc"):
    V* = -ln g* (h,) against h* (points with errors, up to `h_max`, else each fit's upper end), the
    LJ + Gaussian fit V_fit (h,) over its range (solid; dotted when its status is not ok) and each
    state's null model V*_null (h,) (black dashed, over the points). One colour per stress
    (`colors`: {sigma: colour}, else from these datasets); a run in `jammed` ((phi, sigma) pairs)
    grey. Returns the Axes."""
    ax = axes(ax, 2.8, 2.3)
    jammed, colors = set(jammed), colors or _sigma_colors(datasets)
    for d in datasets:
        c, jam = _style(d, jammed, colors)
        h, V, Ve = d["h"].values, d["V"].values, d["V_err"].values
        sel = _shown(d, h_max)
        ax.errorbar(h[sel], V[sel], yerr=Ve[sel], fmt="x" if jam else ".", alpha=0.35, **_bars(c))
        if "V_null" in d:
            # black over the coloured points: the structure random sequential addition makes alone
            ax.plot(h[sel], d["V_null"].values[sel], "--", color="k", lw=0.9, zorder=6)
        in_fit = (h >= d.attrs["fit_h_min"]) & (h <= d.attrs["fit_h_max"])
        status = str(d.attrs.get("fit_status", "ok"))
        ax.plot(
            h[in_fit],
            d["V_fit"].values[in_fit],
            "--" if jam else "-" if status == "ok" else ":",  # a fit that is not ok is dotted
            color=c,
            lw=1.0,
            zorder=5,
        )
    ax.axhline(0, color="k", lw=0.5)
    ax.set_ylabel("$V^*(h)$")
    if datasets:
        ax.set_title(f"$\\phi$ = {state_key(datasets[0].attrs['phi'], datasets[0].attrs['sigma'])[0]:g}")
    ax.set_xlabel("$h^*$")
    return ax


def plot_potential_excess(datasets, ax=None, h_max: float | None = None, jammed=(), window=None, colors=None):
    """Fig. 9's middle panel from potential datasets of one phi (docs/contracts.md "potential.nc"):
    V* - V*_null (h,) with its errors against h* (the bins of plot_potential), and, given `window`
    = (x_min, x_max) in h*/l_bin, claim (e)'s shoulder window shaded; `colors` and `jammed` as
    plot_potential. Returns the Axes."""
    ax = axes(ax, 2.8, 2.3)
    jammed, colors = set(jammed), colors or _sigma_colors(datasets)
    for d in datasets:
        c, jam = _style(d, jammed, colors)
        if "V_null" in d:
            h, x, xe = d["h"].values, d["V_excess"].values, d["V_excess_err"].values
            ok = _shown(d, h_max) & np.isfinite(x)
            ax.errorbar(h[ok], x[ok], yerr=xe[ok], fmt="x" if jam else ".", alpha=0.6, **_bars(c))
    if window is not None and datasets:
        l_bin = float(datasets[0].attrs["l_bin"])
        ax.axvspan(window[0] * l_bin, window[1] * l_bin, color="0.85", lw=0, zorder=0)
        ax.text(
            window[0] * l_bin,
            0.97,
            " claim (e)\n window",
            transform=ax.get_xaxis_transform(),
            va="top",
            fontsize=5,
        )
    ax.axhline(0, color="k", lw=0.5)
    ax.set_ylabel("$V^* - V^*_{null}$")
    ax.set_xlabel("$h^*$")
    return ax


def plot_scaled_potential(datasets, ax=None, jammed=(), colors=None):
    """Fig. 9's right panel from potential datasets of one phi (docs/contracts.md "potential.nc"):
    the scaled fits V/eps (x,) against x = h/s (dimensionless), each labelled with its fit
    parameters (or the status that replaces them), the legend right of the panel; `colors` and
    `jammed` as plot_potential. Returns the Axes."""
    ax = axes(ax, 2.8, 2.3)
    jammed, colors = set(jammed), colors or _sigma_colors(datasets)
    for d in datasets:
        c, jam = _style(d, jammed, colors)
        label = _fit_label(d, d["fit_parameters"].values, d["fit_parameters_err"].values)
        if jam:
            label = f"$\\sigma/\\sigma_0$={d.attrs['sigma']:g}: jammed run (no steady state)"
        ax.plot(d["x"].values, d["V_scaled"].values, "--" if jam else "-", color=c, label=label)
    ax.plot([], [], "--", color="k", lw=0.9, label="$V^*_{null}$ of each state (left, black dashed)")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_ylim(-1.3, 1.5)
    ax.set_ylabel("$V/\\epsilon$")
    ax.legend(fontsize=5, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0)
    ax.set_xlabel("$h/s$")
    return ax


def figure_potential(datasets, h_max: float | None = None, jammed=(), window=None):
    """Fig. 9 from potential datasets (docs/contracts.md "potential.nc"), one row per phi:
    plot_potential, plot_potential_excess (claim (e)'s window shaded, `window` = (x_min, x_max)
    in h*/l_bin) and plot_scaled_potential, one colour per stress across the rows; a run in
    `jammed` ((phi, sigma) pairs) is drawn grey and labelled so. Returns the Figure."""
    phis, rows = _by_phi(datasets)
    colors = _sigma_colors(datasets)
    fig, panels = figure(8.5, 2.0 * len(phis) + 0.3, nrows=len(phis), ncols=3, squeeze=False)
    for (left, mid, right), phi in zip(panels, phis, strict=True):
        plot_potential(rows[phi], ax=left, h_max=h_max, jammed=jammed, colors=colors)
        plot_potential_excess(rows[phi], ax=mid, h_max=h_max, jammed=jammed, window=window, colors=colors)
        plot_scaled_potential(rows[phi], ax=right, jammed=jammed, colors=colors)
    for ax in panels[:-1].ravel():  # the h* and h/s axes are labelled on the bottom row
        ax.set_xlabel("")
    return fig


def plot_transforms(datasets, ax=None, q_show: float = 6.0, jammed=()):
    """Fig. 11's top panel from potential datasets (docs/contracts.md "potential.nc"): the
    transforms V~*(q_h) (q,) in h*^2 of the fitted potentials against q_h (units of 1/h*) up to `q_show`,
    one colour per stress and one line style per phi; a run in `jammed` grey and dashed. Returns
    the Axes."""
    ax = axes(ax, 7.0, 2.6)
    jammed = set(jammed)
    phis, rows = _by_phi(datasets)
    colors = _sigma_colors(datasets)
    styles = ["-", "--", ":", "-."]
    for r, phi in enumerate(phis):
        for d in rows[phi]:
            q, Vq = d["q"].values, d["V_q"].values
            sel = q <= q_show
            jam = _is_jammed(d, jammed)
            ax.plot(
                q[sel],
                Vq[sel],
                "--" if jam else styles[r % len(styles)],
                color=JAMMED["color"] if jam else colors[float(d.attrs["sigma"])],
                lw=JAMMED["lw"] if jam else None,
                label=_state_label(d) + (" (jammed)" if jam else ""),
            )
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("$q_h$")
    ax.set_ylabel("$\\tilde V^*(q_h)$")
    ax.legend(ncol=3, fontsize=5)
    return ax


def plot_lowq_coefficient(datasets, ax=None, jammed=()):
    """Fig. 11's bottom left panel from potential datasets (docs/contracts.md "potential.nc"): the
    q_h^2 coefficient of the low-q quartic fit (lowq_coefficients (power,), units h*^(2 + power))
    against sigma/sigma0 for each phi with its error, a grey ring where its status is not ok, and
    the same coefficient from the other low-q fit ranges (lowq_stability (lowq_range, power))
    offset right; a run in `jammed` is a grey cross, kept off the lines. Returns the Axes."""
    ax = axes(ax, 3.5, 2.6)
    jammed = set(jammed)
    phis, rows = _by_phi(datasets)
    for r, phi in enumerate(phis):
        sig = np.array([float(d.attrs["sigma"]) for d in rows[phi]])
        c2 = np.array([float(d["lowq_coefficients"].values[1]) for d in rows[phi]])
        c2e = np.array([float(d["lowq_coefficients_err"].values[1]) for d in rows[phi]])
        jam = np.array([_is_jammed(d, jammed) for d in rows[phi]], dtype=bool)
        ax.plot(sig[jam], c2[jam], "x", color=JAMMED["color"], ms=6)
        ax.errorbar(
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
        ax.plot(sig[bad], c2[bad], "o", ms=9, mfc="none", mec="0.5", mew=0.8)
        # the same coefficient from the other low-q fit ranges: how stable it is
        for d, s in zip(rows[phi], sig, strict=True):
            alt = d["lowq_stability"].values[:, 1]
            ax.plot(np.full(alt.size, 1.12 * s), alt, "_", color=COLORS[r % len(COLORS)], ms=5, alpha=0.8)
    ax.plot([], [], "_", color="0.4", label="other $q_h$ fit ranges (offset right)")
    ax.plot([], [], "o", ms=9, mfc="none", mec="0.5", mew=0.8, label="status not ok (unresolved)")
    if any(_is_jammed(d, jammed) for d in datasets):
        ax.plot([], [], "x", color=JAMMED["color"], label="jammed run (no steady state)")
    ax.set_xscale("log")
    ax.set_xlabel("$\\sigma_{xy}/\\sigma_0$")
    q_fit = datasets[0].attrs["q_fit_max"]
    ax.set_ylabel(f"$q_h^2$ coefficient ($q_h \\leq$ {q_fit:g})")
    ax.legend()
    return ax


def plot_shifted_transforms(datasets, ax=None, q_low: float = 1.0, jammed=()):
    """Fig. 11's bottom right panel from potential datasets (docs/contracts.md "potential.nc"): the
    transforms V~*(q_h) - V~*(0) (q,) in h*^2 at the highest phi of `datasets` against q_h (units of 1/h*)
    up to `q_low`, one colour per stress as in plot_transforms; a run in `jammed` grey and dashed.
    Returns the Axes."""
    ax = axes(ax, 3.5, 2.6)
    jammed = set(jammed)
    phis, rows = _by_phi(datasets)
    colors = _sigma_colors(datasets)
    phi_top = phis[-1]
    for d in rows[phi_top]:
        q, Vq = d["q"].values, d["V_q"].values
        sel = q <= q_low
        jam = _is_jammed(d, jammed)
        ax.plot(
            q[sel],
            Vq[sel] - Vq[0],
            "--" if jam else "-",
            color=JAMMED["color"] if jam else colors[float(d.attrs["sigma"])],
            label=f"$\\sigma/\\sigma_0$={d.attrs['sigma']:g}" + (" (jammed)" if jam else ""),
        )
    ax.set_xlabel("$q_h$")
    ax.set_ylabel("$\\tilde V^*(q_h) - \\tilde V^*(0)$")
    ax.set_title(f"$\\phi$ = {phi_top:g}")
    ax.legend()
    return ax


def figure_fourier(datasets, q_show: float = 6.0, q_low: float = 1.0, jammed=()):
    """Fig. 11 from potential datasets (docs/contracts.md "potential.nc"): plot_transforms across
    the top, plot_lowq_coefficient (bottom left) and plot_shifted_transforms (bottom right). A run
    in `jammed` ((phi, sigma) pairs) is drawn grey, dashed, and kept off the c2 lines. Returns the
    Figure."""
    fig, panels = figure(7.0, 5.2, nrows=2, ncols=2)
    gs = panels[0, 0].get_gridspec()
    panels[0, 0].remove()
    panels[0, 1].remove()
    plot_transforms(datasets, ax=fig.add_subplot(gs[0, :]), q_show=q_show, jammed=jammed)
    plot_lowq_coefficient(datasets, ax=panels[1, 0], jammed=jammed)
    plot_shifted_transforms(datasets, ax=panels[1, 1], q_low=q_low, jammed=jammed)
    return fig
