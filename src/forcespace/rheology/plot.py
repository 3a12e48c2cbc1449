"""Figures 1-3 of the paper from flowcurve.nc, meanfield.nc and shear_rate_pdf.nc (nothing recomputed)."""

from __future__ import annotations

import math

import numpy as np

from forcespace.plotstyle import COLORS, figure, save
from forcespace.rheology.flowcurve import RUN_STATES, STATUS_JAMMED, STATUS_OVERLAP, STATUS_TRUNCATED
from forcespace.rheology.meanfield import PARAMETERS, stress_axis_factor

MARKERS = "osD^v<>p"


def _color(k):
    return COLORS[k % len(COLORS)]


def plot_flow_curve(fc, mf, paths, title: str | None = None):
    """Fig. 1: eta_r against sigma/sigma0 per phi (log-log) with errors, the fitted mean-field curves
    (solid), the paper's constants with fitted jamming fractions (dashed), the eta_r ~ sigma line and
    the jammed state points (crosses, at the top edge when their eta_r is not finite). Truncated runs
    (stopped by a budget, flowing) are drawn with a grey ring around their marker; a beta or a fit
    whose status is not ok says so in the legend."""
    fig, ax = figure(5.2, 3.0)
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
        if "beta_status" in mf and str(mf["beta_status"].values[k]) not in ("ok", "failed"):
            label += f" ({mf['beta_status'].values[k]})"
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
    ax.set_xscale("log")
    ax.set_yscale("log")
    if shown.any():
        ax.set_ylim(np.nanmin(np.where(shown, eta, np.nan)) / 3, top * 1.5)
    ax.set_xlim(s_curve[0], s_curve[-1])
    ax.set_xlabel("$\\sigma_{xy} / \\sigma_0$")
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
    return save(fig, paths)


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
    """Top axis: the stress in the paper's units, sigma/(c sigma0) with c = sigma*_fit / 0.78
    (meanfield.stress_axis_factor; docs/physics.md "The paper's stress axis"). None without a fit."""
    k = PARAMETERS.index("sigma_star")
    c, c_err = stress_axis_factor(
        float(mf["fit_parameters"].values[k]), float(mf["fit_parameters_err"].values[k])
    )
    if not (math.isfinite(c) and c > 0):
        return None
    top = ax.secondary_xaxis("top", functions=(lambda s: s / c, lambda s: s * c))
    err = f" $\\pm$ {c_err:.2g}" if math.isfinite(c_err) else ""
    top.set_xlabel(
        f"paper's axis $\\sigma_{{xy}} / (c\\,\\sigma_0)$, $c = \\sigma^*_{{fit}} / 0.78$ = {c:.3g}{err}",
        fontsize=7,
    )
    return top


STATE_STYLE = {0: ("o", "CST"), 1: ("s", "DST"), 2: ("x", "jammed"), 3: ("+", "excluded")}


def plot_flow_state_diagram(mf, paths):
    """Fig. 2: flow-state diagram in (phi, sigma/sigma0): DST envelope (dashed), shear-jamming line
    (solid), both with their standard-error bands (grey), vertical lines at phi_C, phi_J^mu, phi_J^0,
    simulated points marked CST / DST / jammed."""
    fig, ax = figure(5.2, 3.0)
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
            kw = {"mfc": "none"} if code in (0, 1) else {}
            ax.plot(phi[at], sigma[at], marker, color="0.2" if code != 3 else "0.6", ms=5, label=label, **kw)
    if "run_state" in mf:  # truncated runs keep their flow state, and are ringed
        cut = mf["run_state"].values == RUN_STATES.index("truncated")
        if cut.any():
            ax.plot(
                phi[cut], sigma[cut], "o", ms=10, mfc="none", mec="0.5", mew=0.8, label="truncated (budget)"
            )
    ax.set_yscale("log")
    ax.set_xlim(lo, hi)
    ax.set_ylim(sigma.min() / 5, sigma.max() * 5)
    ax.set_xlabel("$\\phi$")
    ax.set_ylabel("$\\sigma_{xy} / \\sigma_0$")
    source = mf.attrs.get("diagram_source", "fit")
    status = mf.attrs.get("fit_status", "ok")
    if source != "fit" or status != "ok":
        note = f"lines from: {source}" + (f"; fit_status {status}" if status != "ok" else "")
        ax.text(0.02, 0.02, note, transform=ax.transAxes, fontsize=6)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0)
    return save(fig, paths)


def plot_shear_rate_pdf(pdf, phis, paths, notes=()):
    """Fig. 3: PDFs of (gammadot - <gammadot>)/std at each phi of `phis`, one curve per stress, log scale,
    with counting errors and the unit Gaussian (dashed); skewness and excess kurtosis in the legend."""
    fig, axes = figure(3.4, 2.4 * len(phis), nrows=len(phis), squeeze=False, sharex=True)
    u, gauss = pdf["bin"].values, pdf["gaussian_pdf"].values
    for ax, level in zip(axes[:, 0], phis, strict=True):
        at = np.flatnonzero(np.isclose(pdf["phi"].values, level))
        for j, k in enumerate(at):
            r = pdf.isel(state=k)
            p, e = r["pdf"].values, r["pdf_err"].values
            ok = np.isfinite(p) & (p > 0)
            if not ok.any():
                continue
            skew = f"{float(r.skewness):.2f}$\\pm${float(r.skewness_err):.2f}"
            kurt = f"{float(r.excess_kurtosis):.2f}$\\pm${float(r.excess_kurtosis_err):.2f}"
            label = f"$\\sigma$ = {float(r.sigma):g}: S = {skew}, K = {kurt}"
            if int(r.status) & STATUS_JAMMED:
                label += " (jammed)"
            elif int(r.status) & STATUS_TRUNCATED:
                label += " (truncated)"
            yerr = np.minimum(e[ok], 0.999 * p[ok])  # keep the lower bar on a log axis
            fmt = MARKERS[j % len(MARKERS)] + "-"
            ax.errorbar(u[ok], p[ok], yerr=yerr, fmt=fmt, color=_color(j), ms=2.5, lw=0.8, label=label)
        ax.plot(u, gauss, "k--", lw=1, label="unit Gaussian")
        ax.set_yscale("log")
        ax.set_ylim(1e-4, 1.5)
        ax.set_ylabel("PDF")
        ax.set_title(f"$\\phi$ = {level:g}")
        ax.legend(loc="lower center", fontsize=5)
    axes[-1, 0].set_xlabel("$(\\dot\\gamma - \\langle\\dot\\gamma\\rangle) / \\sigma_{\\dot\\gamma}$")
    if notes:
        fig.text(0.01, 0.002, "; ".join(notes), fontsize=5)
    return save(fig, paths)
