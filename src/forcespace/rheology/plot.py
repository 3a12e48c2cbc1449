"""Figs. 1-3 of the paper from flowcurve.nc, meanfield.nc and shear_rate_pdf.nc datasets (docs/contracts.md;
nothing recomputed).

freud's habit: `plot_flow_curve(fc, mf, ax=None)`, `plot_flow_state_diagram(mf, ax=None)` and
`plot_shear_rate_pdf(pdf, phi, ax=None)` draw into the Axes given (a new figure's when None) and
return it; `figure_shear_rate_pdf` stacks one PDF panel per phi and returns the Figure; the figure
scripts read the files and save. Nothing here reads or writes a file.
"""

from __future__ import annotations

import math

import numpy as np

from forcespace.plotstyle import COLORS, axes, figure
from forcespace.rheology.flowcurve import RUN_STATES, STATUS_JAMMED, STATUS_OVERLAP, STATUS_TRUNCATED
from forcespace.rheology.meanfield import PARAMETERS, slab_thickness, stress_axis_factor

MARKERS = "osD^v<>p"


def _color(k):
    return COLORS[k % len(COLORS)]


def plot_flow_curve(fc, mf, ax=None, title: str | None = None):
    """Fig. 1 from a flowcurve dataset and a meanfield dataset (docs/contracts.md "flowcurve.nc",
    "meanfield.nc"): eta_r (eta0) against sigma (sigma0) of each state point (state,) per phi level
    (phi_level,) on log-log axes with errors, the fitted mean-field curves (solid) and those of the
    paper's constants with fitted jamming fractions (dashed), both (phi_level, sigma_curve), the
    eta_r ~ sigma line and the jammed state points (crosses, at the top edge when their eta_r is
    not finite). Truncated runs (stopped by a budget, flowing) are drawn with a grey ring around
    their marker; a beta or a fit whose status is not ok says so in the legend; the top axis is the
    paper's stress under the slab hypothesis. Returns the Axes."""
    ax = axes(ax, 5.2, 3.0)
    phi, sigma = fc["phi"].values, fc["sigma"].values
    eta, err = fc["viscosity"].values, fc["viscosity_err"].values
    used = mf["used_in_fit"].values.astype(bool)
    jammed = fc["jammed"].values.astype(bool)
    truncated = (fc["status"].values.astype(int) & STATUS_TRUNCATED).astype(bool)
    levels = mf["phi_level"].values
    s_curve = mf["sigma_curve"].values
    finite = np.isfinite(eta) & (eta > 0)
    shown = finite & ~jammed  # a jammed run's eta_r (gammadot -> 0) must not set the axis range
    top = np.nanmax(np.where(shown, eta, np.nan)) * 3 if shown.any() else 10.0
    for k, level in enumerate(levels):
        c, m = _color(k), MARKERS[k % len(MARKERS)]
        at = phi == level
        ok = at & used
        beta, beta_err = float(mf["beta"].values[k]), float(mf["beta_err"].values[k])
        label = f"$\\phi$ = {level:g}" + (
            f", $\\beta$ = {beta:.3g} $\\pm$ {beta_err:.2g}" if math.isfinite(beta) else ""
        )
        status = str(mf["beta_status"].values[k]) if "beta_status" in mf else "ok"
        if status != "ok":
            label += " (no $\\beta$: window not covered)" if not math.isfinite(beta) else f" ({status})"
        ax.errorbar(sigma[ok], eta[ok], yerr=err[ok], fmt=m, color=c, label=label)
        cut = at & truncated & finite & ~jammed
        ax.plot(sigma[cut], eta[cut], "o", ms=9, mfc="none", mec="0.5", mew=0.8)
        other = at & ~used & ~jammed & finite
        ax.plot(sigma[other], eta[other], m, mfc="none", color=c)
        jam = at & jammed
        ax.plot(sigma[jam], np.where(finite[jam], np.minimum(eta[jam], top), top), "x", color=c, ms=6)
        ax.plot(s_curve, mf["viscosity_curve"].values[k], "-", color=c, lw=1)
        ax.plot(s_curve, mf["viscosity_curve_paper"].values[k], "--", color=c, lw=0.8)
    ax.plot([], [], "k-", lw=1, label="mean-field fit")
    ax.plot([], [], "k--", lw=0.8, label="paper's $\\sigma^*$, $\\alpha^0$, $\\alpha^\\mu$")
    if jammed.any():
        ax.plot([], [], "kx", ms=6, label="jammed")
    if np.any(~used & ~jammed & finite):
        ax.plot([], [], "ko", mfc="none", label="not fitted (flagged)")
    if np.any(truncated & finite & ~jammed):
        ax.plot([], [], "o", ms=9, mfc="none", mec="0.5", mew=0.8, label="truncated (budget), not jammed")
    flowing = used & finite
    if flowing.any():  # eta_r ~ sigma through the geometric centre of the flowing points
        s_ref = math.exp(np.mean(np.log(sigma[flowing])))
        e_ref = math.exp(np.mean(np.log(eta[flowing])))
        ax.plot(s_curve, e_ref * s_curve / s_ref, ":", color="0.3", label="$\\eta_r \\propto \\sigma$")
    window = _beta_window(mf)
    if window:  # the one declared window of every beta (our axis)
        ax.axvspan(*window, color="0.93", lw=0, zorder=0)
        ax.plot([], [], "s", color="0.93", ms=6, label=f"$\\beta$ window {window[0]:g}-{window[1]:g}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    if shown.any():
        ax.set_ylim(np.nanmin(np.where(shown, eta, np.nan)) / 3, top * 1.5)
    ax.set_xlim(s_curve[0], s_curve[-1])
    ax.set_xlabel("$\\sigma_{xy} / \\sigma_0$ (our axis)")
    ax.set_ylabel("$\\eta_r$")
    _paper_stress_axis(ax, mf)
    status = mf.attrs.get("fit_status", "ok")
    if status != "ok":
        why = mf.attrs.get("fit_status_reason", "")
        head = "no mean-field fit" if status == "failed" else f"mean-field fit {status}"
        ax.text(0.02, 0.02, f"{head}: {why}"[:110], transform=ax.transAxes, fontsize=6)
    note = _contact_note(fc)
    if note:
        ax.text(0.98, 0.02, note, transform=ax.transAxes, fontsize=5.5, ha="right")
    if title:
        ax.set_title(title, pad=22)  # above the top (paper's stress) axis
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0)
    return ax


def _beta_window(mf):
    """(sigma_min, sigma_max) of beta's declared window from meanfield.nc's parameters, or None."""
    import json

    try:
        p = json.loads(mf.attrs.get("parameters", "{}"))
        return float(p["thickening_sigma_min"]), float(p["thickening_sigma_max"])
    except (ValueError, KeyError, TypeError):
        return None


def _contact_note(fc) -> str:
    """The runs' contact model as the figure states it: the range of the production kn and of the
    production's largest overlap (flowcurve.nc, from sim.nc), and how many exceed the target."""
    if "kn" not in fc:
        return ""
    kn, big = fc["kn"].values, fc["production_max_overlap"].values
    if not np.isfinite(kn).any():
        return ""
    text = f"$k_n$ {np.nanmin(kn):.3g}-{np.nanmax(kn):.3g} $F_0/a$"
    if np.isfinite(big).any():
        text += f", largest overlap {np.nanmin(big):.2g}-{np.nanmax(big):.2g} $a$"
    above = int(np.count_nonzero(fc["status"].values.astype(int) & STATUS_OVERLAP))
    return text + (f" ({above} above target)" if above else "")


def _paper_stress_axis(ax, mf):
    """Top axis: the paper's stress under the slab hypothesis, sigma/(c sigma0) with c =
    `slab_thickness()` = 2.27 fixed by the geometry (docs/physics.md "The paper's stress axis"),
    labelled as a hypothesis, with its test sigma*_fit / 0.78 beside. Every number of the workflow
    stays on the bottom axis (ours)."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator

    c = slab_thickness()
    top = ax.secondary_xaxis("top", functions=(lambda s: s / c, lambda s: s * c))
    lo, hi = (v / c for v in ax.get_xlim())
    ticks = [m * 10.0**e for e in range(-3, 4) for m in (1, 2, 5) if lo <= m * 10.0**e <= hi]
    top.xaxis.set_major_locator(FixedLocator(ticks))  # 1-2-5 steps: labels a third of a decade apart
    top.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    top.xaxis.set_minor_locator(NullLocator())
    k = PARAMETERS.index("sigma_star")
    test, test_err = stress_axis_factor(
        float(mf["fit_parameters"].values[k]), float(mf["fit_parameters_err"].values[k])
    )
    fitted = (
        f"; its test $\\sigma^*_{{fit}}/0.78$ = {test:.3g} $\\pm$ {test_err:.2g}"
        if math.isfinite(test)
        else ""
    )
    top.set_xlabel(
        "hypothesis, paper's axis: $\\sigma_{xy} / (c\\,\\sigma_0)$, "
        f"slab $c = 2\\langle a\\rangle$ = {c:.3g}\n{fitted[2:]}",
        fontsize=6.5,
    )
    return top


STATE_STYLE = {
    0: ("o", "CST"),
    1: ("s", "DST"),
    2: ("x", "jammed"),
    3: ("+", "excluded"),
    4: ("d", "no slope"),
}


def plot_flow_state_diagram(mf, ax=None):
    """Fig. 2 from a meanfield dataset (docs/contracts.md "meanfield.nc"): the flow-state diagram in
    (phi, sigma/sigma0): the DST envelope (envelope_point,) dashed and the shear-jamming line (jamming_point,)
    solid, both with their standard-error bands (grey), vertical lines at phi_C, phi_J^mu, phi_J^0,
    each simulated point (state,) marked CST / DST by its own local slope d ln eta_r / d ln sigma
    (dimensionless, printed below it with its error), jammed or excluded; a red ring where the
    fitted model's own slope there is on the other side of 1 (the point and the envelope
    disagree). Returns the Axes."""
    ax = axes(ax, 5.2, 3.0)
    phi, sigma, state = mf["phi"].values, mf["sigma"].values, mf["flow_state"].values
    pc, pmu, p0 = (float(mf[n]) for n in ("phi_C", "phi_J_mu", "phi_J_0"))
    lo = np.nanmin([phi.min(), pc if math.isfinite(pc) else phi.min()]) - 0.02
    hi = np.nanmax([phi.max(), p0 if math.isfinite(p0) else phi.max()]) + 0.01
    env_phi, env_sig = mf["envelope_phi"].values, mf["envelope_sigma"].values
    keep = np.isfinite(env_phi) & (env_phi <= hi)
    ax.plot(env_phi[keep], env_sig[keep], "--", color="k", label="DST envelope $d\\dot\\gamma/d\\sigma = 0$")
    env_err = mf["envelope_phi_err"].values[keep]
    ax.fill_betweenx(env_sig[keep], env_phi[keep] - env_err, env_phi[keep] + env_err, color="0.85", lw=0)
    sj_phi, sj_sig, sj_err = (mf[n].values for n in ("jamming_phi", "jamming_sigma", "jamming_sigma_err"))
    ax.fill_between(sj_phi, sj_sig - sj_err, sj_sig + sj_err, color="0.85", lw=0)
    ax.plot(sj_phi, sj_sig, "-", color="k", label="shear jamming")
    for value, err, name, color in (
        (pc, float(mf["phi_C_err"]), "\\phi_C", _color(0)),
        (pmu, float(mf["phi_J_mu_err"]), "\\phi_J^\\mu", _color(1)),
        (p0, float(mf["phi_J_0_err"]), "\\phi_J^0", _color(2)),
    ):
        if math.isfinite(value):
            ax.axvline(value, ls="-.", color=color, lw=0.9, label=f"${name}$ = {value:.4f} $\\pm$ {err:.1g}")
    for code, (marker, label) in STATE_STYLE.items():
        at = state == code
        if at.any():
            kw = {"mfc": "none"} if code in (0, 1, 4) else {}
            color = {1: _color(1), 3: "0.6"}.get(code, "0.2")
            ax.plot(phi[at], sigma[at], marker, color=color, ms=5, label=label, **kw)
    if "local_slope" in mf:
        slope, err = mf["local_slope"].values, mf["local_slope_err"].values
        for p, s, v, e in zip(phi, sigma, slope, err, strict=True):
            if math.isfinite(v):
                ax.annotate(
                    f"{v:.2f}\n$\\pm${e:.2f}", (p, s), xytext=(0, -5), textcoords="offset points",
                    fontsize=4, ha="center", va="top", linespacing=0.9,
                )  # fmt: skip
        ax.plot([], [], " ", label="below: $d\\ln\\eta_r/d\\ln\\sigma$ $\\pm$ error")
    if "envelope_agrees" in mf:
        off = mf["envelope_agrees"].values == 0
        if off.any():
            ax.plot(
                phi[off], sigma[off], "o", ms=9, mfc="none", mec="r", mew=0.8, label="model's slope disagrees"
            )
    if "run_state" in mf:  # truncated runs keep their flow state, and are ringed
        cut = mf["run_state"].values == RUN_STATES.index("truncated")
        if cut.any():
            ax.plot(
                phi[cut], sigma[cut], "o", ms=11, mfc="none", mec="0.5", mew=0.8, label="truncated (budget)"
            )
    ax.set_yscale("log")
    ax.set_xlim(lo, hi)
    ax.set_ylim(sigma.min() / 5, sigma.max() * 5)
    ax.set_xlabel("$\\phi$")
    ax.set_ylabel("$\\sigma_{xy} / \\sigma_0$ (our axis)")
    source = mf.attrs.get("diagram_source", "fit")
    status = mf.attrs.get("fit_status", "ok")
    if source != "fit" or status != "ok":
        note = f"lines from: {source}" + (f"; fit_status {status}" if status != "ok" else "")
        ax.text(0.02, 0.02, note, transform=ax.transAxes, fontsize=6)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0)
    return ax


def _flowing_pdfs(pdf, phi):
    """(position among phi's states, the state's row) of each run at `phi` with a PDF to draw,
    and the stresses of its jammed runs (no steady state: left out)."""
    drawn, left_out = [], []
    for j, k in enumerate(np.flatnonzero(np.isclose(pdf["phi"].values, phi))):
        r = pdf.isel(state=k)
        if int(r.status) & STATUS_JAMMED:
            left_out.append(f"{float(r.sigma):g}")
            continue
        p = r["pdf"].values
        if (np.isfinite(p) & (p > 0)).any():
            drawn.append((j, r))
    return drawn, left_out


def _pdf_limits(pdf, phis):
    """The x range of the occupied bins of the runs drawn at `phis`, a bin beyond each side (None
    when nothing is drawn), and the density floor, a third of the smallest density drawn."""
    u = pdf["bin"].values
    occupied, smallest = [], []
    for phi in phis:
        for _, r in _flowing_pdfs(pdf, phi)[0]:
            p = r["pdf"].values
            ok = np.isfinite(p) & (p > 0)
            occupied.extend([u[ok].min(), u[ok].max()])
            smallest.append(p[ok].min())
    floor = min(smallest) / 3 if smallest else 1e-4
    if not occupied:
        return None, floor
    width = np.diff(pdf["bin_edges"].values).max() if "bin_edges" in pdf else np.diff(u).max()
    return (min(occupied) - width, max(occupied) + width), floor


def _pdf_axes(ax, xlim, floor):
    ax.set_ylim(floor, 1.5)
    if xlim is not None:
        ax.set_xlim(*xlim)


def plot_shear_rate_pdf(pdf, phi, ax=None):
    """Fig. 3's panel at `phi` from a shear_rate_pdf dataset (docs/contracts.md "shear_rate_pdf.nc"):
    the PDF (state, bin) of u = (gammadot - <gammadot>)/std (dimensionless) of each flowing stress
    on a log density scale over the data's own range (the outermost occupied bins and the smallest
    density the counts give), with counting errors (state, bin) and the unit Gaussian (bin,)
    dashed; skewness and excess kurtosis in the legend. Jammed runs have no steady state: left out,
    and named in the panel. Returns the Axes."""
    ax = axes(ax, 5.6, 2.2)
    u, gauss = pdf["bin"].values, pdf["gaussian_pdf"].values
    drawn, left_out = _flowing_pdfs(pdf, phi)
    for j, r in drawn:
        p, e = r["pdf"].values, r["pdf_err"].values
        ok = np.isfinite(p) & (p > 0)
        skew = f"{float(r.skewness):.2f}$\\pm${float(r.skewness_err):.2f}"
        kurt = f"{float(r.excess_kurtosis):.2f}$\\pm${float(r.excess_kurtosis_err):.2f}"
        label = f"$\\sigma$ = {float(r.sigma):g}: S = {skew}, K = {kurt}"
        if "fraction_outside" in r and float(r.fraction_outside) > 0:
            label += f", {100 * float(r.fraction_outside):.1g} % beyond"
        if int(r.status) & STATUS_TRUNCATED:
            label += " (truncated)"
        yerr = np.minimum(e[ok], 0.999 * p[ok])  # keep the lower bar on a log axis
        fmt = MARKERS[j % len(MARKERS)] + "-"
        ax.errorbar(u[ok], p[ok], yerr=yerr, fmt=fmt, color=_color(j), ms=2.5, lw=0.8, label=label)
    ax.plot(u, gauss, "k--", lw=1, label="unit Gaussian")
    if left_out:
        text = f"jammed, left out: $\\sigma$ = {', '.join(left_out)}"
        ax.text(0.02, 0.96, text, transform=ax.transAxes, fontsize=5, va="top")
    ax.set_yscale("log")
    ax.set_ylabel("PDF")
    ax.set_title(f"$\\phi$ = {phi:g}")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0, fontsize=5)
    _pdf_axes(ax, *_pdf_limits(pdf, [phi]))
    ax.set_xlabel("$(\\dot\\gamma - \\langle\\dot\\gamma\\rangle) / \\sigma_{\\dot\\gamma}$")
    return ax


def figure_shear_rate_pdf(pdf, phis, notes=()):
    """Fig. 3 from a shear_rate_pdf dataset (docs/contracts.md "shear_rate_pdf.nc"): plot_shear_rate_pdf
    at each phi of `phis` (one row each, a shared u axis, one density range for all), and the
    `notes` (how each requested phi was resolved) below. Returns the Figure."""
    fig, panels = figure(5.6, 2.2 * len(phis), nrows=len(phis), squeeze=False, sharex=True)
    xlim, floor = _pdf_limits(pdf, phis)
    for ax, phi in zip(panels[:, 0], phis, strict=True):
        plot_shear_rate_pdf(pdf, phi, ax=ax)
        _pdf_axes(ax, xlim, floor)
    for ax in panels[:-1, 0]:  # the shared u axis is labelled once, at the bottom
        ax.set_xlabel("")
    if notes:
        fig.text(0.01, 0.002, "; ".join(notes), fontsize=5)
    return fig
