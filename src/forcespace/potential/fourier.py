"""2D radial Fourier (Hankel) transform of a central potential and its low-q expansion.

    V(q) = 2 pi integral_0^inf h V(h) J0(q h) dh

computed by composite Gauss-Legendre quadrature with panel ends at every kink of the integrand
(error far below 1e-8 for smooth integrands: a `panel`-wide panel of `order` nodes integrates
polynomials of degree 2 order - 1 exactly, and the panel is kept below a quarter period of J0 at
the largest q). Small-q expansion, from J0(x) = 1 - x^2/4 + x^4/64 - x^6/2304 + ...:

    V(q) = 2 pi M1 - (pi/2) M3 q^2 + (pi/32) M5 q^4 - (pi/1152) M7 q^6 + ...,  M_n = int h^n V dh.

The LJ well diverges at h -> 0 (no transform), so the fitted potential is regularised as in a WCA
split: V is held at its well-minimum value V(h_m) for h < h_m, and, as LAMMPS does with
`pair_modify shift yes`, cut at h_c and shifted so that V(h_c) = 0.
"""

from __future__ import annotations

import numpy as np

from forcespace import fitstatus
from forcespace.potential.model import MODEL

CORE = "V held at its well-minimum value V(h_m) for h < h_m (WCA-like); cut at h_c and shifted to V(h_c) = 0"


def _nodes(edges, order: int, panel: float):
    """Gauss-Legendre nodes and weights on [edges[0], edges[-1]] with panel ends at `edges`."""
    x, w = np.polynomial.legendre.leggauss(order)
    nodes, weights = [], []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        if b <= a:
            continue
        n = max(1, int(np.ceil((b - a) / panel)))
        cuts = np.linspace(a, b, n + 1)
        for lo, hi in zip(cuts[:-1], cuts[1:], strict=True):
            half = 0.5 * (hi - lo)
            nodes.append(lo + half * (x + 1.0))
            weights.append(half * w)
    return np.concatenate(nodes), np.concatenate(weights)


def hankel0(func, q, h_end: float, breakpoints=(), order: int = 24, panel: float | None = None):
    """2 pi int_0^h_end h func(h) J0(q h) dh for every q (func vectorised; h, q reciprocal units).

    `breakpoints` are kinks of func (panel ends there); beyond h_end func must be zero (or
    negligible). The default panel is min(0.5, 1.5 / q_max), a quarter of J0's period.

    q (Q,) in 1/h*, func maps heights (n,) in h* to V of the same shape (dimensionless V*), h_end in h*;
    returns (Q,) in h*^2 (V's units times an area).
    """
    q = np.atleast_1d(np.asarray(q, dtype=float))
    qmax = float(np.max(np.abs(q))) if q.size else 0.0
    if panel is None:
        panel = 0.5 if qmax == 0 else min(0.5, 1.5 / qmax)
    inner = sorted(b for b in breakpoints if 0.0 < b < h_end)
    h, w = _nodes([0.0, *inner, float(h_end)], order, panel)
    f = np.asarray(func(h), dtype=float)
    # scipy.special here and scipy.optimize in well_minimum: the counting jobs import this module
    # and transform nothing
    from scipy import special

    return 2.0 * np.pi * special.j0(np.outer(q, h)) @ (w * h * f)


def moments(func, powers, h_end: float, breakpoints=(), order: int = 24, panel: float = 0.25):
    """M_n = int_0^h_end h^n func(h) dh for each n in `powers`.

    func maps heights (n,) in h* to V (dimensionless V*), h_end in h*; returns (len(powers),), M_n in
    h*^(n+1).
    """
    inner = sorted(b for b in breakpoints if 0.0 < b < h_end)
    h, w = _nodes([0.0, *inner, float(h_end)], order, panel)
    f = np.asarray(func(h), dtype=float)
    return np.array([np.sum(w * h**n * f) for n in powers])


def moment_coefficients(M1, M3, M5):
    """Taylor coefficients (c0, c2, c4) of V(q) from the moments: 2 pi M1, -(pi/2) M3, (pi/32) M5.

    M1, M3, M5 in h*^2, h*^4, h*^6 (V* dimensionless); returns (3,) in h*^2, h*^4, h*^6.
    """
    return np.array([2.0 * np.pi * M1, -0.5 * np.pi * M3, np.pi / 32.0 * M5])


# --------------------------------------------------------------------------- the fitted potential


def well_minimum(params, cut: float) -> float:
    """h_m of the well of `MODEL.V`: the first local minimum of V beyond the repulsive wall.

    params (5,) in MODEL.units (eps and A dimensionless; s, h0 and w in h*), cut in h*; returns h_m in h*.
    """
    s = params[1]
    grid = np.linspace(0.9 * s, cut, 4000)
    V = MODEL.V(grid, *params)
    interior = np.flatnonzero((V[1:-1] <= V[:-2]) & (V[1:-1] <= V[2:])) + 1
    if interior.size == 0:
        return float(grid[np.argmin(V)])
    i = int(interior[0])
    bracket = (grid[i - 1], grid[i], grid[i + 1])
    from scipy import optimize

    res = optimize.minimize_scalar(lambda x: float(MODEL.V(x, *params)), bracket=bracket)
    return float(res.x)


def regularised(params, cut: float):
    """(callable V_reg(h), h_m): the core-regularised, cut and shifted fitted potential.

    params (5,) in MODEL.units, cut in h*; V_reg maps h of any shape, e.g. (n,), in h* to V of that shape
    (dimensionless); h_m in h*.
    """
    h_m = well_minimum(params, cut)
    v_m = float(MODEL.V(h_m, *params))
    v_c = float(MODEL.V(cut, *params))

    def V_reg(h):
        h = np.asarray(h, dtype=float)
        inside = MODEL.V(np.maximum(h, h_m), *params) - v_c
        inside = np.where(h < h_m, v_m - v_c, inside)
        return np.where(h < cut, inside, 0.0)

    return V_reg, h_m


def transform_fit(params, q, cut: float):
    """V(q) of the regularised fit (`regularised`): params (5,) in MODEL.units, q (Q,) in 1/h*, cut in h*;
    returns (Q,) in h*^2."""
    V_reg, h_m = regularised(params, cut)
    return hankel0(V_reg, q, cut, breakpoints=(h_m,))


def lowq_fit(q, V_q, q_fit_max: float):
    """Least-squares c0 + c2 q^2 + c4 q^4 on 0 <= q <= q_fit_max (V_q is noise-free here).

    q (Q,) in 1/h*, V_q (Q,) in h*^2, q_fit_max in 1/h*; returns (c0, c2, c4) (3,) in h*^2, h*^4, h*^6.
    """
    sel = (q >= 0) & (q <= q_fit_max)
    if sel.sum() < 4:
        raise ValueError(f"low-q fit needs at least 4 q values in [0, {q_fit_max}], got {int(sel.sum())}")
    basis = np.stack([np.ones(sel.sum()), q[sel] ** 2, q[sel] ** 4], axis=1)
    coef, *_ = np.linalg.lstsq(basis, V_q[sel], rcond=None)
    return coef


def _q_min(q, V_q):
    """q of the minimum of V_q on the grid (refined by a parabola) and whether it is inside
    (0, q_max); a minimum at q = 0 (V_q rising from q = 0, c2 > 0) gives q_min = 0, not found."""
    i = int(np.argmin(V_q))
    if i == 0 or i == len(q) - 1:
        return float(q[i]), False
    y0, y1, y2 = V_q[i - 1], V_q[i], V_q[i + 1]
    dq = q[i + 1] - q[i]
    denom = y0 - 2 * y1 + y2
    shift = 0.5 * (y0 - y2) / denom if denom > 0 else 0.0
    return float(q[i] + shift * dq), True


def analyse(params, covariance, q, cut: float, q_fit_max: float, stability_q_max=()) -> dict:
    """Transform of the fitted potential, low-q coefficients, moments, q_min; errors propagated
    linearly from the fit covariance (central differences in each parameter).

    params (5,) and covariance (5, 5) in MODEL.units, q (Q,) in 1/h*, cut in h*, q_fit_max and stability_q_max
    (K,) in 1/h*. V_q and V_q_err (Q,) in h*^2; lowq, lowq_err and moments (3,), lowq_covariance (3, 3),
    stability (K, 3) (c0, c2, c4 in h*^2, h*^4, h*^6); q_min in 1/h*, h_m and cut in h*.
    """
    params = np.asarray(params, dtype=float)
    q = np.asarray(q, dtype=float)

    def observables(p):
        V_reg, h_m = regularised(p, cut)
        V_q = hankel0(V_reg, q, cut, breakpoints=(h_m,))
        lowq = lowq_fit(q, V_q, q_fit_max)
        M = moments(V_reg, (1, 3, 5), cut, breakpoints=(h_m,))
        qm, found = _q_min(q, V_q)
        return np.concatenate([V_q, lowq, moment_coefficients(*M), [qm]]), found, h_m

    central, found, h_m = observables(params)
    err = np.sqrt(np.clip(np.diag(covariance), 0, None))
    J = np.zeros((central.size, params.size))
    for k in range(params.size):
        if not covariance[k, k] > 0:  # fixed or undefined (the well-only model's A, h0, w): no error
            continue
        # step: a small fraction of the standard error (linear regime), never below round-off
        step = max(1e-3 * err[k], 1e-7 * max(abs(params[k]), 1e-3))
        plus, minus = params.copy(), params.copy()
        plus[k] += step
        minus[k] -= step
        J[:, k] = (observables(plus)[0] - observables(minus)[0]) / (2 * step)
    cov_out = J @ covariance @ J.T
    sd = np.sqrt(np.clip(np.diag(cov_out), 0, None))
    nq = q.size
    stability = np.array([lowq_fit(q, central[:nq], qm) for qm in stability_q_max]).reshape(
        len(stability_q_max), 3
    )
    return {
        "q": q,
        "V_q": central[:nq],
        "V_q_err": sd[:nq],
        "lowq": central[nq : nq + 3],
        "lowq_err": sd[nq : nq + 3],
        "lowq_covariance": cov_out[nq : nq + 3, nq : nq + 3],
        "moments": central[nq + 3 : nq + 6],
        "q_min": float(central[-1]),
        "q_min_err": float(sd[-1]),
        "q_min_found": bool(found),
        "h_m": h_m,
        "cut": float(cut),
        "core": CORE,
        "q_fit_max": float(q_fit_max),
        "stability": stability,
        "stability_q_max": np.asarray(stability_q_max, dtype=float),
    }


def lowq_status(result: dict, fit_status: str) -> tuple[str, str]:
    """(status, reason) of the low-q quartic of an `analyse` result, by `forcespace.fitstatus`'s rule:
    failed with the potential fit, unresolved where c2 (the coefficient the paper reads) is smaller
    than its error (propagated from the potential fit's covariance). How c2 moves with the fit range
    is in `stability`, beside it.

    Reads lowq and lowq_err (3,) of `result` (c2 in h*^4); returns (status, reason) strings.
    """
    if fit_status == fitstatus.FAILED:
        return fitstatus.FAILED, "the potential fit failed"
    c2, c2_err = float(result["lowq"][1]), float(result["lowq_err"][1])
    return fitstatus.fit_status(["c2"], [c2], [c2_err])


def failed(q, cut: float, q_fit_max: float, stability_q_max=()) -> dict:
    """The `analyse` result of a fit that failed: the same keys, NaN values.

    q (Q,) in 1/h*, cut in h*; V_q (Q,), lowq (3,), lowq_covariance (3, 3), stability (K, 3), all NaN.
    """
    q = np.asarray(q, dtype=float)
    nan3 = np.full(3, np.nan)
    return {
        "q": q,
        "V_q": np.full(q.size, np.nan),
        "V_q_err": np.full(q.size, np.nan),
        "lowq": nan3,
        "lowq_err": nan3,
        "lowq_covariance": np.full((3, 3), np.nan),
        "moments": nan3,
        "q_min": np.nan,
        "q_min_err": np.nan,
        "q_min_found": False,
        "h_m": np.nan,
        "cut": float(cut),
        "core": CORE,
        "q_fit_max": float(q_fit_max),
        "stability": np.full((len(stability_q_max), 3), np.nan),
        "stability_q_max": np.asarray(stability_q_max, dtype=float),
    }
