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
    unresolved,
)
from forcespace.rheology.flowcurve import (
    STATUS_FEW_SAMPLES,
    STATUS_JAMMED,
    STATUS_NONFINITE,
    STATUS_TRUNCATED,
)

# --------------------------------------------------------------------------- (a)


def claim_a(inp: Inputs, cfg: Settings) -> list[Row]:
    mf = "meanfield.nc"
    rows = [
        Row(
            "a",
            "a1",
            "thickening steepens with phi",
            f"slope d beta / d phi of the weighted line through beta(phi) ({mf} beta, beta_err)",
            "1/phi",
            ">",
            0.0,
        ),
        Row(
            "a",
            "a2",
            "beta >= 1 only above phi_C",
            f"phi(beta = 1) - phi_C: the beta line's crossing of 1 minus the envelope minimum ({mf} "
            "phi_dst_onset, phi_C; errors added in quadrature)",
            "1",
            "|x| <",
            cfg.phi_tolerance,
        ),
        Row(
            "a",
            "a3",
            f"phi_C = {cfg.paper_phi_c:g}",
            f"phi_C - {cfg.paper_phi_c:g} ({mf} phi_C)",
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
    fit_status = str(ds.attrs["fit_status"])
    phi_c, phi_c_err = float(ds["phi_C"]), float(ds["phi_C_err"])
    interior = int(ds.attrs.get("phi_C_interior", 1))
    c_note = "" if interior else "the fitted DST envelope has no interior minimum: phi_C = phi_J^mu"
    fit_reason = str(ds.attrs.get("fit_status_reason", ""))
    if fit_status in UNUSABLE or not math.isfinite(phi_c):
        for r in rows[1:]:
            unresolved(r, FIT_NOT_OK, f"mean-field fit {fit_status}: {fit_reason}")
        return rows
    if fit_status != fitstatus.OK:
        c_note = f"mean-field fit {fit_status}: {fit_reason}. {c_note}"
    onset, onset_err = float(ds["phi_dst_onset"]), float(ds["phi_dst_onset_err"])
    if not math.isfinite(onset):
        unresolved(
            rows[1],
            INPUT_MISSING if ok.sum() < 2 else ERROR_TOO_LARGE,
            f"beta(phi) does not cross 1 on a rising line ({listing})",
        )
    else:
        tested(
            rows[1],
            onset - phi_c,
            math.hypot(onset_err, phi_c_err),
            cfg.n_sigmas,
            f"phi(beta=1) = {onset:.4g} ± {onset_err:.2g}, phi_C = {phi_c:.4g} ± {phi_c_err:.2g}. {c_note}",
        )
    tested(
        rows[2],
        phi_c - cfg.paper_phi_c,
        phi_c_err,
        cfg.n_sigmas,
        f"phi_C = {phi_c:.4g} ± {phi_c_err:.2g}. {c_note}",
    )
    return rows


# --------------------------------------------------------------------------- (b)


def claim_b(inp: Inputs, cfg: Settings) -> list[Row]:
    src = "shear_rate_pdf.nc skewness, excess_kurtosis and block-bootstrap errors"
    window = f"sigma >= {cfg.dst_sigma_min:g}"
    rows = [
        Row(
            "b",
            "b1",
            f"strain-rate PDF near Gaussian at phi = {cfg.phi_pdf_cst:g}",
            f"mean over {window} of d = sqrt(S^2 + K^2/4) at phi = {cfg.phi_pdf_cst:g} ({src})",
            "1",
            "<",
            cfg.gaussian_max,
        ),
        Row(
            "b",
            "b2",
            f"strain-rate PDF markedly non-Gaussian at phi = {cfg.phi_dst:g} in the DST range",
            f"mean over {window} of d = sqrt(S^2 + K^2/4) at phi = {cfg.phi_dst:g} ({src})",
            "1",
            ">",
            cfg.non_gaussian_min,
        ),
    ]
    ds = inp.pdf
    if ds is None:
        return [unresolved(r, INPUT_MISSING, "shear_rate_pdf.nc was not given") for r in rows]
    grid = [state_key(p, s) for p, s in zip(ds["phi"].values, ds["sigma"].values, strict=True)]
    index = {key: k for k, key in enumerate(grid)}
    flags = (
        (STATUS_JAMMED, "jammed"),
        (STATUS_FEW_SAMPLES, "too few samples"),
        (STATUS_NONFINITE, "non-finite"),
    )
    for row, phi in zip(rows, (cfg.phi_pdf_cst, cfg.phi_dst), strict=True):
        files = {key: (k, "") for key, k in index.items()}
        got, missing = per_state(files, grid, phi, cfg.dst_sigma_min, "PDF", row)
        if missing:
            continue
        used, excluded = [], []
        for sigma, k in got[0]:
            status = int(ds["status"].values[k])
            bad = [name for bit, name in flags if status & bit]
            vals = [
                float(ds[v].values[k])
                for v in ("skewness", "skewness_err", "excess_kurtosis", "excess_kurtosis_err")
            ]
            if bad or not all(math.isfinite(v) for v in vals):
                excluded.append(f"sigma={sigma:g} ({', '.join(bad) or 'no moments'})")
            else:
                d, e = st.non_gaussianity(*vals)
                used.append(
                    (sigma, float(d), float(e), vals, " (truncated)" if status & STATUS_TRUNCATED else "")
                )
        if not used:
            unresolved(row, INPUT_MISSING, f"no usable PDF at {label(phi)}, {window}: {'; '.join(excluded)}")
            continue
        value, error = st.mean_with_error([u[1] for u in used], [u[2] for u in used])
        listing = "; ".join(
            f"sigma={s:g}{cut}: S {v[0]:.3g} ± {v[1]:.2g}, K {v[2]:.3g} ± {v[3]:.2g}, d {d:.3g} ± {e:.2g}"
            for s, d, e, v, cut in used
        )
        if excluded:
            listing += "; excluded " + ", ".join(excluded)
        tested(row, value, error, cfg.n_sigmas, listing)
    return rows
