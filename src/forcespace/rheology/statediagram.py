"""meanfield.nc: the mean-field fit of a flow curve, thickening exponents, DST verdicts and the
flow-state diagram lines (paper Figs. 1 and 2), each number with its standard error.

Points flagged in flowcurve.nc (jammed, too few samples, non-finite) are left out of the fit and
listed with the reason (`used_in_fit`, `exclusion_reason`). When the full five-parameter fit is not
possible the file still gets written with NaN parameters and the reason in `fit_status`/`fit_note`
(`on_failure="note"`), or the stage fails with that reason (`on_failure="error"`).

Beside the full fit, the "paper" fit holds sigma*, alpha^0 and alpha^mu at the paper's constants and
fits only the two jamming fractions (the paper does not give them). The state diagram comes from the
full fit, or from the paper fit when the full fit failed (`diagram_source`).

`build_meanfield_dataset` in the paper's order: the two fits (`meanfield_fit`,
`paper_constant_fit`), beta and the DST verdict per phi (`thickening_by_phi`), the model curves of
Fig. 1 (`model_curves`), the flow-state diagram of Fig. 2 with phi_C (`flow_state_diagram`), and the
file (`forcespace.rheology.dataset.meanfield_file`).
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from forcespace import fitstatus
from forcespace.rheology import meanfield as mf
from forcespace.rheology.dataset import meanfield_file
from forcespace.rheology.flowcurve import (
    STATUS_FEW_SAMPLES,
    STATUS_JAMMED,
    STATUS_NONFINITE,
    STATUS_TRUNCATED,
    run_state_variable,
)
from forcespace.schema import default

FLOW_STATE_MEANINGS = "CST DST jammed excluded undetermined"


def exclusions(fc: xr.Dataset) -> list[str]:
    """Reason each state point is left out of the fit ('' when it is used).

    `fc` is a read flowcurve.nc (docs/contracts.md "flowcurve.nc"); returns one string per state (state,).
    """
    reasons = []
    for k in range(fc.sizes["state"]):
        status = int(fc["status"].values[k])
        eta, err = float(fc["viscosity"].values[k]), float(fc["viscosity_err"].values[k])
        why = []
        if status & STATUS_JAMMED or int(fc["jammed"].values[k]):
            why.append("jammed")
        if status & STATUS_FEW_SAMPLES:
            cut = f" (truncated: {fc['stop_reason'].values[k]})" if status & STATUS_TRUNCATED else ""
            why.append("too few samples" + cut)
        if status & STATUS_NONFINITE:
            why.append("non-finite samples")
        if not (math.isfinite(eta) and eta > 0):
            why.append(f"viscosity = {eta}")
        elif not (math.isfinite(err) and err > 0):
            why.append(f"viscosity_err = {err}")
        reasons.append("; ".join(dict.fromkeys(why)))
    return reasons


def _try_fit(phi, sigma, eta, err, fixed, error_scaling):
    """(fit or None, status, reason) by `forcespace.fitstatus`'s rule on the free parameters."""
    try:
        fit = mf.fit_meanfield(phi, sigma, eta, err, fixed=fixed, error_scaling=error_scaling)
    except mf.MeanFieldError as e:
        return None, fitstatus.FAILED, str(e)
    names = [n for n, free in zip(mf.PARAMETERS, fit.free, strict=True) if free]
    k = np.flatnonzero(fit.free)
    return (fit, *fitstatus.fit_status(names, fit.parameters[k], fit.err[k], fit.at_bound))


def beta_status(beta: float, beta_err: float, n_points: int, reason: str = "") -> tuple[str, str]:
    """Status of the thickening exponent of one phi (`forcespace.fitstatus`'s rule): failed when the
    level does not cover the window (`reason`) or the window holds two points (no chi2, so no
    error that covers the scatter).

    Scalars of one entry of meanfield.nc's beta (phi_level,): beta and beta_err dimensionless, n_points a
    count; returns (status, reason) strings.
    """
    if reason:
        return fitstatus.FAILED, reason
    if n_points < 3:
        return fitstatus.FAILED, f"{n_points} points in the window: no chi2, so no error covering the scatter"
    return fitstatus.fit_status(["beta"], [beta], [beta_err])


def build_meanfield_dataset(
    fc: xr.Dataset,
    paper: dict | None = None,
    sigma_min: float = 0.5,
    sigma_max: float = 10.0,
    dst_sigmas: float = default("rheology.dst_sigmas"),
    error_scaling: str = default("rheology.fit_error_scaling"),
    on_failure: str = default("rheology.fit_on_failure"),
    history: str = "forcespace meanfield",
    n_curve: int = 200,
) -> xr.Dataset:
    """Fit, verdicts and diagram lines for the flow curve `fc` (a read flowcurve dataset).

    Returns meanfield.nc's dataset (docs/contracts.md "meanfield.nc"); sigma_min and sigma_max in sigma0.
    """
    if on_failure not in ("note", "error"):
        raise mf.MeanFieldError(f"on_failure must be 'note' or 'error', got {on_failure!r}")
    paper = dict(mf.PAPER if paper is None else paper)
    phi, sigma = fc["phi"].values.astype(float), fc["sigma"].values.astype(float)
    eta, eta_err = fc["viscosity"].values.astype(float), fc["viscosity_err"].values.astype(float)
    reasons = exclusions(fc)
    used = np.array([r == "" for r in reasons])
    fit, status, reason = meanfield_fit(phi, sigma, eta, eta_err, used, error_scaling, on_failure)
    paper_fit, paper_status, paper_reason = paper_constant_fit(
        phi, sigma, eta, eta_err, used, paper, error_scaling
    )
    best = fit or paper_fit
    ds = parameter_variables(fit, paper_fit, paper)
    ds.update(state_point_variables(fc, phi, sigma, used, reasons, best))
    jammed = (fc["status"].values & STATUS_JAMMED).astype(bool) | fc["jammed"].values.astype(bool)
    thickening, flow_state = thickening_by_phi(
        phi, sigma, eta, eta_err, used, jammed, sigma_min, sigma_max, dst_sigmas
    )
    ds.update(thickening_variables(thickening, flow_state))
    ds.update(local_slope_variables(phi, sigma, eta, eta_err, used, best, dst_sigmas))
    ds.update(
        model_onset_variables(
            fit if status not in (fitstatus.FAILED, fitstatus.AT_BOUND) else None, thickening
        )
    )
    levels = thickening["levels"]
    curves, s_curve = model_curves(levels, sigma, fit, paper_fit, n_curve)
    ds.update(curves)
    diagram, interior = flow_state_diagram(best, n_curve)
    ds.update(diagram)
    ds.update(flow_curve_variables(phi, sigma, eta, eta_err))
    parameters = {
        "paper": paper,
        "thickening_sigma_min": sigma_min,
        "thickening_sigma_max": sigma_max,
        "dst_sigmas": dst_sigmas,
        "error_scaling": error_scaling,
        "on_failure": on_failure,
    }
    attrs = fit_attributes(fit, status, reason, paper_fit, paper_status, paper_reason, used, interior)
    attrs["excluded_points"] = excluded_points(phi, sigma, reasons)
    return meanfield_file(ds, levels, s_curve, parameters, history, attrs)


# --------------------------------------------------------------------------- the two fits


def meanfield_fit(phi, sigma, eta, eta_err, used, error_scaling, on_failure):
    """The full five-parameter fit of the points `used` (paper Eqs. 6-8): (fit or None, status,
    reason); with on_failure="error" a failed fit raises MeanFieldError with the reason.

    phi (state,) dimensionless, sigma (state,) in sigma0, eta and eta_err (state,) dimensionless, used
    (state,) bool; the fit's parameters (5,) as mf.PARAMETERS.
    """
    fit, status, reason = _try_fit(phi[used], sigma[used], eta[used], eta_err[used], None, error_scaling)
    if fit is None and not used.any():
        reason = f"all {len(phi)} state points are excluded (jammed, too few samples or non-finite)"
    if fit is None and on_failure == "error":
        raise mf.MeanFieldError(f"mean-field fit impossible: {reason}")
    return fit, status, reason


def paper_constant_fit(phi, sigma, eta, eta_err, used, paper, error_scaling):
    """sigma*, alpha^0 and alpha^mu held at the paper's constants (`paper`), the two jamming
    fractions fitted to the points `used`: (fit or None, status, reason).

    phi (state,) dimensionless, sigma (state,) in sigma0, eta and eta_err (state,) dimensionless, used
    (state,) bool; `paper` holds sigma* in sigma0 and the alphas, dimensionless.
    """
    return _try_fit(phi[used], sigma[used], eta[used], eta_err[used], paper, error_scaling)


def parameter_variables(fit, paper_fit, paper) -> dict:
    """The parameters of both fits with their errors (NaN for a failed fit; the paper fit's
    parameters fall back on the paper's constants).

    Variables of meanfield.nc (docs/contracts.md "meanfield.nc"): (parameter,) and the covariance
    (parameter, parameter_b), in parameter_units.
    """
    dims_p = ("parameter",)
    nan5 = np.full(5, np.nan)
    return {
        "fit_parameters": (dims_p, fit.parameters if fit else nan5, {"units": "mixed (see parameter_units)"}),
        "fit_parameters_err": (dims_p, fit.err if fit else nan5, {"units": "mixed (see parameter_units)"}),
        "fit_covariance": (
            ("parameter", "parameter_b"),
            fit.covariance if fit else np.full((5, 5), np.nan),
            {"units": "mixed (products of parameter_units)"},
        ),
        "paper_parameters": (
            dims_p,
            paper_fit.parameters if paper_fit else np.array([paper.get(n, np.nan) for n in mf.PARAMETERS]),
            {"units": "mixed", "long_name": "paper's constants with phi_J fitted to the data"},
        ),
        "paper_parameters_err": (
            dims_p,
            paper_fit.err if paper_fit else nan5,
            {"units": "mixed", "long_name": "0 for the paper's fixed constants"},
        ),
        "parameter_units": (
            dims_p,
            np.array([mf.PARAMETER_UNITS[n] for n in mf.PARAMETERS], dtype=object),
            {"units": "1"},
        ),
    }


def state_point_variables(fc, phi, sigma, used, reasons, best) -> dict:
    """Per state point: its use in the fit (or why not), its run state and the model value of the
    best fit (the full one, else the paper fit).

    phi (state,) dimensionless, sigma (state,) in sigma0, used (state,) bool, reasons (state,) strings;
    variables of meanfield.nc (docs/contracts.md "meanfield.nc") on (state,).
    """
    model = np.full(len(phi), np.nan)
    model_err = np.full(len(phi), np.nan)
    if best is not None:
        model, model_err = mf.propagate(lambda q: mf.viscosity(phi, sigma, q), best)
        model = np.where(np.isfinite(model), model, np.nan)
    return {
        "used_in_fit": (("state",), used.astype(np.int8), {"units": "1"}),
        "exclusion_reason": (("state",), np.array(reasons, dtype=object), {"units": "1"}),
        "run_state": run_state_variable(fc["status"].values),
        "viscosity_model": (("state",), model, {"units": "eta0", "long_name": "fitted model at the point"}),
        "viscosity_model_err": (
            ("state",),
            np.where(np.isfinite(model), model_err, np.nan),
            {"units": "eta0"},
        ),
    }


# --------------------------------------------------------------------------- beta per phi, DST verdicts


def thickening_by_phi(phi, sigma, eta, eta_err, used, jammed, sigma_min, sigma_max, dst_sigmas):
    """Thickening exponent beta (`mf.thickening_exponent`: one declared window for every level) and
    DST verdict of each phi level, and the flow state of each point by its own local slope
    (`flow_states`). Returns (per-level arrays, flow_state).

    phi (state,) dimensionless, sigma (state,) in sigma0, eta and eta_err (state,) dimensionless, used and
    jammed (state,) bool; the per-level arrays are (phi_level,) (beta dimensionless), flow_state (state,)
    int8.
    """
    levels = np.unique(phi)
    nan = np.full(len(levels), np.nan)
    beta, beta_err, beta_err_formal, beta_chi2, beta_scale = (nan.copy() for _ in range(5))
    n_thick = np.zeros(len(levels), np.int64)
    verdict = np.full(len(levels), -1, np.int8)
    b_status, b_reason, windows = [], [], []
    for k, level in enumerate(levels):
        at = np.flatnonzero(phi == level)
        res = mf.thickening_exponent(sigma[at], eta[at], eta_err[at], used[at], sigma_min, sigma_max)
        beta[k], beta_err[k], beta_err_formal[k] = res["beta"], res["beta_err"], res["beta_err_formal"]
        beta_chi2[k], beta_scale[k], n_thick[k] = res["chi2_reduced"], res["error_scale"], res["n"]
        window = at[res["indices"]]
        flowing_at = at[used[at]]
        top = sigma[flowing_at].max() if len(flowing_at) else -np.inf
        jams_above = bool(np.any(jammed[at] & (sigma[at] > top))) and len(flowing_at) > 0
        verdict[k] = mf.dst_verdict(beta[k], beta_err[k], dst_sigmas, jams_above)
        st, why = beta_status(beta[k], beta_err[k], n_thick[k], res["reason"])
        b_status.append(st)
        b_reason.append(why)
        usable = st not in (fitstatus.FAILED, fitstatus.AT_BOUND)
        windows.append((level, sigma[window], eta_err[window] / eta[window]) if usable else None)
    per_level = dict(levels=levels, beta=beta, beta_err=beta_err, beta_err_formal=beta_err_formal)
    per_level.update(beta_chi2=beta_chi2, beta_scale=beta_scale, n_thick=n_thick, verdict=verdict)
    per_level.update(b_status=b_status, b_reason=b_reason, windows=windows)
    per_level.update(sigma_min=sigma_min, sigma_max=sigma_max)
    return per_level, flow_states(phi, sigma, eta, eta_err, used, jammed, dst_sigmas)


def point_slopes(phi, sigma, eta, eta_err, used):
    """Local slope d ln eta_r / d ln sigma of every flowing point from its own level's flowing
    neighbours (`mf.local_slopes`), with its error; NaN for the other points.

    phi (state,) dimensionless, sigma (state,) in sigma0, eta and eta_err (state,) dimensionless, used
    (state,) bool; returns slope and error (state,), dimensionless.
    """
    slope, err = np.full(len(phi), np.nan), np.full(len(phi), np.nan)
    for level in np.unique(phi):
        at = np.flatnonzero((phi == level) & used)
        slope[at], err[at] = mf.local_slopes(sigma[at], eta[at], eta_err[at])
    return slope, err


def flow_states(phi, sigma, eta, eta_err, used, jammed, dst_sigmas):
    """Flow state of each point (FLOW_STATE_MEANINGS): DST when its own local slope reaches 1 within
    `dst_sigmas` errors (eta_r ~ sigma or steeper: the shear rate no longer rises with the
    stress), CST when it stays below, undetermined for a flowing point without a flowing
    neighbour, jammed, or excluded.

    phi (state,) dimensionless, sigma (state,) in sigma0, eta and eta_err (state,) dimensionless, used and
    jammed (state,) bool; returns (state,) int8.
    """
    slope, err = point_slopes(phi, sigma, eta, eta_err, used)
    state = np.where(used, 4, 3).astype(np.int8)
    known = used & np.isfinite(slope)
    state[known] = np.where(slope[known] + dst_sigmas * err[known] >= 1, 1, 0)
    state[jammed] = 2
    return state


def local_slope_variables(phi, sigma, eta, eta_err, used, best, dst_sigmas) -> dict:
    """Per state point: the local slope and its error (the flow state's evidence), the best fit's
    own local slope there and whether the two put the point on the same side of 1 (the envelope).

    Inputs (state,) as in `flow_states`; variables of meanfield.nc (docs/contracts.md "meanfield.nc") on
    (state,), dimensionless.
    """
    slope, err = point_slopes(phi, sigma, eta, eta_err, used)
    model = np.full(len(phi), np.nan)
    if best is not None:
        model = mf.model_local_slope(phi, sigma, best.parameters)
    data_dst = slope + dst_sigmas * err >= 1
    agree = np.where(np.isfinite(slope) & np.isfinite(model), (data_dst == (model >= 1)).astype(np.int8), -1)
    return {
        "local_slope": (
            ("state",),
            slope,
            {"units": "1", "long_name": "d ln eta_r / d ln sigma from the point and its flowing neighbours"},
        ),
        "local_slope_err": (("state",), err, {"units": "1"}),
        "local_slope_model": (
            ("state",),
            model,
            {"units": "1", "long_name": "the best fit's d ln eta_r / d ln sigma (>= 1 inside the envelope)"},
        ),
        "envelope_agrees": (
            ("state",),
            agree,
            {
                "units": "1",
                "flag_values": [-1, 0, 1],
                "flag_meanings": "no_slope disagrees agrees",
                "long_name": "flow state by the local slope on the same side of 1 as the model's slope",
            },
        ),
    }


def thickening_variables(th: dict, flow_state) -> dict:
    """The variables of `thickening_by_phi`'s results, with the DST onset phi (beta = 1) over the
    levels whose beta is usable.

    Variables of meanfield.nc (docs/contracts.md "meanfield.nc"): on (phi_level,), flow_state on (state,), the
    onset a scalar; all dimensionless.
    """
    usable = np.array([w is not None for w in th["windows"]])
    onset, onset_err = mf.dst_onset(th["levels"][usable], th["beta"][usable], th["beta_err"][usable])
    window = f"declared window {th['sigma_min']:g} <= sigma/sigma0 <= {th['sigma_max']:g} (our axis)"
    dl = ("phi_level",)
    return {
        "beta": (
            dl,
            th["beta"],
            {"units": "1", "long_name": f"exponent of eta_r ~ sigma^beta over the {window}"},
        ),
        "beta_err": (
            dl,
            th["beta_err"],
            {"units": "1", "long_name": "formal error times sqrt(max(1, chi2_reduced))"},
        ),
        "beta_err_formal": (dl, th["beta_err_formal"], {"units": "1", "long_name": "from the eta_r errors"}),
        "beta_chi2_reduced": (dl, th["beta_chi2"], {"units": "1", "long_name": "NaN for two-point windows"}),
        "beta_error_scale": (dl, th["beta_scale"], {"units": "1", "long_name": "sqrt(max(1, chi2_reduced))"}),
        "thickening_points": (dl, th["n_thick"], {"units": "1"}),
        "beta_status": (
            dl,
            np.array(th["b_status"], dtype=object),
            {"units": "1", "values": " ".join(fitstatus.STATUSES)},
        ),
        "beta_status_reason": (dl, np.array(th["b_reason"], dtype=object), {"units": "1"}),
        "dst_verdict": (
            dl,
            th["verdict"],
            {"units": "1", "flag_values": [-1, 0, 1, 2], "flag_meanings": mf.VERDICT_MEANINGS},
        ),
        "phi_dst_onset": (
            (),
            onset,
            {"units": "1", "long_name": "phi where beta = 1 (line through the usable beta(phi))"},
        ),
        "phi_dst_onset_err": ((), onset_err, {"units": "1"}),
        "flow_state": (
            ("state",),
            flow_state,
            {"units": "1", "flag_values": [0, 1, 2, 3, 4], "flag_meanings": FLOW_STATE_MEANINGS},
        ),
    }


def model_onset_variables(fit, th: dict) -> dict:
    """The full fit read through the same window, points and weights as the data
    (`mf.model_onset`): its beta per level and its phi(beta = 1), NaN without a usable fit.

    Variables of meanfield.nc (docs/contracts.md "meanfield.nc"): beta_model (phi_level,) and the onset,
    dimensionless.
    """
    beta_model = np.full(len(th["levels"]), np.nan)
    onset = onset_err = math.nan
    if fit is not None and any(w is not None for w in th["windows"]):
        beta_model, onset, onset_err = mf.model_onset(fit, th["windows"], th["beta_err"])
    return {
        "beta_model": (
            ("phi_level",),
            beta_model,
            {"units": "1", "long_name": "the full fit's beta over the same window points and weights"},
        ),
        "phi_dst_onset_model": (
            (),
            onset,
            {"units": "1", "long_name": "the full fit's phi(beta = 1), read as the data are"},
        ),
        "phi_dst_onset_model_err": ((), onset_err, {"units": "1"}),
    }


# --------------------------------------------------------------------------- Fig. 1 curves, Fig. 2 diagram


def model_curves(levels, sigma, fit, paper_fit, n_curve):
    """eta_r(sigma) of both fits at each phi level over the measured stresses (x 1/2 to x 2) for
    Fig. 1, NaN beyond the jamming line: (variables, the stresses).

    levels (phi_level,) dimensionless, sigma (state,) in sigma0; the curves are (phi_level, sigma_curve),
    dimensionless (eta0), the stresses (sigma_curve,) in sigma0.
    """
    lo, hi = sigma.min(), sigma.max()
    s_curve = np.geomspace(lo / 2, hi * 2, n_curve)
    out = {}
    for name, res in (("viscosity_curve", fit), ("viscosity_curve_paper", paper_fit)):
        val = err = np.full((len(levels), n_curve), np.nan)
        if res is not None:
            val, err = mf.propagate(lambda q: mf.viscosity(levels[:, None], s_curve[None, :], q), res)
            val, err = np.where(np.isfinite(val), val, np.nan), np.where(np.isfinite(val), err, np.nan)
        out[name] = (("phi_level", "sigma_curve"), val, {"units": "eta0"})
        out[f"{name}_err"] = (("phi_level", "sigma_curve"), err, {"units": "eta0"})
    return out, s_curve


def flow_state_diagram(best, n_curve):
    """The flow-state diagram of Fig. 2 from the best fit: the DST envelope, the shear-jamming line
    and the critical point phi_C (with sigma_C, phi_J^mu, phi_J^0), NaN without a fit.
    Returns (variables, whether phi_C is interior to the searched range).

    Variables of meanfield.nc (docs/contracts.md "meanfield.nc"): the envelope on (envelope_point,) and the
    jamming line on (jamming_point,) (phi dimensionless, stresses in sigma0), phi_C and the jamming fractions
    scalars.
    """
    x = np.geomspace(1e-3, 1e2, n_curve)
    env_phi = env_sig = env_err = np.full(n_curve, np.nan)
    sj_phi = sj_sig = sj_err = np.full(n_curve, np.nan)
    crit = crit_err = np.full(3, np.nan)
    interior = 0
    if best is not None:
        q = best.parameters
        env_phi, env_sig = mf.dst_envelope(x, q)
        # errors at fixed stress (the envelope's x = sigma*/sigma moves with sigma*)
        _, env_err = mf.propagate(lambda r: mf.dst_envelope(r[0] / env_sig, r)[0], best)
        sj_phi = np.linspace(q[4], q[3], n_curve + 2)[1:-1]
        sj_sig = mf.shear_jamming_stress(sj_phi, q)
        _, sj_err = mf.propagate(lambda r: mf.shear_jamming_stress(sj_phi, r), best)
        interior = mf.critical_point(q)[2]
        crit, crit_err = mf.propagate(lambda r: np.array([mf.critical_point(r)[0], r[4], r[3]]), best)
        crit_sigma, crit_sigma_err = mf.propagate(lambda r: np.array(mf.critical_point(r)[1]), best)
    else:
        crit_sigma = crit_sigma_err = np.nan
    return {
        "envelope_phi": (
            ("envelope_point",),
            env_phi,
            {"units": "1", "long_name": "DST envelope d gammadot/d sigma = 0"},
        ),
        "envelope_phi_err": (("envelope_point",), env_err, {"units": "1", "long_name": "at fixed sigma"}),
        "envelope_sigma": (("envelope_point",), env_sig, {"units": "sigma0"}),
        "jamming_phi": (
            ("jamming_point",),
            sj_phi,
            {"units": "1", "long_name": "shear jamming phi_m(sigma) = phi"},
        ),
        "jamming_sigma": (("jamming_point",), sj_sig, {"units": "sigma0"}),
        "jamming_sigma_err": (
            ("jamming_point",),
            sj_err,
            {"units": "sigma0", "long_name": "at fixed phi"},
        ),
        "phi_C": ((), crit[0], {"units": "1", "long_name": "minimum phi of the DST envelope"}),
        "phi_C_err": ((), crit_err[0], {"units": "1"}),
        "sigma_C": ((), float(crit_sigma), {"units": "sigma0", "long_name": "stress at phi_C"}),
        "sigma_C_err": ((), float(crit_sigma_err), {"units": "sigma0"}),
        "phi_J_mu": ((), crit[1], {"units": "1"}),
        "phi_J_mu_err": ((), crit_err[1], {"units": "1"}),
        "phi_J_0": ((), crit[2], {"units": "1"}),
        "phi_J_0_err": ((), crit_err[2], {"units": "1"}),
    }, interior


# --------------------------------------------------------------------------- the file


def flow_curve_variables(phi, sigma, eta, eta_err) -> dict:
    """The flow curve the fit is of (the state points' phi, sigma and eta_r with its error).

    phi (state,) dimensionless, sigma (state,) in sigma0, eta and eta_err (state,) dimensionless (eta0);
    variables of meanfield.nc (docs/contracts.md "meanfield.nc").
    """
    return {
        "phi": (("state",), phi, {"units": "1"}),
        "sigma": (("state",), sigma, {"units": "sigma0"}),
        "viscosity": (("state",), eta, {"units": "eta0"}),
        "viscosity_err": (("state",), eta_err, {"units": "eta0"}),
    }


# --------------------------------------------------------------------------- global attributes


def fit_attributes(fit, status, reason, paper_fit, paper_status, paper_reason, used, interior) -> dict:
    """Status, reason and quality of both fits, and which one the diagram comes from.

    Global attributes of meanfield.nc (docs/contracts.md "meanfield.nc"); used (state,) bool.
    """
    return dict(
        fit_status=status,
        fit_status_reason=reason or "none",
        fit_note="; ".join(fit.notes) if fit else f"no fit: {reason}",
        fit_chi2=fit.chi2 if fit else math.nan,
        fit_dof=fit.dof if fit else 0,
        fit_chi2_reduced=fit.chi2_reduced if fit else math.nan,
        fit_error_scale=fit.error_scale if fit else math.nan,
        fit_points=int(used.sum()),
        paper_fit_status=paper_status,
        paper_fit_status_reason=paper_reason or "none",
        paper_fit_chi2_reduced=paper_fit.chi2_reduced if paper_fit else math.nan,
        diagram_source="fit" if fit else ("paper fit" if paper_fit else "none"),
        phi_C_interior=int(interior),
    )


def excluded_points(phi, sigma, reasons) -> str:
    """'phi=.. sigma=..: reason' of every point left out of the fit, or 'none'.

    phi (state,) dimensionless, sigma (state,) in sigma0, reasons (state,) strings.
    """
    return (
        "; ".join(f"phi={p:g} sigma={s:g}: {r}" for p, s, r in zip(phi, sigma, reasons, strict=True) if r)
        or "none"
    )
