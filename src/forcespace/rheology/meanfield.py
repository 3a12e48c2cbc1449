"""Wyart-Cates mean-field rheology (paper Eqs. 6-8): model, state-diagram lines and the weighted fit.

eta_r(phi, sigma) = alpha_m(sigma) [phi_m(sigma) - phi]^-2 with f = exp(-sigma*/sigma),
phi_m = phi_J^mu f + phi_J^0 (1 - f) and alpha_m = alpha^mu f + alpha^0 (1 - f). Stresses in sigma0.
Parameter vectors are ordered as PARAMETERS.

DST envelope (d gammadot / d sigma = 0 with gammadot = sigma / eta_r). With x = sigma*/sigma,
sigma df/dsigma = x f, D = phi_J^0 - phi_J^mu and dA = alpha^mu - alpha^0, the logarithmic derivative
1 + 2 sigma phi_m' / (phi_m - phi) - sigma alpha_m' / alpha_m = 0 gives

    phi_env(x) = phi_m(x) - 2 D x f alpha_m / (alpha_m - dA x f),   sigma_env = sigma* / x,

defined where alpha_m > dA x f. Its limits are phi_J^0 (x -> inf) and phi_J^mu (x -> 0); phi_C is its
minimum over x (DST needs phi >= phi_C). Shear jamming: phi_m(sigma) = phi, i.e.
sigma_SJ = -sigma* / ln[(phi_J^0 - phi) / D] for phi_J^mu < phi < phi_J^0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares, minimize_scalar

from forcespace.schema import default

PARAMETERS = ("sigma_star", "alpha_0", "alpha_mu", "phi_J_0", "phi_J_mu")
PARAMETER_UNITS = {"sigma_star": "sigma0", "alpha_0": "1", "alpha_mu": "1", "phi_J_0": "1", "phi_J_mu": "1"}
#: the paper's constants (Sec. II A); it gives no values of the jamming fractions
PAPER = {"sigma_star": 0.78, "alpha_0": 0.102, "alpha_mu": 0.173}


#: radius ratio of the bidisperse discs (docs/physics.md "Particles, box and Lees-Edwards images")
SIZE_RATIO = 1.4


def slab_thickness(size_ratio=SIZE_RATIO):
    """c = 2 <a>: the number-mean diameter of discs of radii 1 and r at equal area fractions
    (N_large / N = 1 / (1 + r^2)), 2.27 at r = 1.4; in units of a.

    The hypothesis of docs/physics.md "The paper's stress axis": the paper counts our monolayer as a
    slab this thick, so its sigma/sigma0 is ours / c. Fixed by the geometry, not by a fit, so the
    fitted sigma* can test it (`stress_axis_factor`).

    size_ratio dimensionless (the radii (N,) are 1 and r, in a); returns c, a float in a.
    """
    return 2 * size_ratio * (1 + size_ratio) / (1 + size_ratio**2)


def stress_axis_factor(sigma_star, sigma_star_err, paper_sigma_star=PAPER["sigma_star"]):
    """sigma*_fit / sigma*_paper with its error: what the slab hypothesis (`slab_thickness`) predicts
    to be c, so the measured test of it (docs/physics.md "The paper's stress axis"). NaN without a fit.

    The model depends on the stress only through sigma*/sigma, so a stress axis rescaled by 1/c
    rescales the fitted sigma* by 1/c and leaves alpha^0, alpha^mu and the jamming fractions
    unchanged.

    Scalars: sigma_star, sigma_star_err and paper_sigma_star in sigma0; returns (factor, error),
    dimensionless.
    """
    if not (math.isfinite(sigma_star) and sigma_star > 0):
        return math.nan, math.nan
    return sigma_star / paper_sigma_star, sigma_star_err / paper_sigma_star


class MeanFieldError(ValueError):
    """The mean-field fit cannot be made (too few points, degenerate, bad input)."""


# --------------------------------------------------------------------------- model


def frictional_fraction(sigma, sigma_star):
    """f = exp(-sigma*/sigma).

    sigma (any shape, e.g. (state,)) and sigma_star in sigma0; returns f of sigma's shape, dimensionless.
    """
    return np.exp(-sigma_star / np.asarray(sigma))


def jamming_fraction(sigma, p):
    """phi_m(sigma) = phi_J^mu f + phi_J^0 (1 - f).

    sigma (any shape, e.g. (state,)) in sigma0, p (5,) ordered as PARAMETERS (sigma* in sigma0, the rest
    dimensionless); returns phi_m of sigma's shape, dimensionless.
    """
    f = frictional_fraction(sigma, p[0])
    return p[4] * f + p[3] * (1 - f)


def prefactor(sigma, p):
    """alpha_m(sigma) = alpha^mu f + alpha^0 (1 - f).

    sigma (any shape, e.g. (state,)) in sigma0, p (5,) as PARAMETERS; returns alpha_m of sigma's shape,
    dimensionless.
    """
    f = frictional_fraction(sigma, p[0])
    return p[2] * f + p[1] * (1 - f)


def viscosity(phi, sigma, p):
    """eta_r = alpha_m (phi_m - phi)^-2 (eta0); +inf where phi >= phi_m (jammed).

    phi dimensionless and sigma in sigma0, broadcast together (e.g. (state,) or (phi_level, sigma_curve)), p
    (5,) as PARAMETERS; returns eta_r of the broadcast shape, dimensionless (units of eta0).
    """
    d = jamming_fraction(sigma, p) - np.asarray(phi)
    with np.errstate(divide="ignore"):
        return np.where(np.real(d) > 0, prefactor(sigma, p) / np.where(np.real(d) > 0, d, 1) ** 2, np.inf)


def shear_rate(phi, sigma, p):
    """gammadot = sigma / eta_r = sigma (phi_m - phi)^2 / alpha_m (gammadot0); 0 where jammed.

    Written without branches on complex parts, so a complex `sigma` gives complex-step derivatives.

    phi dimensionless and sigma in sigma0, broadcast together (e.g. (state,)), p (5,) as PARAMETERS; returns
    gammadot of the broadcast shape in gammadot0.
    """
    d = jamming_fraction(sigma, p) - np.asarray(phi)
    return np.where(np.real(d) > 0, sigma * d**2 / prefactor(sigma, p), 0)


def shear_jamming_stress(phi, p):
    """sigma_SJ(phi) with phi_m(sigma_SJ) = phi; inf for phi <= phi_J^mu, 0 for phi >= phi_J^0.

    phi (any shape, e.g. (jamming_point,)) dimensionless, p (5,) as PARAMETERS; returns sigma_SJ of phi's
    shape in sigma0.
    """
    phi = np.asarray(phi, dtype=float)
    big_d = p[3] - p[4]
    with np.errstate(divide="ignore", invalid="ignore"):
        out = -p[0] / np.log((p[3] - phi) / big_d)
    out = np.where(phi <= p[4], np.inf, out)
    return np.where(phi >= p[3], 0.0, out)


def dst_envelope(x, p):
    """Closed-form DST envelope at x = sigma*/sigma: (phi_env, sigma_env); NaN where undefined.

    x (any shape, e.g. (envelope_point,)) dimensionless, p (5,) as PARAMETERS; returns phi_env (dimensionless)
    and sigma_env (sigma0), each of x's shape.
    """
    x = np.asarray(x, dtype=float)
    f = np.exp(-x)
    big_d, d_alpha = p[3] - p[4], p[2] - p[1]
    alpha = p[1] + d_alpha * f
    denom = alpha - d_alpha * x * f
    with np.errstate(divide="ignore", invalid="ignore"):
        phi = p[3] - big_d * f - 2 * big_d * x * f * alpha / denom
    phi = np.where(denom > 0, phi, np.nan)
    return phi, p[0] / x


def critical_point(p, x_range=(1e-4, 1e3)) -> tuple[float, float, bool]:
    """phi_C = min_x phi_env(x), the stress there, and whether the minimum is interior.

    Without an interior minimum the envelope rises monotonically from phi_J^mu and there is no DST
    between flowing states: phi_C = phi_J^mu is returned with interior = False.

    p (5,) as PARAMETERS; returns phi_C (dimensionless), its stress in sigma0 and a bool.
    """
    u = np.linspace(math.log(x_range[0]), math.log(x_range[1]), 2001)
    phi, _ = dst_envelope(np.exp(u), p)
    if not np.any(np.isfinite(phi)):
        return math.nan, math.nan, False
    k = int(np.nanargmin(phi))
    if k in (0, len(u) - 1) or not (np.isfinite(phi[k - 1]) and np.isfinite(phi[k + 1])):
        return float(p[4]), math.inf, False
    res = minimize_scalar(
        lambda v: float(dst_envelope(math.exp(v), p)[0]),
        bounds=(u[k - 1], u[k + 1]),
        method="bounded",
        options={"xatol": 1e-12},
    )
    x = math.exp(res.x)
    return float(res.fun), float(p[0] / x), True


# --------------------------------------------------------------------------- fit


@dataclass
class MeanFieldFit:
    """Weighted least-squares fit of the mean-field model (parameters ordered as PARAMETERS)."""

    parameters: np.ndarray
    err: np.ndarray
    covariance: np.ndarray
    free: np.ndarray  # bool mask: fitted (True) or held fixed
    chi2: float
    dof: int
    error_scale: float  # factor applied to the covariance's square root (1 or Birge ratio)
    n_points: int
    notes: list[str] = field(default_factory=list)
    at_bound: list[str] = field(default_factory=list)  # free parameters at a bound of the optimiser

    @property
    def chi2_reduced(self) -> float:
        return self.chi2 / self.dof if self.dof > 0 else math.nan


def _log_model(q, phi, sigma, d0=1e-4):
    """ln eta_r, continued smoothly (C1) below phi_m - phi = d0 so the optimiser sees finite values."""
    d = jamming_fraction(sigma, q) - phi
    safe = np.maximum(d, d0)
    d_eff = np.where(d > d0, safe, d0 * np.exp(np.minimum(d, d0) / d0 - 1))
    return np.log(prefactor(sigma, q)) - 2 * np.log(d_eff)


def fit_meanfield(
    phi,
    sigma,
    eta,
    eta_err,
    fixed: dict | None = None,
    error_scaling: str = default("rheology.fit_error_scaling"),
) -> MeanFieldFit:
    """Fit the free parameters to eta_r(phi, sigma) +- eta_err (all points at once).

    Residuals are in ln eta_r with errors eta_err / eta_r. `fixed` holds parameters kept at given values.
    `error_scaling`: "absolute" trusts eta_err as standard errors; "birge" multiplies the parameter errors
    by sqrt(chi2_reduced) when that exceeds 1 (model or error underestimate), never shrinks them.

    phi (n,) dimensionless, sigma (n,) in sigma0, eta and eta_err (n,) dimensionless (eta_r, units of eta0);
    the fit's parameters, err (5,) and covariance (5, 5) are ordered as PARAMETERS (sigma* in sigma0, the rest
    dimensionless).
    """
    phi, sigma, eta, eta_err = (np.asarray(a, dtype=float) for a in (phi, sigma, eta, eta_err))
    n = len(phi)
    if not (len(sigma) == len(eta) == len(eta_err) == n):
        raise MeanFieldError("phi, sigma, eta and eta_err must have the same length")
    fixed = dict(fixed or {})
    unknown = set(fixed) - set(PARAMETERS)
    if unknown:
        raise MeanFieldError(f"unknown fixed parameters {sorted(unknown)}; known: {PARAMETERS}")
    if error_scaling not in ("absolute", "birge"):
        raise MeanFieldError(f"error_scaling must be 'absolute' or 'birge', got {error_scaling!r}")
    for name, arr in (("phi", phi), ("sigma", sigma), ("viscosity", eta), ("viscosity_err", eta_err)):
        bad = np.flatnonzero(~np.isfinite(arr) | (arr <= 0))
        if bad.size:
            k = int(bad[0])
            raise MeanFieldError(
                f"state point phi={phi[k]}, sigma={sigma[k]} has {name} = {arr[k]} (must be finite and > 0)"
            )
    free = np.array([name not in fixed for name in PARAMETERS])
    n_free = int(free.sum())
    if n <= n_free:
        raise MeanFieldError(
            f"{n} flowing state points for {n_free} free parameters: the fit needs at least {n_free + 1}"
        )
    y, s = np.log(eta), eta_err / eta

    def full(q_free):
        q = np.array([fixed.get(name, 0.0) for name in PARAMETERS], dtype=float)
        q[free] = q_free
        return q

    def residual(q_free):
        return (_log_model(full(q_free), phi, sigma) - y) / s

    lower = np.array([1e-8, 1e-8, 1e-8, 1e-3, 1e-3])[free]
    upper = np.array([np.inf, np.inf, np.inf, 1.0, 1.0])[free]
    best = None
    for start in _starts(phi, sigma, eta, eta_err, fixed):
        x0 = np.clip(start[free], lower + 1e-9, np.minimum(upper - 1e-9, 1e9))
        res = least_squares(
            residual, x0, bounds=(lower, upper), x_scale="jac", method="trf", jac="3-point",
            ftol=1e-15, xtol=1e-15, gtol=1e-15, max_nfev=2000,
        )  # fmt: skip
        if best is None or res.cost < best.cost:
            best = res
    q = full(best.x)
    jac = best.jac
    sv = np.linalg.svd(jac, compute_uv=False)
    if sv[-1] <= 1e-10 * sv[0]:
        raise MeanFieldError(
            "the data do not determine all free parameters (singular Jacobian): "
            f"condition number {sv[0] / max(sv[-1], 1e-300):.3g}; add state points at more phi or sigma"
        )
    chi2 = float(2 * best.cost)
    dof = n - n_free
    cov_free = np.linalg.inv(jac.T @ jac)
    scale = 1.0
    if error_scaling == "birge" and chi2 / dof > 1:
        scale = math.sqrt(chi2 / dof)
    cov = np.zeros((5, 5))
    cov[np.ix_(free, free)] = cov_free * scale**2
    notes = []
    at = [str(name) for name, f in zip(np.array(PARAMETERS)[free], best.active_mask, strict=True) if f]
    if at:
        notes.append(f"parameters at a bound of the fit: {at}")
    if np.any(jamming_fraction(sigma, q) - phi <= 1e-4):
        notes.append("some fitted points lie at or beyond the fitted jamming line")
    return MeanFieldFit(q, np.sqrt(np.diag(cov)), cov, free, chi2, dof, scale, n, notes, at)


def _starts(phi, sigma, eta, eta_err, fixed):
    """Starting points: for trial sigma* (and the alpha's at the paper's values unless fixed) the jamming
    fractions follow linearly from phi_m(sigma_i) = phi_i + sqrt(alpha_m / eta_i)."""
    a0, amu = fixed.get("alpha_0", PAPER["alpha_0"]), fixed.get("alpha_mu", PAPER["alpha_mu"])
    trials = (
        [fixed["sigma_star"]] if "sigma_star" in fixed else np.geomspace(sigma.min() / 3, sigma.max() * 3, 9)
    )
    out = []
    w = eta / eta_err
    for s_star in trials:
        f = np.exp(-s_star / sigma)
        target = phi + np.sqrt((amu * f + a0 * (1 - f)) / eta)
        design = np.column_stack([1 - f, f])
        if "phi_J_0" in fixed or "phi_J_mu" in fixed:
            pj0 = fixed.get("phi_J_0", np.max(target))
            pjmu = fixed.get("phi_J_mu", min(pj0, np.min(target)))
        else:
            coef, *_ = np.linalg.lstsq(design * w[:, None], target * w, rcond=None)
            pj0, pjmu = coef
        pj0 = min(max(pj0, phi.max() + 1e-3), 0.999)
        pjmu = min(max(pjmu, 1e-2), 0.999)
        out.append(np.array([s_star, a0, amu, pj0, pjmu]))
    return out


def propagate(func, fit: MeanFieldFit, rel_step: float = 1e-6):
    """Value of func(parameters) and its standard error by the delta method (central differences).

    func maps parameters (5,) to an array of any shape, e.g. (phi_level, sigma_curve); returns value and error
    of that shape, in func's units.
    """
    p = fit.parameters
    value = np.asarray(func(p), dtype=float)
    grads = []
    for k in range(5):
        if not fit.free[k]:
            grads.append(np.zeros_like(value))
            continue
        h = rel_step * max(abs(p[k]), 1e-3)
        up, down = p.copy(), p.copy()
        up[k] += h
        down[k] -= h
        with np.errstate(invalid="ignore"):  # inf - inf beyond the jamming line: NaN there
            grads.append((np.asarray(func(up), float) - np.asarray(func(down), float)) / (2 * h))
    g = np.stack(grads, axis=-1)
    var = np.einsum("...i,ij,...j->...", g, fit.covariance, g)
    return value, np.sqrt(np.maximum(var, 0))


# --------------------------------------------------------------------------- thickening exponent

#: relative tolerance of a stress matching a window end (state points match to 1e-6)
WINDOW_RTOL = 1e-6


def thickening_exponent(sigma, eta, eta_err, flowing, sigma_min, sigma_max) -> dict:
    """beta of eta_r ~ sigma^beta over the declared window sigma_min <= sigma <= sigma_max of one phi.

    One rule for every level and seed: the window's ends are stresses of the grid, and a level is
    fitted only when it covers the window, i.e. has a flowing point at both ends and every point
    inside is flowing; otherwise beta is NaN and `reason` says why (a level that jams inside the
    window has no flowing beta there). Every point of the window enters a weighted straight line of
    ln eta_r on ln sigma. Its error covers the scatter: the formal error times sqrt(max(1,
    chi2_red)) (Birge). A two-point line has no chi2, so its error is the formal one alone and
    `beta_status` marks it failed (not usable as a precise beta).

    sigma (n,) in sigma0, eta and eta_err (n,) dimensionless, flowing (n,) bool, the window ends in sigma0;
    beta and its errors are dimensionless, `indices` (k,) index the window's points.
    """
    sigma, eta, eta_err = (np.asarray(a, float) for a in (sigma, eta, eta_err))
    flowing = np.asarray(flowing, bool)
    order = np.argsort(sigma, kind="stable")
    lo, hi = sigma_min * (1 - WINDOW_RTOL), sigma_max * (1 + WINDOW_RTOL)
    idx = order[(sigma[order] >= lo) & (sigma[order] <= hi)]
    out = {
        "beta": math.nan,
        "beta_err": math.nan,
        "beta_err_formal": math.nan,
        "chi2_reduced": math.nan,
        "error_scale": math.nan,
        "indices": idx,
        "n": 0,
        "reason": "",
    }
    ends = [s for s in (sigma_min, sigma_max) if not np.any(np.isclose(sigma[idx], s, rtol=WINDOW_RTOL))]
    stopped = [f"{sigma[k]:g}" for k in idx if not flowing[k]]
    if ends or stopped:
        why = []
        if ends:
            why.append("no state point at sigma = " + ", ".join(f"{s:g}" for s in ends))
        if stopped:
            why.append("not flowing at sigma = " + ", ".join(stopped))
        out["reason"] = f"window {sigma_min:g}-{sigma_max:g} not covered: " + "; ".join(why)
        out["indices"] = idx[:0]
        return out
    x, y, s = np.log(sigma[idx]), np.log(eta[idx]), eta_err[idx] / eta[idx]
    design = np.column_stack([x, np.ones_like(x)]) / s[:, None]
    coef, *_ = np.linalg.lstsq(design, y / s, rcond=None)
    formal = float(math.sqrt(np.linalg.inv(design.T @ design)[0, 0]))
    out.update(beta=float(coef[0]), beta_err=formal, beta_err_formal=formal, n=len(idx), error_scale=1.0)
    if len(idx) > 2:
        chi2 = float(np.sum(((design @ coef) - y / s) ** 2)) / (len(idx) - 2)
        scale = math.sqrt(max(1.0, chi2))
        out.update(chi2_reduced=chi2, error_scale=scale, beta_err=formal * scale)
    return out


def local_slopes(sigma, eta, eta_err) -> tuple[np.ndarray, np.ndarray]:
    """d ln eta_r / d ln sigma at each point of one level (its flowing points, any order) with its error.

    Interior points: the derivative at the point of the parabola through it and its two neighbours
    in (ln sigma, ln eta_r), exact for a parabola on an uneven grid; the ends: the chord to the one
    neighbour. Errors from the eta_r errors of the points the stencil uses (independent runs). NaN
    for a single point.

    sigma (n,) in sigma0, eta and eta_err (n,) dimensionless; returns slope and error (n,), dimensionless, in
    the input order.
    """
    sigma, eta, eta_err = (np.asarray(a, float) for a in (sigma, eta, eta_err))
    n = len(sigma)
    slope, err = np.full(n, np.nan), np.full(n, np.nan)
    if n < 2:
        return slope, err
    order = np.argsort(sigma, kind="stable")
    x, y, e = np.log(sigma[order]), np.log(eta[order]), (eta_err / eta)[order]
    for i in range(n):
        if i in (0, n - 1):
            j = 1 if i == 0 else n - 2
            lo, hi = min(i, j), max(i, j)
            w = {lo: -1 / (x[hi] - x[lo]), hi: 1 / (x[hi] - x[lo])}
        else:
            hm, hp = x[i] - x[i - 1], x[i + 1] - x[i]
            w = {i - 1: -hp / (hm * (hm + hp)), i: (hp - hm) / (hm * hp), i + 1: hm / (hp * (hm + hp))}
        slope[order[i]] = sum(c * y[k] for k, c in w.items())
        err[order[i]] = math.sqrt(sum((c * e[k]) ** 2 for k, c in w.items()))
    return slope, err


def model_local_slope(phi, sigma, p, rel_step=1e-5):
    """The model's d ln eta_r / d ln sigma at (phi, sigma) (central difference in ln sigma); NaN
    where either side is jammed. Slope >= 1 is inside the DST envelope (d gammadot/d sigma <= 0).

    phi dimensionless and sigma in sigma0, broadcast together (e.g. (state,)), p (5,) as PARAMETERS; returns
    the slope of that shape, dimensionless.
    """
    phi, sigma = np.asarray(phi, float), np.asarray(sigma, float)
    up = viscosity(phi, sigma * math.exp(rel_step), p)
    down = viscosity(phi, sigma * math.exp(-rel_step), p)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = (np.log(up) - np.log(down)) / (2 * rel_step)
    return np.where(np.isfinite(out), out, np.nan)


def beta_line(phi, beta, beta_err) -> dict:
    """Weighted straight line beta = a + c phi through the levels with finite beta, its covariance
    times max(1, chi2_red) when more than two levels (scatter beyond the errors widens it).

    phi, beta and beta_err (phi_level,), dimensionless; coef (2,) is (a, c) with covariance (2, 2),
    dimensionless.
    """
    phi, beta, err = (np.asarray(a, float) for a in (phi, beta, beta_err))
    ok = np.isfinite(beta) & np.isfinite(err) & (err > 0)
    if ok.sum() < 2 or np.unique(phi[ok]).size < 2:
        return {"coef": None, "cov": None, "chi2_reduced": math.nan}
    design = np.column_stack([np.ones(ok.sum()), phi[ok]]) / err[ok, None]
    coef, *_ = np.linalg.lstsq(design, beta[ok] / err[ok], rcond=None)
    cov = np.linalg.inv(design.T @ design)
    chi2 = math.nan
    if ok.sum() > 2:
        chi2 = float(np.sum((design @ coef - beta[ok] / err[ok]) ** 2)) / (ok.sum() - 2)
        cov = cov * max(1.0, chi2)
    return {"coef": coef, "cov": cov, "chi2_reduced": chi2}


def dst_onset(phi, beta, beta_err) -> tuple[float, float]:
    """phi where beta(phi) = 1 (the onset of DST between flowing states, paper: 0.785), with its error.

    `beta_line` through the levels with finite beta, solved for beta = 1; the error by the delta
    method from the line's (Birge-scaled) covariance. NaN without two such levels or when beta does
    not rise with phi.

    phi, beta and beta_err (phi_level,), dimensionless; returns (phi, error), dimensionless.
    """
    line = beta_line(phi, beta, beta_err)
    if line["coef"] is None:
        return math.nan, math.nan
    a, c = line["coef"]
    if not c > 0:
        return math.nan, math.nan
    root = (1 - a) / c
    grad = np.array([-1 / c, -(1 - a) / c**2])
    return float(root), float(math.sqrt(grad @ line["cov"] @ grad))


def model_onset(fit, windows, beta_err) -> tuple[np.ndarray, float, float]:
    """The fitted model read the paper's way: at each level, beta of the model's eta_r at the same
    window points with the same weights as the data (`windows`: per level (phi, sigma, relative
    error) or None), then `dst_onset` with the data's beta errors. Returns the model's beta per
    level and its phi(beta = 1) with the delta-method error over the fit's covariance; the same
    reading on both sides, so a2 compares like with like (docs/claims.md "(a)").

    Each window holds phi (dimensionless), sigma (k,) in sigma0 and relative errors (k,); beta_err
    (phi_level,). Returns beta (phi_level,) and phi with its error, all dimensionless.
    """
    beta_err = np.asarray(beta_err, float)

    def betas(q):
        out = np.full(len(windows), np.nan)
        for k, w in enumerate(windows):
            if w is None:
                continue
            phi, sigma, rel = w
            eta = viscosity(phi, sigma, q)
            if not np.all(np.isfinite(eta)):
                continue
            design = np.column_stack([np.log(sigma), np.ones(len(sigma))]) / rel[:, None]
            out[k] = np.linalg.lstsq(design, np.log(eta) / rel, rcond=None)[0][0]
        return out

    levels = np.array([w[0] if w is not None else np.nan for w in windows], float)

    def onset(q):
        b = betas(q)
        ok = np.isfinite(b) & np.isfinite(levels)
        return dst_onset(levels[ok], b[ok], beta_err[ok])[0]

    beta_model = betas(fit.parameters)
    value, err = propagate(lambda q: np.array(onset(q)), fit)
    return beta_model, float(value), float(err)


VERDICT_MEANINGS = "undetermined CST DST DST_to_jammed"


def dst_verdict(beta, beta_err, n_sigmas=2.0, jams_above=False) -> int:
    """-1 undetermined, 0 CST (beta < 1 by more than n_sigmas errors), 1 DST (beta >= 1 within
    n_sigmas errors), 2 DST between a flowing and a jammed state (a jammed run above the branch).

    beta and beta_err of one entry of meanfield.nc's beta (phi_level,), dimensionless; returns an int
    (VERDICT_MEANINGS).
    """
    if jams_above:
        return 2
    if not (math.isfinite(beta) and math.isfinite(beta_err)):
        return -1
    return 1 if beta + n_sigmas * beta_err >= 1 else 0
