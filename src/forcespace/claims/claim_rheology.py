"""Claims (a) and (b): the flow curves' thickening exponents and phi_C, the strain-rate PDFs
(rheology/meanfield.nc, rheology/shear_rate_pdf.nc; docs/claims.md)."""

from __future__ import annotations

import math

import numpy as np

from forcespace import fitstatus
from forcespace.claims import statistics as st
from forcespace.claims.inputs import Inputs, state_key
from forcespace.claims.settings import UNUSABLE, Settings
from forcespace.claims.states import label, per_state
from forcespace.claims.verdict import (
    ERROR_TOO_LARGE,
    FIT_NOT_OK,
    INPUT_MISSING,
    Row,
    tested,
    tested_all,
    unresolved,
)
from forcespace.rheology.flowcurve import (
    STATUS_FEW_SAMPLES,
    STATUS_JAMMED,
    STATUS_NONFINITE,
)

# --------------------------------------------------------------------------- (a)


def claim_a(inp: Inputs, cfg: Settings) -> list[Row]:
    """Claim (a)'s rows (docs/contracts.md "claims.nc"): a1 the slope d beta / d phi (in units of 1/phi),
    a2 and a3 differences of packing fractions (dimensionless), from meanfield.nc (docs/contracts.md
    "meanfield.nc")."""
    mf = "meanfield.nc"
    rows = [
        Row(
            "a",
            "a1",
            "thickening steepens with phi",
            f"slope d beta / d phi of the weighted line through beta(phi) ({mf} beta, beta_err)",
            "1/phi",
            ">",
            cfg.beta_slope_min,
        ),
        Row(
            "a",
            "a2",
            "the mean-field fit, read the paper's way, sets in where the data do (beta = 1)",
            f"phi(beta = 1) of the data minus phi(beta = 1) of the full mean-field fit's eta_r at the same "
            f"window points, weights and beta errors ({mf} phi_dst_onset, phi_dst_onset_model; errors "
            "in quadrature)",
            "1",
            "|x| <",
            cfg.phi_tolerance,
        ),
        Row(
            "a",
            "a3",
            f"DST onset between flowing states at phi = {cfg.paper_phi_c:g}, where beta = 1",
            f"phi(beta = 1) - {cfg.paper_phi_c:g}: the beta line's crossing of 1 ({mf} phi_dst_onset)",
            "1",
            "|x| <",
            cfg.phi_tolerance,
        ),
    ]
    ds = inp.meanfield
    if ds is None:
        return [unresolved(r, INPUT_MISSING, "meanfield.nc was not given") for r in rows]
    levels = ds["phi_level"].values.astype(float)
    beta, err = ds["beta"].values.astype(float), ds["beta_err"].values.astype(float)
    ok = np.isfinite(beta) & np.isfinite(err)
    why = {}
    if "beta_status" in ds:  # beta's own fit status per phi (docs/contracts.md "Fit status")
        status = [str(v) for v in ds["beta_status"].values]
        reason = (
            [str(v) for v in ds["beta_status_reason"].values]
            if "beta_status_reason" in ds
            else [""] * len(status)
        )
        good = np.array([v not in UNUSABLE for v in status])
        for k in np.flatnonzero(~good):
            why[k] = f"beta_status {status[k]}: {reason[k]}"
        ok &= good
    listing = "; ".join(
        f"{label(p)}: " + (f"beta {b:.3g} ± {e:.2g}" if ok[k] else f"excluded ({why.get(k, 'no beta')})")
        for k, (p, b, e) in enumerate(zip(levels, beta, err, strict=True))
    )
    if ok.sum() < 2:
        # a beta that exists but whose fit is not usable is "fit not ok"; no flowing points is missing input
        cause = FIT_NOT_OK if any(np.isfinite(beta[k]) for k in why) else INPUT_MISSING
        unresolved(rows[0], cause, f"needs beta at >= 2 packing fractions, has {int(ok.sum())}: {listing}")
    else:
        line = st.weighted_line(levels[ok], beta[ok], err[ok])
        tested(rows[0], line["slope"], line["slope_err"], cfg.n_sigmas, listing)
    onset, onset_err = float(ds["phi_dst_onset"]), float(ds["phi_dst_onset_err"])
    onset_text = f"phi(beta=1) = {onset:.4g} ± {onset_err:.2g}"
    if not math.isfinite(onset):
        for r in rows[1:]:
            unresolved(
                r,
                INPUT_MISSING if ok.sum() < 2 else ERROR_TOO_LARGE,
                f"beta(phi) does not cross 1 on a rising line ({listing})",
            )
        return rows
    # a3 rests on the beta line alone: the paper identifies the onset by beta = 1
    tested(rows[2], onset - cfg.paper_phi_c, onset_err, cfg.n_sigmas, f"{onset_text}. {listing}")
    fit_status = str(ds.attrs["fit_status"])
    fit_reason = str(ds.attrs.get("fit_status_reason", ""))
    if fit_status in UNUSABLE:
        unresolved(rows[1], FIT_NOT_OK, f"mean-field fit {fit_status}: {fit_reason}")
        return rows
    if "phi_dst_onset_model" not in ds:
        unresolved(rows[1], INPUT_MISSING, f"{mf} has no phi_dst_onset_model (written before statistics v3)")
        return rows
    model, model_err = float(ds["phi_dst_onset_model"]), float(ds["phi_dst_onset_model_err"])
    # phi_C beside: the envelope's minimum lies below the windowed reading by construction
    phi_c = float(ds["phi_C"]) if "phi_C" in ds else math.nan
    note = f"{onset_text}, the fit's phi(beta=1) = {model:.4g} ± {model_err:.2g} (its phi_C = {phi_c:.4g})"
    if fit_status != fitstatus.OK:
        note = f"mean-field fit {fit_status}: {fit_reason}. {note}"
    if not math.isfinite(model):
        unresolved(rows[1], ERROR_TOO_LARGE, f"the fit's beta(phi) does not cross 1 on a rising line. {note}")
        return rows
    tested(rows[1], onset - model, math.hypot(onset_err, model_err), cfg.n_sigmas, note)
    return rows


# --------------------------------------------------------------------------- (b)


def _pdf_state(ds, k):
    """(d, d_err, relative width, its error, '') of state k of shear_rate_pdf.nc, or NaNs and why."""
    flags = (
        (STATUS_JAMMED, "jammed"),
        (STATUS_FEW_SAMPLES, "too few samples"),
        (STATUS_NONFINITE, "non-finite"),
    )
    status = int(ds["status"].values[k])
    bad = [name for bit, name in flags if status & bit]
    moments = [
        float(ds[v].values[k]) for v in ("skewness", "skewness_err", "excess_kurtosis", "excess_kurtosis_err")
    ]
    if bad or not all(math.isfinite(v) for v in moments):
        return math.nan, math.nan, math.nan, math.nan, ", ".join(bad) or "no moments"
    d, e = st.non_gaussianity(*moments)
    width, width_err = math.nan, math.nan
    if "shear_rate_std" in ds and "shear_rate_mean" in ds:
        m, me = float(ds["shear_rate_mean"].values[k]), float(ds["shear_rate_mean_err"].values[k])
        sd, sde = float(ds["shear_rate_std"].values[k]), float(ds["shear_rate_std_err"].values[k])
        if m > 0:
            width, width_err = sd / m, math.hypot(sde / m, sd * me / m**2)
    return float(d), float(e), width, width_err, ""


def claim_b(inp: Inputs, cfg: Settings) -> list[Row]:
    """Claim (b)'s row (docs/contracts.md "claims.nc"): the paired difference of the non-Gaussianity d =
    sqrt(S^2 + K^2/4) (dimensionless) at every common stress, from shear_rate_pdf.nc (docs/contracts.md
    "shear_rate_pdf.nc")."""
    src = "shear_rate_pdf.nc skewness, excess_kurtosis and block-bootstrap errors"
    row = Row(
        "b",
        "b1",
        f"deviations from the Gaussian much more pronounced at phi = {cfg.phi_dst:g} than at "
        f"{cfg.phi_pdf_cst:g}",
        f"paired d(phi_dst, sigma) - d(phi_pdf_cst, sigma), d = sqrt(S^2 + K^2/4), at every common "
        f"stress >= {cfg.dst_sigma_min:g} ({src}); sigma_gammadot/<gammadot> beside",
        "1",
        ">",
        cfg.pdf_min_difference,
    )
    ds = inp.pdf
    if ds is None:
        return [unresolved(row, INPUT_MISSING, "shear_rate_pdf.nc was not given")]
    grid = [state_key(p, s) for p, s in zip(ds["phi"].values, ds["sigma"].values, strict=True)]
    index = {key: k for k, key in enumerate(grid)}
    sides = {}
    for phi in (cfg.phi_pdf_cst, cfg.phi_dst):
        files = {key: (k, "") for key, k in index.items()}
        got, missing = per_state(files, grid, phi, cfg.dst_sigma_min, "PDF", row)
        if missing:
            return [row]
        sides[phi] = {sigma: _pdf_state(ds, k) for sigma, k in got[0]}
    cst, dst = sides[cfg.phi_pdf_cst], sides[cfg.phi_dst]
    excluded = [
        f"{label(phi, sigma)} excluded ({v[4]})"
        for phi, side in sides.items()
        for sigma, v in side.items()
        if v[4]
    ]
    common = sorted(s for s in set(cst) & set(dst) if not cst[s][4] and not dst[s][4])
    if not common:
        return [
            unresolved(
                row,
                INPUT_MISSING,
                f"no stress >= {cfg.dst_sigma_min:g} with a usable PDF at both phi = {cfg.phi_pdf_cst:g} "
                f"and {cfg.phi_dst:g}: {'; '.join(excluded) or 'no common stress'}",
            )
        ]

    def describe(phi, v):
        return f"phi={phi:g}: d {v[0]:.3g} ± {v[1]:.2g}, sigma_gd/<gd> {v[2]:.3g} ± {v[3]:.2g}"

    listing = "; ".join(
        f"sigma={s:g}: {describe(cfg.phi_dst, dst[s])}, {describe(cfg.phi_pdf_cst, cst[s])}" for s in common
    )
    return [
        tested_all(
            row,
            [f"sigma={s:g}" for s in common],
            [dst[s][0] - cst[s][0] for s in common],
            [math.hypot(dst[s][1], cst[s][1]) for s in common],
            cfg.n_sigmas,
            "; ".join([listing, *excluded]),
        )
    ]
