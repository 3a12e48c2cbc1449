"""The potential stage on one state point: coarse.nc (+ tiles.nc) -> g*(h) -> V*(h) -> fit -> Fourier.

All lengths in h* = h / (F0 sigma_xy/sigma0), wave numbers in 1/h*. g* is the pooled ratio over
snapshots (pairs / ideal-gas pairs in the periodic lattice cell) with bootstrap errors over
snapshots; V* = -ln g* is fitted by `forcespace.potential.model.MODEL` weighted by the errors of V*
(the Gaussian bump kept only where significant, `fit.select_model`); the transform's errors are
propagated from the fit covariance (`forcespace.potential.fourier`). The knobs of all four are one
`PotentialSettings` (the config's `potential` section, defaults the schema's), which the stage's
command line builds. `potential_from_coarse` returns the potential.nc dataset
(`dataset.build_potential_dataset`).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import xarray as xr

from forcespace import fitstatus
from forcespace.errors import UserError
from forcespace.potential import fourier
from forcespace.potential.coarse import NULL_MODEL, matched_null
from forcespace.potential.correlation import cell_widths, count_pairs, g_of_counts
from forcespace.potential.dataset import build_potential_dataset, read_coarse, read_points, v_from_g
from forcespace.potential.fit import FitError, failed_fit, fit_lj_gauss, initial_guess, select_model
from forcespace.potential.model import MODEL
from forcespace.schema import default, knob
from forcespace.units import HEIGHT_UNIT


@dataclass
class PotentialResult:
    """potential.nc of one state point, the state point's name and the time spent on g*(h)."""

    dataset: xr.Dataset
    state: str
    g_seconds: float


def _knob(key: str, per_parameter: bool = False):
    """A field whose default is the schema's `potential.<key>` (as a tuple: in `MODEL.names` order
    when `per_parameter`), the key kept in its metadata."""
    if per_parameter:
        value = default(f"potential.{key}")
        return knob(f"potential.{key}", tuple(value[name] for name in MODEL.names))
    return knob(f"potential.{key}")


@dataclass(frozen=True)
class PotentialSettings:
    """The knobs of g*(h), its null model, the fit of V*(h) and its Fourier transform (the config's
    `potential` section; defaults the schema's). Lengths in h*, wave numbers in 1/h*.

    g* on bins of width `dh` up to `h_max` with `bootstrap` resamplings of the snapshots (seed
    `bootstrap_seed`); the null model (`coarse.matched_null`) `null_realizations` times per snapshot
    (seed `null_seed`). The fit on fit_h_min (None: l_bin) <= h <= fit_h_max from `p0` within
    `lower` and `upper` (five values each in `MODEL.names` order; None: from the data,
    `fit.initial_guess`, and for a lower bound of s, h0 or w `MODEL.resolve_lower` at l_bin);
    `max_evaluations`, `h0_starts`, `bump_delta_chi2_min` and `on_fit_failure` ('error' or 'note')
    as in `fit.fit_lj_gauss` and `fit.select_model`. The transform on `n_q` values of q from 0 to
    `q_max`, cut at `cut` (None: fit_h_max); the low-q quartic on q <= q_fit_max and on q <= each of
    `q_fit_stability`."""

    dh: float = _knob("dh")
    h_max: float = _knob("h_max")
    bootstrap: int = _knob("bootstrap_samples")
    bootstrap_seed: int = _knob("bootstrap_seed")
    null_seed: int = _knob("null_seed")
    null_realizations: int = _knob("null_realizations")
    fit_h_min: float | None = _knob("fit.h_min")
    fit_h_max: float = _knob("fit.h_max")
    p0: tuple = _knob("fit.initial", per_parameter=True)
    lower: tuple = _knob("fit.lower", per_parameter=True)
    upper: tuple = _knob("fit.upper", per_parameter=True)
    max_evaluations: int = _knob("fit.max_evaluations")
    h0_starts: int = _knob("fit.h0_starts")
    bump_delta_chi2_min: float = _knob("fit.bump_delta_chi2_min")
    on_fit_failure: str = _knob("fit.on_failure")
    q_max: float = _knob("q_max")
    n_q: int = _knob("n_q")
    cut: float | None = _knob("fourier_cut")
    q_fit_max: float = _knob("lowq_q_max")
    q_fit_stability: tuple = _knob("lowq_stability_q_max")

    @property
    def n_bins(self) -> int:
        """Bins of g*(h): h_max / dh (a whole number, checked by the command line)."""
        return int(round(self.h_max / self.dh))


def _read_state(coarse, tiles, settings):
    """coarse.nc and the tiles.nc it came from, checked against each other and against the fit's
    bounds at its l_bin: (coarse dataset, points, lattices, raw points, raw lattices, tiles path)."""
    ds, points, lattices = read_coarse(coarse)
    if len(points) == 0:
        raise UserError(f"{coarse}: no snapshots")
    _resolved_lower(settings, float(ds.attrs["l_bin"]))
    tiles_path = tiles or ds.attrs.get("source")
    if not tiles_path:
        raise UserError(f"{coarse}: no --tiles given and no 'source' attribute to find the raw vertices")
    _, raw_points, raw_lattices = read_points(tiles_path)
    if len(raw_points) != len(points):
        raise UserError(f"{tiles_path} has {len(raw_points)} snapshots but {coarse} has {len(points)}")
    return ds, points, lattices, raw_points, raw_lattices, tiles_path


def _resolved_lower(settings, l_bin) -> list:
    """The fit's lower bounds with the 'auto' ones at `l_bin` (`MODEL.resolve_lower`), each below
    its upper bound."""
    lower = MODEL.resolve_lower(settings.lower, l_bin)
    if any(lo >= up for lo, up in zip(lower, settings.upper, strict=True)):
        raise UserError(f"--lower {lower} must be below --upper {list(settings.upper)} for every parameter")
    return lower


def _fit(h, V, V_err, start, bounds, h_min, settings: PotentialSettings, *, state, log):
    """(chosen fit, model, status, reason, significance, LJ + Gaussian fit or None).

    The LJ + Gaussian fit on h_min <= h <= settings.fit_h_max from `start` and from `h0_starts`
    values of h0 spread evenly over the fit range, then the model selection; a fit that fails raises
    FitError (on_fit_failure 'error') or gives NaN values with status failed ('note')."""
    h_max, h0_starts = settings.fit_h_max, settings.h0_starts
    status, reason, model, significance, full = fitstatus.FAILED, "", MODEL.full, math.nan, None
    try:
        full = fit_lj_gauss(
            h,
            V,
            V_err,
            start,
            bounds,
            h_min,
            h_max,
            state=state,
            max_nfev=settings.max_evaluations,
            h0_starts=h_min + (h_max - h_min) * (np.arange(h0_starts) + 0.5) / max(h0_starts, 1),
        )
    except FitError as err:
        if settings.on_fit_failure == "error":
            raise
        # keep g* and V* of this state point; the fit and everything from it is NaN, and says why
        log(f"potential {state}: WARNING: {err}; writing NaN fit (--on-fit-failure note)")
        reason = str(err)
        fit = failed_fit(h_min, h_max)
    if full is not None:
        fit, model, status, reason, significance = select_model(full, settings.bump_delta_chi2_min)
        if status != fitstatus.OK:
            log(f"potential {state}: WARNING: fit_status {status}: {reason}")
    return fit, model, status, reason, significance, full


def _transform(fit, status, state, q, cut, q_fit_max, stability):
    """`fourier.analyse` of the chosen fit (NaN values when the fit failed) and its low-q status."""
    if status != fitstatus.FAILED:
        try:
            ft = fourier.analyse(fit.params, fit.covariance, q, cut, q_fit_max, stability)
        except ValueError as err:
            raise UserError(f"{state}: Fourier analysis: {err}") from err
    else:
        ft = fourier.failed(q, cut, q_fit_max, stability)
    return ft, fourier.lowq_status(ft, status)


def potential_from_coarse(
    coarse,
    tiles,
    settings: PotentialSettings,
    *,
    parameters: dict,
    history: str,
    log: Callable[[str], None] | None = None,
) -> PotentialResult:
    """g*(h), V*(h) = -ln g*, the model fit and its Fourier transform of one state point.

    coarse: coarse.nc; tiles: the tiles.nc it came from (None: its `source` attribute), for g* of
    all vertices; `settings` the knobs of g*, the null model (V_null and V_excess = V* - V*_null
    with paired bootstrap errors), the fit and the transform. `parameters` and `history` go into the
    global attributes; `log` gets the warnings.
    Raises UserError for unusable inputs, FitError for a failed fit with on_fit_failure 'error'.

    The result's dataset: docs/contracts.md "potential.nc".
    """
    ds, points, lattices, raw_points, _, tiles_path = _read_state(coarse, tiles, settings)
    t0 = time.perf_counter()
    counts = snapshot_counts(
        points, raw_points, lattices, float(ds.attrs["l_bin"]), settings.h_max, settings.n_bins,
        settings.null_seed, settings.null_realizations,
    )  # fmt: skip
    return potential_from_counts(
        counts, ds.attrs, settings, source=coarse, tiles=tiles_path, parameters=parameters,
        history=history, log=log, seconds=time.perf_counter() - t0,
    )  # fmt: skip


@dataclass
class SnapshotCounts:
    """What g*(h) of one state point at one l_bin needs of each of its S snapshots: its cell, the
    pair counts per bin (S, n_bins) and the sizes of the point sets counted (S, sets) of the
    coarse-grained vertices (one set), of all vertices (one set) and of the null model (one set per
    realization). The ideal pairs follow from the sizes and the cells (`correlation.g_of_counts`),
    so a segment's snapshots are counted once and a run's counts are its segments' end to end."""

    l_bin: float
    lattices: np.ndarray
    pairs: np.ndarray
    sizes: np.ndarray
    pairs_raw: np.ndarray
    sizes_raw: np.ndarray
    pairs_null: np.ndarray
    sizes_null: np.ndarray


def snapshot_counts(
    points, raw_points, lattices, l_bin, h_max, n_bins, null_seed, null_realizations, first=0
) -> SnapshotCounts:
    """`SnapshotCounts` of snapshots whose kept vertices are `points` and whose vertices are
    `raw_points` (h*), the null model drawn for each (`coarse.matched_null`) from the run's
    snapshot index (`first` for the first of them).

    points: S arrays (k_i, 2), raw_points: S arrays (n_i, 2), lattices (S, 2, 2), l_bin and h_max, all in h*;
    the counts are (S, n_bins), dimensionless.
    """
    kept = [len(p) for p in points]
    null = matched_null(kept, lattices, l_bin, null_seed, null_realizations, first=first)

    def count(sets_per_snapshot):
        return count_pairs(sets_per_snapshot, lattices, h_max, n_bins)

    return SnapshotCounts(
        l_bin=float(l_bin),
        lattices=np.asarray(lattices, float).reshape(-1, 2, 2),
        pairs=count([[p] for p in points]),
        sizes=np.array(kept, np.int64).reshape(-1, 1),
        # None: counted once for every l_bin by the caller
        pairs_raw=None if raw_points is None else count([[p] for p in raw_points]),
        sizes_raw=None
        if raw_points is None
        else np.array([len(p) for p in raw_points], np.int64).reshape(-1, 1),
        pairs_null=count(null),
        sizes_null=np.array([[len(p) for p in sets] for sets in null], np.int64).reshape(len(null), -1),
    )


def potential_from_counts(
    counts: SnapshotCounts,
    state_attrs,
    settings: PotentialSettings,
    *,
    source,
    tiles,
    parameters: dict,
    history: str,
    log: Callable[[str], None] | None = None,
    seconds: float = 0.0,
) -> PotentialResult:
    """`potential_from_coarse` from the snapshots' counts (`SnapshotCounts`): g*, the null, V*,
    the fit and its transform; `state_attrs` give phi, sigma and N, `source` and `tiles` name the
    inputs; the 'auto' (None) lower bounds of `settings` are resolved at the l_bin of the counts.

    The result's dataset: docs/contracts.md "potential.nc".
    """
    log = log or (lambda message: None)
    l_bin = counts.l_bin
    if len(counts.lattices) == 0:
        raise UserError(f"{source}: no snapshots")
    lower = _resolved_lower(settings, l_bin)
    state = f"phi={state_attrs['phi']:g} sigma={state_attrs['sigma']:g} ({source})"
    lattices = counts.lattices

    t0 = time.perf_counter()
    bins = (lattices, settings.h_max, settings.n_bins, settings.bootstrap, settings.bootstrap_seed)
    cg = g_of_counts(counts.pairs, counts.sizes, *bins)
    raw = g_of_counts(counts.pairs_raw, counts.sizes_raw, *bins)
    null = g_of_counts(counts.pairs_null, counts.sizes_null, *bins)
    t_g = time.perf_counter() - t0 + seconds
    h = cg["r"]
    V, V_err = v_from_g(cg["g"], cg["g_err"])
    V_null, V_null_err = v_from_g(null["g"], null["g_err"])
    excess_err = _excess_error(cg, null, V_err, V_null_err)
    h_min = l_bin if settings.fit_h_min is None else settings.fit_h_min
    cut = settings.fit_h_max if settings.cut is None else settings.cut
    q = np.linspace(0.0, settings.q_max, settings.n_q)
    start = initial_guess(h, V, settings.p0, h_min, settings.fit_h_max)
    bounds = (lower, settings.upper)
    fit, model, status, reason, significance, full = _fit(
        h, V, V_err, start, bounds, h_min, settings, state=state, log=log
    )
    ft, (lowq_status, lowq_reason) = _transform(
        fit, status, state, q, cut, settings.q_fit_max, settings.q_fit_stability
    )
    c2_models, full_status = _c2_by_model(full, model, ft, q, cut, settings.q_fit_max)

    half_width = float(min(cell_widths(lat).min() for lat in lattices)) / 2
    attrs = {key: state_attrs[key] for key in ("phi", "sigma", "N") if key in state_attrs}
    attrs.update(
        l_bin=l_bin,
        n_snapshots=len(lattices),
        mean_points=float(np.mean(counts.sizes[:, 0])),
        mean_vertices=float(np.mean(counts.sizes_raw[:, 0])),
        g_error_method=cg["error_method"],
        h_single_image_max=half_width,
        source=str(source),
        tiles=str(tiles),
        g_definition="pairs over all periodic images (i != j) / ideal-gas pairs, pooled over snapshots; "
        "equals minimum-image counting for h < h_single_image_max",
        fit_p0=json.dumps(dict(zip(MODEL.names, start.tolist(), strict=True))),
        fourier_h_m=float(ft["h_m"]),
        fit_status=status,
        fit_status_reason=reason or "none",
        fit_model=model,
        fit_model_rule=f"Gaussian bump kept when bump_significance >= {settings.bump_delta_chi2_min:g}",
        bump_significance=significance,
        lowq_status=lowq_status,
        lowq_status_reason=lowq_reason or "none",
    )
    out = build_potential_dataset(
        h,
        cg["g"],
        cg["g_err"],
        raw["g"],
        raw["g_err"],
        fit,
        ft,
        attrs,
        parameters,
        settings.bootstrap_seed,
        history,
        pair_counts=cg["counts"].sum(0),
        pair_counts_raw=raw["counts"].sum(0),
        full_fit=full,
    )
    out = _with_null(
        out, null, counts.sizes_null, V_null, V_null_err, V - V_null, excess_err, settings.null_seed
    )
    # points the null's addition could not place (jammed below the data's kept count), over all sets
    wanted = counts.sizes_null.shape[1] * int(counts.sizes[:, 0].sum())
    out.attrs["null_shortfall"] = int(wanted - counts.sizes_null.sum())
    out["c2_model"] = ("model", c2_models[:, 0], {"units": f"({HEIGHT_UNIT})^4", "long_name": C2_MODEL})
    out["c2_model_err"] = ("model", c2_models[:, 1], {"units": f"({HEIGHT_UNIT})^4"})
    out = out.assign_coords(model=("model", [MODEL.full, MODEL.well], {"units": "1"}))
    out.attrs["full_fit_status"] = full_status[0]
    out.attrs["full_fit_status_reason"] = full_status[1] or "none"
    return PotentialResult(out, state, t_g)


C2_MODEL = "c2 of the low-q fit of each model's transform (lj_gauss: always the LJ + Gaussian fit)"


def _excess_error(data, null, V_err, V_null_err):
    """Error of V* - V*_null = ln g_null - ln g from the paired bootstrap replicates (the same
    snapshots resampled in both, `correlation.pooled_g`), to first order like V_err: the standard
    deviation of g_b / g - g_null,b / g_null over the replicates b. The logarithm of each replicate
    would drop the replicates without a pair in a bin, the large deviations, and so underestimate
    it at the few pairs per bin of a coarse-grained snapshot. Scaled by sqrt(S / (S - 1)) for S
    snapshots: the bootstrap's variance is the plug-in one, (S - 1) / S of the unbiased. The two
    errors in quadrature without a bootstrap."""
    if data["replicates"] is None or null["replicates"] is None:
        return np.hypot(V_err, V_null_err)
    g, g_null = data["g"], null["g"]
    ok = (g > 0) & (g_null > 0)
    err = np.full(g.shape, np.nan)
    reps = data["replicates"][:, ok] / g[ok] - null["replicates"][:, ok] / g_null[ok]
    n_snap = data["counts"].shape[0]
    err[ok] = np.std(reps, axis=0, ddof=1) * np.sqrt(n_snap / (n_snap - 1))
    return err


def _with_null(ds, null, sizes, V_null, V_null_err, excess, excess_err, seed):
    """potential.nc with the null model's g*, V* and V* - V*_null (docs/contracts.md); `sizes`:
    per snapshot, the sizes of the null's realizations."""
    note = (
        "per snapshot, the kept count of uniform points in the same cell placed by random sequential "
        "addition at l_bin (coarse.matched_null)"
    )
    ds["g_null"] = ("h", null["g"], {"units": "1", "long_name": "g*(h) of the null model", "comment": note})
    ds["g_null_err"] = ("h", null["g_err"], {"units": "1", "long_name": "bootstrap standard error of g_null"})
    ds["V_null"] = ("h", V_null, {"units": "1", "long_name": "V*_null = -ln g_null"})
    ds["V_null_err"] = ("h", V_null_err, {"units": "1"})
    ds["V_excess"] = ("h", excess, {"units": "1", "long_name": "V* - V*_null"})
    ds["V_excess_err"] = (
        "h",
        excess_err,
        {"units": "1", "long_name": "standard error of V_excess (paired bootstrap over snapshots)"},
    )
    ds.attrs["null_seed"] = int(seed)
    ds.attrs["null_model"] = NULL_MODEL
    ds.attrs["null_realizations"] = int(sizes.shape[1]) if len(sizes) else 0
    ds.attrs["mean_points_null"] = float(np.mean(sizes))
    return ds


def _c2_by_model(full, model, ft, q, cut, q_fit_max):
    """((2, 2) [c2, error] of the LJ + Gaussian and the well-only fit, (status, reason) of the LJ +
    Gaussian fit). The chosen model's transform `ft` is reused; a transform that fails is NaN."""
    out = np.full((2, 2), np.nan)
    if full is None:
        return out, (fitstatus.FAILED, "no LJ + Gaussian fit")
    status = fitstatus.fit_status(MODEL.names, full.params, full.errors, full.extra.get("active_bounds", []))
    for k, (name, fit) in enumerate(((MODEL.full, full), (MODEL.well, full.extra.get("well_only")))):
        if name == model:
            out[k] = ft["lowq"][1], ft["lowq_err"][1]
        elif fit is not None:
            try:
                other = fourier.analyse(fit.params, fit.covariance, q, cut, q_fit_max, ())
                out[k] = other["lowq"][1], other["lowq_err"][1]
            except ValueError:
                pass
    return out, status
