"""Effective force-space potential V*(h) = -ln g*(h) and its fit by the LJ well + Gaussian bump model.

The model (its formula, parameters, units and default bounds) is `forcespace.potential.model.MODEL`;
heights are in h* = h / (F0 sigma_xy/sigma0), V in the units of V* = -ln g* (dimensionless). The
fit is a weighted least-squares fit (weights 1/V_err^2, errors taken as absolute), with parameter
standard errors, covariance and reduced chi^2. `potential.nc`, which holds g, V with errors on `h`,
the raw-vertex g, the fit and the Fourier transform, is `forcespace.potential.dataset`'s.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from forcespace import fitstatus
from forcespace.potential.model import MODEL

#: fit parameters in the order of `fit_parameters[parameter]`
PARAMETERS = MODEL.names
#: the model names of potential.nc's attribute fit_model
MODEL_FULL, MODEL_WELL = MODEL.full, MODEL.well


class FitError(ValueError):
    """The model fit of one state point failed (message names the state point)."""


# --------------------------------------------------------------------------- fit


@dataclass
class FitResult:
    params: np.ndarray  # PARAMETERS order
    errors: np.ndarray
    covariance: np.ndarray
    chi2_reduced: float
    dof: int
    h_min: float
    h_max: float
    n_points: int
    extra: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {name: float(v) for name, v in zip(PARAMETERS, self.params, strict=True)}


def initial_guess(h, V, p0, h_min: float, h_max: float) -> np.ndarray:
    """Fill the None entries of p0 from the data: eps from the depth of the well, s from where it
    is (the LJ minimum is at 2^(1/6) s), A = 0.5, h0 = 2 s (the paper's shoulder), w = 0.3 s.

    h (n,) in h*, V (n,) dimensionless (V*), p0 (5,) in PARAMETERS order (None or a value); returns (5,) in
    MODEL.units (eps and A dimensionless; s, h0 and w in h*).
    """
    h = np.asarray(h, dtype=float)
    V = np.asarray(V, dtype=float)
    sel = (h >= h_min) & (h <= h_max) & np.isfinite(V)
    i = int(np.argmin(np.where(sel, V, np.inf))) if sel.any() else 0
    s = h[i] / 2 ** (1 / 6) if sel.any() else 1.0
    auto = [max(-V[i], 0.1) if sel.any() else 1.0, s, 0.5, 2.0 * s, 0.3 * s]
    return np.array([a if p is None else float(p) for a, p in zip(auto, p0, strict=True)])


def fit_lj_gauss(
    h,
    V,
    V_err,
    p0,
    bounds,
    h_min: float,
    h_max: float,
    state: str = "",
    max_nfev: int = 2000,
    h0_starts=(),
) -> FitResult:
    """Weighted least-squares fit of the model (`MODEL.V`) to V*(h) on h_min <= h <= h_max.

    Points with non-finite V or non-positive V_err are left out. `p0` is the initial guess and
    `bounds` = (lower, upper), both in PARAMETERS order. The covariance is (J^T W J)^-1 at the
    optimum with the errors taken as absolute (so parameter errors follow from V_err alone; the
    reduced chi^2 says whether those errors describe the scatter). A bump amplitude A compatible
    with zero leaves h0 and w undetermined: their errors are then large, which is the answer,
    not a failure; `extra["bump_delta_chi2"]` (chi^2 of the LJ well alone minus chi^2 of the
    full model) measures whether the bump is needed.
    The optimiser starts from p0 and from p0 with h0 replaced by each of `h0_starts` (the bump's
    position makes the problem non-convex); the lowest chi^2 of the converged runs is kept.
    Raises FitError naming `state` when the optimiser converges from none of them.

    h (n,) in h*, V and V_err (n,) dimensionless, h_min and h_max in h*; the result's params and errors are
    (5,) and covariance (5, 5), in MODEL.units (eps and A dimensionless; s, h0 and w in h*).
    """
    # scipy.optimize (0.4 CPU s to import) only where a fit is made, not in the counting jobs
    from scipy import optimize

    h = np.asarray(h, dtype=float)
    V = np.asarray(V, dtype=float)
    V_err = np.asarray(V_err, dtype=float)
    where = f" for state point {state}" if state else ""
    sel = (h >= h_min) & (h <= h_max) & np.isfinite(V) & np.isfinite(V_err) & (V_err > 0)
    n = int(sel.sum())
    if n <= len(PARAMETERS):
        raise FitError(
            f"LJ + Gaussian fit{where}: only {n} usable points of V*(h) in [{h_min}, {h_max}] "
            f"(need more than {len(PARAMETERS)})"
        )
    lower, upper = (np.asarray(b, dtype=float) for b in bounds)
    p0 = np.clip(np.asarray(p0, dtype=float), lower, upper)
    hs, Vs, es = h[sel], V[sel], V_err[sel]

    def residual(p):
        return (MODEL.V(hs, *p) - Vs) / es

    def jac(p):
        return MODEL.jacobian(hs, *p) / es[:, None]

    # the bump's position is the non-convex direction: start it at p0 and at h0_starts, keep the best
    h0 = np.arange(len(PARAMETERS)) == PARAMETERS.index("h0")
    starts = [p0] + [np.clip(np.where(h0, x, p0), lower, upper) for x in h0_starts]
    best, failures = None, []
    for start in starts:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                res = optimize.least_squares(
                    residual,
                    start,
                    jac=jac,
                    bounds=(lower, upper),
                    method="trf",
                    x_scale="jac",
                    max_nfev=max_nfev,
                )
        except (ValueError, FloatingPointError) as err:
            failures.append(f"{err}")
            continue
        if not res.success or not np.all(np.isfinite(res.x)):
            failures.append(
                f"{res.message} (after {res.nfev} evaluations, start "
                f"{dict(zip(PARAMETERS, np.round(start, 4).tolist(), strict=True))})"
            )
            continue
        if best is None or res.cost < best.cost:
            best = res
    if best is None:
        raise FitError(
            f"LJ + Gaussian fit{where} did not converge from any of {len(starts)} starts: "
            + "; ".join(failures)
        )
    res = best
    J = jac(res.x)
    # pseudo-inverse through the SVD, as scipy's curve_fit: undetermined directions get huge errors
    _, sv, vt = np.linalg.svd(J, full_matrices=False)
    keep = sv > np.finfo(float).eps * max(J.shape) * sv[0]
    cov = (vt[keep].T / sv[keep] ** 2) @ vt[keep]
    dof = n - len(PARAMETERS)
    chi2 = float(np.sum(res.fun**2)) / dof
    well = _fit_well(hs, Vs, es, res.x[:2], lower[:2], upper[:2], max_nfev, h_min, h_max)
    delta = float(well.chi2_reduced * well.dof - np.sum(res.fun**2))
    return FitResult(
        params=res.x,
        errors=np.sqrt(np.clip(np.diag(cov), 0, None)),
        covariance=cov,
        chi2_reduced=chi2,
        dof=dof,
        h_min=float(h_min),
        h_max=float(h_max),
        n_points=n,
        extra={
            "active_bounds": [PARAMETERS[i] for i in np.flatnonzero(res.active_mask)],
            "bump_delta_chi2": delta,
            "well_only": well,
        },
    )


def _fit_well(hs, Vs, es, start, lower, upper, max_nfev, h_min, h_max) -> FitResult:
    """The LJ well alone (A = 0; h0 and w undefined, NaN) fitted to the same points."""
    from scipy import optimize

    res = optimize.least_squares(
        lambda p: (MODEL.well_V(hs, p[0], p[1]) - Vs) / es,
        np.clip(start, lower, upper),
        jac=lambda p: MODEL.well_jacobian(hs, p[0], p[1]) / es[:, None],
        bounds=(lower, upper),
        method="trf",
        x_scale="jac",
        max_nfev=max_nfev,
    )
    J = res.jac
    cov = np.zeros((len(PARAMETERS), len(PARAMETERS)))
    cov[:2, :2] = np.linalg.pinv(J.T @ J)
    dof = len(hs) - 2
    return FitResult(
        params=np.array([res.x[0], res.x[1], 0.0, np.nan, np.nan]),
        errors=np.array([math.sqrt(max(cov[0, 0], 0)), math.sqrt(max(cov[1, 1], 0)), 0.0, np.nan, np.nan]),
        covariance=cov,
        chi2_reduced=float(np.sum(res.fun**2)) / dof,
        dof=dof,
        h_min=float(h_min),
        h_max=float(h_max),
        n_points=len(hs),
        extra={"active_bounds": [PARAMETERS[i] for i in np.flatnonzero(res.active_mask)]},
    )


def select_model(full: FitResult, bump_delta_chi2_min: float) -> tuple[FitResult, str, str, str, float]:
    """The resolved model of a converged fit: (fit, model, status, reason, significance).

    The bump is kept only where it is significant: its Delta chi^2 (LJ alone minus LJ + Gaussian),
    divided by the full fit's reduced chi^2 when that exceeds 1 (errors that understate the
    scatter must not make a bump significant), must reach `bump_delta_chi2_min`. Otherwise the
    well-only fit is the result. The status of the chosen model follows `forcespace.fitstatus`.

    The fit's params and errors (5,) in MODEL.units (h* and dimensionless); significance dimensionless.
    """
    significance = full.extra["bump_delta_chi2"] / max(full.chi2_reduced, 1.0)
    if significance >= bump_delta_chi2_min:
        chosen, model, free = full, MODEL_FULL, PARAMETERS
    else:
        chosen, model, free = full.extra["well_only"], MODEL_WELL, MODEL.well_names
    k = [PARAMETERS.index(p) for p in free]
    status, reason = fitstatus.fit_status(
        free, chosen.params[k], chosen.errors[k], chosen.extra.get("active_bounds", [])
    )
    return chosen, model, status, reason, float(significance)


def failed_fit(h_min: float, h_max: float) -> FitResult:
    """The placeholder of a fit that failed: NaN everywhere (potential.nc says why in fit_status).

    params and errors (5,), covariance (5, 5), all NaN; h_min and h_max in h*.
    """
    n = len(PARAMETERS)
    return FitResult(
        params=np.full(n, np.nan),
        errors=np.full(n, np.nan),
        covariance=np.full((n, n), np.nan),
        chi2_reduced=float("nan"),
        dof=0,
        h_min=float(h_min),
        h_max=float(h_max),
        n_points=0,
        extra={"active_bounds": [], "bump_delta_chi2": float("nan")},
    )
