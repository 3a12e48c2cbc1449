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


def plot_coarse_graining(raw_points, coarse_points, lattice, pot, paths, snapshot: int = 0, jammed=()):
    """Fig. 8: one snapshot's height vertices (wrapped into the lattice cell) before and after
    coarse-graining, and g*(h) of all vertices, of the coarse-grained ones and of their null model
    (potential.nc). A state in `jammed` says so in its title."""
    fig, axes = figure(7.0, 2.6, ncols=3, gridspec_kw={"width_ratios": [1, 1, 1.3]})
    raw = fractional(raw_points, lattice) @ lattice
    kept = fractional(coarse_points, lattice) @ lattice
    l_bin = float(pot.attrs["l_bin"])
    for ax, pts, title, c in (
        (axes[0], raw, f"all vertices ({len(raw)})", "0.3"),
        (axes[1], kept, f"coarse-grained ({len(kept)})", COLORS[1]),
    ):
        # the cell and its eight periodic copies, faint, as in the paper's tiling figure
        for i in (-1, 0, 1):
            for j in (-1, 0, 1):
                shift = i * lattice[0] + j * lattice[1]
                faint = (i, j) != (0, 0)
                ax.plot(
                    pts[:, 0] + shift[0],
                    pts[:, 1] + shift[1],
                    ".",
                    ms=2 if c == "0.3" else 4,
                    color=c,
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
        ax.set_xlabel("$h_x^*$")
        ax.set_title(title)
    axes[0].set_ylabel("$h_y^*$")
    ax = axes[2]
    h = pot["h"].values
    for name, label, c in (("g_raw", "all vertices", "0.3"), ("g", f"$l_{{bin}}$ = {l_bin:g}", COLORS[1])):
        g, e = pot[name].values, pot[f"{name}_err"].values
        g = np.where(g > 0, g, np.nan)  # log axis: no pairs (h < l_bin) is left blank
        ax.plot(h, g, "-", color=c, label=label)
        ax.fill_between(h, g - e, g + e, color=c, alpha=0.3, lw=0)
    if "g_null" in pot:
        g = np.where(pot["g_null"].values > 0, pot["g_null"].values, np.nan)
        ax.plot(h, g, "--", color="k", lw=0.8, label="null: uniform points, same $l_{bin}$")
    ax.axvline(l_bin, color="k", ls=":", lw=0.8)
    ax.axhline(1, color="k", lw=0.5)
    ax.set_yscale("log")
    ax.set_xlabel("$h^*$")
    ax.set_ylabel("$g^*(h)$")
    jam = " (jammed run: no steady state)" if _is_jammed(pot, set(jammed)) else ""
    ax.set_title(f"{_state_label(pot)}, snapshot {snapshot}{jam}", fontsize=6 if jam else None)
    ax.legend()
    return save(fig, paths)


def plot_potential(datasets, paths, h_max: float | None = None, jammed=()):
    """Fig. 9: V* = -ln g* (points with errors), the LJ + Gaussian fits and the null model V*_null
    (dashed, same colour) per state point, one row per phi (left); the scaled fits V/eps against
    h/s (right). A run in `jammed` ((phi, sigma) pairs) is drawn grey and dashed and labelled so."""
    jammed = set(jammed)
    phis, rows = _by_phi(datasets)
    colors = _sigma_colors(datasets)
    fig, axes = figure(7.0, 2.3 * len(phis), nrows=len(phis), ncols=2, squeeze=False)
    for r, phi in enumerate(phis):
        left, right = axes[r]
        for d in rows[phi]:
            c = colors[float(d.attrs["sigma"])]
            p, e = d["fit_parameters"].values, d["fit_parameters_err"].values
            h, V, Ve = d["h"].values, d["V"].values, d["V_err"].values
            sel = np.isfinite(V) & (h <= (h_max or d.attrs["fit_h_max"]))
            label = (
                f"$\\sigma/\\sigma_0$={d.attrs['sigma']:g}: $\\epsilon$={p[0]:.2f}$\\pm${e[0]:.2f}, "
                f"s={p[1]:.2f}$\\pm${e[1]:.2f}, A={p[2]:.2f}$\\pm${e[2]:.2f}, $h_0$={p[3]:.2f}, w={p[4]:.2f}"
            )
            status = str(d.attrs.get("fit_status", "ok"))
            if str(d.attrs.get("fit_model", MODEL.full)) == MODEL.well:
                label = (
                    f"$\\sigma/\\sigma_0$={d.attrs['sigma']:g}: well only (bump not significant), "
                    f"$\\epsilon$={p[0]:.2f}$\\pm${e[0]:.2f}, s={p[1]:.2f}$\\pm${e[1]:.2f}"
                )
            if status != "ok":
                label = f"$\\sigma/\\sigma_0$={d.attrs['sigma']:g}: fit {status}" + (
                    "" if status == "failed" else f" ({str(d.attrs.get('fit_status_reason', ''))[:40]})"
                )
            jam = _is_jammed(d, jammed)
            if jam:
                c, label = (
                    JAMMED["color"],
                    f"$\\sigma/\\sigma_0$={d.attrs['sigma']:g}: jammed run (no steady state)",
                )
            left.errorbar(h[sel], V[sel], yerr=Ve[sel], fmt="x" if jam else ".", color=c, alpha=0.6)
            if "V_null" in d:
                left.plot(h[sel], d["V_null"].values[sel], "--", color=c, lw=0.7)
            hf = h[(h >= d.attrs["fit_h_min"]) & (h <= d.attrs["fit_h_max"])]
            left.plot(
                hf,
                d["V_fit"].values[(h >= d.attrs["fit_h_min"]) & (h <= d.attrs["fit_h_max"])],
                "--" if jam else "-" if status == "ok" else ":",  # a fit that is not ok is dotted
                color=c,
                label=label,
            )
            right.plot(
                d["x"].values,
                d["V_scaled"].values,
                "--" if jam else "-",
                color=c,
                label=f"$\\sigma/\\sigma_0$={d.attrs['sigma']:g}" + (" (jammed)" if jam else ""),
            )
        left.plot([], [], "--", color="0.3", lw=0.7, label="$V^*_{null}$: uniform points, same $l_{bin}$")
        left.axhline(0, color="k", lw=0.5)
        left.set_ylabel("$V^*(h)$")
        left.set_title(f"$\\phi$ = {phi:g}")
        left.legend(fontsize=5, loc="upper right")
        right.axhline(0, color="k", lw=0.5)
        right.set_ylim(-1.3, 1.5)
        right.set_ylabel("$V/\\epsilon$")
        right.legend(loc="upper right")
    axes[-1, 0].set_xlabel("$h^*$")
    axes[-1, 1].set_xlabel("$h/s$")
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
