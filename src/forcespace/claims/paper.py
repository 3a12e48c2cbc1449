"""The paper's claims (a)-(g), each tested on the workflow's files (docs/claims.md).

Every claim is one or more `Row`s: a statistic from the files, its error, a test against a threshold
fixed in `Settings` (the config's `claims` section) and a verdict. A state point a claim needs but the
grid lacks, a run without a usable result, or a fit that is not ok gives a "not resolved" row that
names it; nothing falls back silently to another state point.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from forcespace import fitstatus
from forcespace.claims import statistics as st
from forcespace.claims.inputs import Inputs, state_key
from forcespace.claims.verdict import (
    ERROR_TOO_LARGE,
    FIT_NOT_OK,
    INPUT_MISSING,
    Row,
    bounded,
    tested,
    tested_all,
    unresolved,
)
from forcespace.rheology.flowcurve import STATUS_FEW_SAMPLES, STATUS_JAMMED, STATUS_NONFINITE

HSTAR = "F0*sigma_xy/sigma0"
#: fit statuses (forcespace.fitstatus) whose values a claim does not use: no fit, or a fit set by a
#: bound of its optimiser. An `unresolved` fit (an error larger than its value) is used with that
#: error, which then decides whether the claim is resolved.
UNUSABLE = (fitstatus.FAILED, fitstatus.AT_BOUND)


def _f(default, help_text):
    return dataclasses.field(default=default, metadata={"help": help_text})


@dataclasses.dataclass
class Settings:
    """Tests and thresholds of the claims, fixed before a study runs (the config's `claims`)."""

    tier: str = _f("quick", "label of the statistics tier, printed above the tables")
    n_sigmas: float = _f(2.0, "half-width of a statistic's interval in standard errors")
    phi_cst: float = _f(0.76, "packing fraction of the CST side (claims c-g)")
    phi_dst: float = _f(0.8, "packing fraction of the DST side (claims b-g)")
    phi_pdf_cst: float = _f(0.77, "CST packing fraction of the strain-rate PDFs (claim b)")
    paper_phi_c: float = _f(0.785, "the paper's phi_C")
    phi_tolerance: float = _f(0.01, "largest |phi_C - paper_phi_c| and |phi(beta = 1) - phi_C| that agree")
    dst_sigma_min: float = _f(2.0, "lowest stress sigma/sigma0 of the DST range at phi_dst (claims b, d, e)")
    gaussian_max: float = _f(0.5, "near Gaussian: mean d = sqrt(S^2 + K^2/4) below this")
    non_gaussian_min: float = _f(1.0, "markedly non-Gaussian: mean d above this")
    real_space_max_distance: float = _f(
        0.05, "indistinguishable: max_s |N_c/N (phi_cst) - N_c/N (phi_dst)| below"
    )
    plateau_s_min: float = _f(0.05, "lower end of the s* window of the plateau search (h*)")
    plateau_s_max: float = _f(2.5, "upper end of the s* window of the plateau search (h*)")
    plateau_rate_fraction: float = _f(0.25, "plateau: -d ln N_c/ds* below this fraction of its window mean")
    plateau_min_length: float = _f(0.2, "a plateau is present when longer than this (h*)")
    shoulder_h_min: float = _f(1.7, "lower end of the h* window of the shoulder (h*)")
    shoulder_h_max: float = _f(2.3, "upper end of the h* window of the shoulder (h*)")
    shoulder_min_excess: float = _f(0.1, "a shoulder is present when V* - V_well exceeds this in the window")
    shoulder_bootstrap_samples: int = _f(200, "parametric bootstrap replicates of the shoulder excess")
    shoulder_seed: int = _f(1, "seed of the shoulder bootstrap")
    c2_flat_max: float = _f(0.1, "flat: |d c2 / d ln sigma| / |mean c2| below this at phi_cst")
    md_min_changed: int = _f(1, "the MD state diagrams differ when at least this many labels change")
    min_snapshots: int = _f(5, "force-space statistics (claims c-f) need at least this many snapshots")

    def __post_init__(self):
        from forcespace.cli import UserError

        positive = (
            "n_sigmas",
            "phi_tolerance",
            "gaussian_max",
            "non_gaussian_min",
            "real_space_max_distance",
            "plateau_rate_fraction",
            "plateau_min_length",
            "shoulder_min_excess",
            "c2_flat_max",
        )
        for name in positive:
            if not getattr(self, name) > 0:
                raise UserError(f"claims.{name} must be > 0, got {getattr(self, name)}")
        for lo, hi in (("plateau_s_min", "plateau_s_max"), ("shoulder_h_min", "shoulder_h_max")):
            if not 0 <= getattr(self, lo) < getattr(self, hi):
                raise UserError(
                    f"claims.{lo} = {getattr(self, lo)} must be >= 0 and below claims.{hi} = "
                    f"{getattr(self, hi)}"
                )
        if self.shoulder_bootstrap_samples < 2 or self.md_min_changed < 1 or self.min_snapshots < 2:
            raise UserError(
                "claims.shoulder_bootstrap_samples and claims.min_snapshots must be >= 2, "
                "claims.md_min_changed >= 1"
            )


def _near(a: float, b: float) -> bool:
    return abs(a - b) < 1e-6


def _label(phi, sigma=None) -> str:
    return f"phi={phi:g}" if sigma is None else f"phi={phi:g} sigma={sigma:g}"


def _grid_text(values) -> str:
    return ", ".join(f"{v:g}" for v in sorted(set(values))) or "none"


def _phi_missing(row: Row, phi: float, grid) -> Row | None:
    """The not-resolved row when phi is not simulated, else None."""
    phis = {p for p, _ in grid}
    if any(_near(phi, p) for p in phis):
        return None
    return unresolved(
        row, INPUT_MISSING, f"phi = {phi:g} is not on the grid (simulated phi: {_grid_text(phis)})"
    )


def _sigmas(grid, phi, sigma_min=-math.inf) -> list[float]:
    return sorted(s for p, s in grid if _near(p, phi) and s >= sigma_min - 1e-9)


def _usable(inp: Inputs, cfg: Settings):
    """Why a per-state file cannot give a force-space statistic ('' when it can): its run jammed
    (no steady state), or it has fewer than min_snapshots snapshots (errors over snapshots are
    then themselves uncertain by more than 1/sqrt(2 (min_snapshots - 1)))."""
    jammed = inp.jammed()

    def check(key, ds) -> str:
        if key in jammed:
            return "run jammed"
        n = int(ds.attrs.get("n_snapshots", cfg.min_snapshots))
        return f"{n} snapshot(s) < {cfg.min_snapshots}" if n < cfg.min_snapshots else ""

    return check


def _per_state(files: dict, grid, phi, sigma_min, kind: str, row: Row, check=None):
    """The files of phi at stresses >= sigma_min that pass `check` (key, dataset) -> reason, or a
    not-resolved row naming what is missing."""
    if (missing := _phi_missing(row, phi, grid)) is not None:
        return None, missing
    sigmas = _sigmas(grid, phi, sigma_min)
    if not sigmas:
        return None, unresolved(
            row,
            INPUT_MISSING,
            f"no stress >= {sigma_min:g} at phi = {phi:g} "
            f"(simulated sigma: {_grid_text(_sigmas(grid, phi))})",
        )
    absent = [s for s in sigmas if state_key(phi, s) not in files]
    got, excluded, few = [], [], 0
    for s in sigmas:
        if state_key(phi, s) not in files:
            continue
        ds = files[state_key(phi, s)][0]
        why = check(state_key(phi, s), ds) if check else ""
        if why:
            excluded.append(f"sigma={s:g} excluded ({why})")
            few += "snapshot" in why
        else:
            got.append((s, ds))
    notes = ([f"no {kind} file for sigma {_grid_text(absent)}"] if absent else []) + excluded
    if not got:
        cause = ERROR_TOO_LARGE if few and few == len(excluded) and not absent else INPUT_MISSING
        reason = f"no usable {kind} file for {_label(phi)} at sigma {_grid_text(sigmas)}"
        return None, unresolved(row, cause, "; ".join([reason, *notes]))
    return (got, "; ".join(notes)), None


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
        f"{_label(p)}: " + (f"beta {b:.3g} ± {e:.2g}" if ok[k] else f"excluded ({why.get(k, 'no beta')})")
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
        got, missing = _per_state(files, grid, phi, cfg.dst_sigma_min, "PDF", row)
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
                used.append((sigma, float(d), float(e), vals))
        if not used:
            unresolved(row, INPUT_MISSING, f"no usable PDF at {_label(phi)}, {window}: {'; '.join(excluded)}")
            continue
        value, error = st.mean_with_error([u[1] for u in used], [u[2] for u in used])
        listing = "; ".join(
            f"sigma={s:g}: S {v[0]:.3g} ± {v[1]:.2g}, K {v[2]:.3g} ± {v[3]:.2g}, d {d:.3g} ± {e:.2g}"
            for s, d, e, v in used
        )
        if excluded:
            listing += "; excluded " + ", ".join(excluded)
        tested(row, value, error, cfg.n_sigmas, listing)
    return rows


# --------------------------------------------------------------------------- (c)


def _finite_curve(ds, name) -> bool:
    return bool(np.all(np.isfinite(ds[name].values)))


def claim_c(inp: Inputs, cfg: Settings) -> list[Row]:
    row = Row(
        "c",
        "c1",
        f"real-space N_c(s) indistinguishable between phi = {cfg.phi_cst:g} and {cfg.phi_dst:g}",
        "largest over common stresses of max_s |N_c/N (phi_cst) - N_c/N (phi_dst)| (clusters/*.nc "
        "n_clusters_real, errors over snapshots)",
        "1",
        "<",
        cfg.real_space_max_distance,
    )
    grid = inp.grid()
    for phi in (cfg.phi_cst, cfg.phi_dst):
        if _phi_missing(row, phi, grid) is not None:
            return [row]
    common = sorted(set(_sigmas(grid, cfg.phi_cst)) & set(_sigmas(grid, cfg.phi_dst)))
    labels, values, errors, skipped = [], [], [], []
    check = _usable(inp, cfg)
    for sigma in common:
        pair = [inp.clusters.get(state_key(phi, sigma)) for phi in (cfg.phi_cst, cfg.phi_dst)]
        if any(p is None for p in pair):
            skipped.append(f"sigma={sigma:g} (no clusters file)")
            continue
        (a, _), (b, _) = pair
        why = [
            w
            for phi, ds in zip((cfg.phi_cst, cfg.phi_dst), (a, b), strict=True)
            if (w := check(state_key(phi, sigma), ds))
        ]
        if why:
            skipped.append(f"sigma={sigma:g} ({'; '.join(why)})")
            continue
        if not (_finite_curve(a, "n_clusters_real") and _finite_curve(b, "n_clusters_real")):
            skipped.append(f"sigma={sigma:g} (no snapshots)")
            continue
        if a.sizes["s_real"] != b.sizes["s_real"] or not np.allclose(a["s_real"], b["s_real"]):
            skipped.append(f"sigma={sigma:g} (different s grids)")
            continue
        na, nb = float(a.attrs["N"]), float(b.attrs["N"])
        d, e, _ = st.curve_distance(
            a["n_clusters_real"] / na,
            a["n_clusters_real_err"] / na,
            b["n_clusters_real"] / nb,
            b["n_clusters_real_err"] / nb,
        )
        labels.append(f"sigma={sigma:g}")
        values.append(d)
        errors.append(e)
    note = f"skipped {', '.join(skipped)}" if skipped else ""
    if not values:
        reason = f"no stress simulated at both phi = {cfg.phi_cst:g} and {cfg.phi_dst:g} with cluster curves"
        cause = ERROR_TOO_LARGE if skipped and all("snapshot" in x for x in skipped) else INPUT_MISSING
        return [unresolved(row, cause, f"{reason}. {note}".strip())]
    return [tested_all(row, labels, values, errors, cfg.n_sigmas, note)]


# --------------------------------------------------------------------------- (d)


def plateau_of(ds, cfg: Settings) -> dict:
    """The plateau of one clusters.nc's force-space N_c(s*) (statistics.plateau_length)."""
    return st.plateau_length(
        ds["s_force"].values,
        ds["n_clusters_force"].values,
        ds["dn_clusters_force_ds"].values,
        ds["n_clusters_force_err"].values,
        ds["dn_clusters_force_ds_err"].values,
        cfg.plateau_s_min,
        cfg.plateau_s_max,
        cfg.plateau_rate_fraction,
    )


def _plateaus(inp, cfg, phi, sigma_min, row):
    """[(sigma, plateau dict)] for phi at stresses >= sigma_min, notes, or a not-resolved row."""
    got, missing = _per_state(inp.clusters, inp.grid(), phi, sigma_min, "clusters", row, _usable(inp, cfg))
    if missing:
        return None, missing
    found, notes = [], [got[1]] if got[1] else []
    for sigma, ds in got[0]:
        if not _finite_curve(ds, "n_clusters_force"):
            notes.append(f"sigma={sigma:g}: no snapshots")
            continue
        grid = ds["s_force"].values
        if grid.min() > cfg.plateau_s_min or grid.max() < cfg.plateau_s_max:
            notes.append(f"sigma={sigma:g}: window clipped to the s* grid [{grid.min():g}, {grid.max():g}]")
        p = plateau_of(ds, cfg)
        if not math.isfinite(p["length"]):
            notes.append(f"sigma={sigma:g}: N_c(s*) not usable in the window")
            continue
        found.append((sigma, p))
    if not found:
        return None, unresolved(
            row, INPUT_MISSING, f"no usable force-space N_c at {_label(phi)}: {'; '.join(notes)}"
        )
    return (found, "; ".join(notes)), None


def _plateau_text(found) -> str:
    def where(p):
        return f" on [{p['start']:.3g}, {p['end']:.3g}]" if p["length"] > 0 else ""

    return "; ".join(f"sigma={s:g}: L {p['length']:.3g} ± {p['length_err']:.2g}{where(p)}" for s, p in found)


def claim_d(inp: Inputs, cfg: Settings) -> list[Row]:
    src = (
        f"clusters/*.nc n_clusters_force, dn_clusters_force_ds: length of the s* run in "
        f"[{cfg.plateau_s_min:g}, {cfg.plateau_s_max:g}] where -d ln N_c/ds* < {cfg.plateau_rate_fraction:g} "
        "x its window mean, between faster decays"
    )
    rows = [
        Row(
            "d",
            "d1",
            f"force-space N_c(s*) has a plateau at phi = {cfg.phi_dst:g}",
            f"plateau length L at the highest stress >= {cfg.dst_sigma_min:g} ({src})",
            HSTAR,
            ">",
            cfg.plateau_min_length,
        ),
        Row(
            "d",
            "d2",
            f"the plateau at phi = {cfg.phi_dst:g} grows with the stress",
            "slope dL / d ln sigma of the weighted line through L(sigma) at phi_dst",
            HSTAR,
            ">",
            0.0,
        ),
        Row(
            "d",
            "d3",
            f"no plateau at phi = {cfg.phi_cst:g}",
            "L at every stress of phi_cst",
            HSTAR,
            "<",
            cfg.plateau_min_length,
        ),
    ]
    got, missing = _plateaus(inp, cfg, cfg.phi_dst, cfg.dst_sigma_min, rows[0])
    if not missing:
        sigma, p = got[0][-1]
        tested(
            rows[0],
            p["length"],
            p["length_err"],
            cfg.n_sigmas,
            "; ".join(x for x in (f"decided by sigma={sigma:g}", _plateau_text(got[0]), got[1]) if x),
        )
    got, missing = _plateaus(inp, cfg, cfg.phi_dst, -math.inf, rows[1])
    if not missing:
        found = got[0]
        if len(found) < 2:
            unresolved(
                rows[1],
                INPUT_MISSING,
                f"needs >= 2 stresses at {_label(cfg.phi_dst)}, has {_plateau_text(found)}. {got[1]}".strip(),
            )
        else:
            line = st.weighted_line(
                [math.log(s) for s, _ in found],
                [p["length"] for _, p in found],
                [p["length_err"] for _, p in found],
            )
            note = "; ".join(x for x in (_plateau_text(found), got[1]) if x)
            tested(rows[1], line["slope"], line["slope_err"], cfg.n_sigmas, note)
    got, missing = _plateaus(inp, cfg, cfg.phi_cst, -math.inf, rows[2])
    if not missing:
        found = got[0]
        tested_all(
            rows[2],
            [f"sigma={s:g}" for s, _ in found],
            [p["length"] for _, p in found],
            [p["length_err"] for _, p in found],
            cfg.n_sigmas,
            got[1],
        )
    return rows


# --------------------------------------------------------------------------- (e)


def shoulder_of(ds, cfg: Settings) -> dict:
    """Model-free shoulder of one potential.nc (statistics.shoulder_excess) on its fit range."""
    return st.shoulder_excess(
        ds["h"].values,
        ds["V"].values,
        ds["V_err"].values,
        float(ds.attrs["fit_h_min"]),
        float(ds.attrs["fit_h_max"]),
        (cfg.shoulder_h_min, cfg.shoulder_h_max),
        cfg.shoulder_bootstrap_samples,
        cfg.shoulder_seed,
    )


def _amplitude(ds) -> str:
    """The Gaussian amplitude A of the LJ + Gaussian fit, shown beside the model-free excess, with
    the model the potential stage chose (the well only when the bump is not significant)."""
    k = [str(p) for p in ds["parameter"].values].index("A")
    full = "full_fit_parameters" if "full_fit_parameters" in ds else "fit_parameters"
    a, e = float(ds[full].values[k]), float(ds[f"{full}_err"].values[k])
    model = ds.attrs.get("fit_model", "lj_gauss")
    status = ds.attrs.get("fit_status", "ok")
    chosen = "well only, bump not significant" if model == "lj" else "LJ + Gaussian"
    return f"fit A {a:.3g} ± {e:.2g} (model {chosen}, status {status})"


def claim_e(inp: Inputs, cfg: Settings) -> list[Row]:
    src = (
        f"inverse-variance mean over h* in [{cfg.shoulder_h_min:g}, {cfg.shoulder_h_max:g}] of V* - V_well, "
        "V_well the LJ well fitted outside the window (potential/*.nc V, V_err; parametric bootstrap)"
    )
    rows = [
        Row(
            "e",
            "e1",
            f"repulsive shoulder of V* near h* = 2 at phi = {cfg.phi_cst:g}",
            f"shoulder excess at every stress of phi_cst ({src})",
            "1",
            ">",
            cfg.shoulder_min_excess,
        ),
        Row(
            "e",
            "e2",
            f"the shoulder is suppressed at phi = {cfg.phi_dst:g} in the DST range",
            f"shoulder excess at every stress >= {cfg.dst_sigma_min:g} of phi_dst",
            "1",
            "<",
            cfg.shoulder_min_excess,
        ),
    ]
    for row, phi, sigma_min in ((rows[0], cfg.phi_cst, -math.inf), (rows[1], cfg.phi_dst, cfg.dst_sigma_min)):
        got, missing = _per_state(
            inp.potentials, inp.grid(), phi, sigma_min, "potential", row, _usable(inp, cfg)
        )
        if missing:
            continue
        labels, values, errors, notes = [], [], [], [got[1]] if got[1] else []
        for sigma, ds in got[0]:
            sh = shoulder_of(ds, cfg)
            if not math.isfinite(sh["excess"]):
                notes.append(
                    f"sigma={sigma:g}: V* has {sh['n_window']} bins in the window, {sh['n_fit']} outside"
                )
                continue
            labels.append(f"sigma={sigma:g}")
            values.append(sh["excess"])
            errors.append(sh["excess_err"])
            notes.append(f"sigma={sigma:g}: {_amplitude(ds)}")
        if not values:
            unresolved(row, INPUT_MISSING, f"no usable V* at {_label(phi)}: {'; '.join(notes)}")
        else:
            tested_all(row, labels, values, errors, cfg.n_sigmas, "; ".join(notes))
    return rows


# --------------------------------------------------------------------------- (f)


def _c2(ds) -> tuple[float, float, str]:
    """(c2, error, '') of one potential.nc, or (NaN, NaN, why) when its fit or low-q fit is not
    usable (UNUSABLE); an `unresolved` c2 (|c2| below its error) is a measurement and is kept."""
    for attr in ("fit_status", "lowq_status"):
        status = str(ds.attrs.get(attr, "ok"))
        if status in UNUSABLE:
            reason = ds.attrs.get(f"{attr}_reason", "")
            return math.nan, math.nan, f"{attr} {status}" + (f" ({reason})" if reason else "")
    powers = [int(p) for p in ds["power"].values]
    if 2 not in powers:
        return math.nan, math.nan, "no power 2"
    k = powers.index(2)
    c2, err = float(ds["lowq_coefficients"].values[k]), float(ds["lowq_coefficients_err"].values[k])
    return c2, err, "" if math.isfinite(c2) else "c2 not finite"


def _c2_series(inp, cfg, phi, row):
    got, missing = _per_state(inp.potentials, inp.grid(), phi, -math.inf, "potential", row, _usable(inp, cfg))
    if missing:
        return None, missing
    series, bad = {}, [got[1]] if got[1] else []
    for sigma, ds in got[0]:
        c2, err, why = _c2(ds)
        if why:
            bad.append(f"sigma={sigma:g}: {why}")
        else:
            series[sigma] = (c2, err)
    return (series, bad), None


def claim_f(inp: Inputs, cfg: Settings) -> list[Row]:
    src = "potential/*.nc lowq_coefficients[power=2] and _err"
    units = f"({HSTAR})^4"
    rows = [
        Row(
            "f",
            "f1",
            f"the q^2 coefficient is lower at phi = {cfg.phi_dst:g} than at {cfg.phi_cst:g}",
            f"c2(phi_dst) - c2(phi_cst) at every common stress ({src})",
            units,
            "<",
            0.0,
        ),
        Row(
            "f",
            "f2",
            f"c2 falls with the stress at phi = {cfg.phi_dst:g}",
            "slope d c2 / d ln sigma of the weighted line through c2(sigma) at phi_dst",
            units,
            "<",
            0.0,
        ),
        Row(
            "f",
            "f3",
            f"c2 is flat in the stress at phi = {cfg.phi_cst:g}",
            "relative slope (d c2 / d ln sigma) / |mean c2| at phi_cst",
            "1",
            "|x| <",
            cfg.c2_flat_max,
        ),
    ]
    sides = {}
    for phi in (cfg.phi_dst, cfg.phi_cst):  # a scratch row carries a side's missing-input reason
        sides[phi] = _c2_series(inp, cfg, phi, dataclasses.replace(rows[0]))

    def text(series):
        return "; ".join(f"sigma={s:g}: c2 {c:.3g} ± {e:.2g}" for s, (c, e) in sorted(series.items()))

    def give_up(row, missing, bad):
        if missing is not None:
            return unresolved(row, missing.cause, missing.note)
        return unresolved(row, FIT_NOT_OK, "; ".join(bad))

    (dst, dst_missing), (cst, cst_missing) = sides[cfg.phi_dst], sides[cfg.phi_cst]
    # f1: every common stress
    if dst_missing or cst_missing:
        give_up(rows[0], dst_missing or cst_missing, [])
    else:
        common = sorted(set(dst[0]) & set(cst[0]))
        if not common:
            reasons = dst[1] + cst[1] or ["no stress with c2 at both packing fractions"]
            give_up(rows[0], None, reasons)
        else:
            tested_all(
                rows[0],
                [f"sigma={s:g}" for s in common],
                [dst[0][s][0] - cst[0][s][0] for s in common],
                [math.hypot(dst[0][s][1], cst[0][s][1]) for s in common],
                cfg.n_sigmas,
                "; ".join(dst[1] + cst[1]),
            )
    # f2, f3: trends in ln sigma
    for row, (got, missing), phi in (
        (rows[1], sides[cfg.phi_dst], cfg.phi_dst),
        (rows[2], sides[cfg.phi_cst], cfg.phi_cst),
    ):
        if missing:
            give_up(row, missing, [])
            continue
        series, bad = got
        if len(series) < 2:
            cause = FIT_NOT_OK if bad else INPUT_MISSING
            unresolved(
                row,
                cause,
                f"needs c2 at >= 2 stresses of {_label(phi)}: {text(series) or 'none'}; " + "; ".join(bad),
            )
            continue
        sig = sorted(series)
        line = st.weighted_line(np.log(sig), [series[s][0] for s in sig], [series[s][1] for s in sig])
        note = "; ".join([text(series), *bad])
        if row.part == "f2":
            tested(row, line["slope"], line["slope_err"], cfg.n_sigmas, note)
        else:
            tested(row, *st.relative_slope(line), cfg.n_sigmas, note)
    return rows


# --------------------------------------------------------------------------- (g)


def _md_pick(inp: Inputs, phi: float):
    at = sorted((k, v) for k, v in inp.md_states.items() if _near(k[0], phi))
    return at


def claim_g(inp: Inputs, cfg: Settings) -> list[Row]:
    row = Row(
        "g",
        "g1",
        f"the MD state diagrams of the phi = {cfg.phi_dst:g} and {cfg.phi_cst:g} potentials differ",
        "number of common (density, T) points whose cluster-state label differs (md/*/state.nc label); "
        "bounds: points with an unsettled label (slower anneal changed it, or the S(q) pre-peak within "
        "n_sigmas errors of the threshold) counted as uncertain",
        "points",
        ">=",
        cfg.md_min_changed,
    )
    dst, cst = _md_pick(inp, cfg.phi_dst), _md_pick(inp, cfg.phi_cst)
    have = _grid_text(k[0] for k in inp.md_states)
    for phi, at in ((cfg.phi_dst, dst), (cfg.phi_cst, cst)):
        if not at:
            return [
                unresolved(
                    row, INPUT_MISSING, f"no MD state diagram of a phi = {phi:g} potential (have phi: {have})"
                )
            ]
    # the same stress on both sides when possible (the paper compares potentials at one stress)
    pairs = [(a, b) for a in dst for b in cst if _near(a[0][1], b[0][1])] or [(dst[-1], cst[-1])]
    ((ka, (a, pa)), (kb, (b, pb))) = pairs[-1]
    fits = [
        f"{_label(*k)}: potential fit {ds.attrs.get('potential_fit_status', 'ok')} "
        f"({ds.attrs.get('potential_fit_model', 'lj_gauss')})"
        for k, ds in ((ka, a), (kb, b))
    ]
    jammed = [_label(*k) for k in (ka, kb) if k in inp.jammed()]
    if jammed:
        reason = f"the potential of {' and '.join(jammed)} comes from a jammed run (no steady state)"
        return [unresolved(row, INPUT_MISSING, reason)]
    if any(str(ds.attrs.get("potential_fit_status", "ok")) in UNUSABLE for ds in (a, b)):
        reason = "the MD runs simulate a potential whose fit is not usable: " + "; ".join(fits)
        return [unresolved(row, FIT_NOT_OK, reason)]
    dens = sorted(
        {round(float(x), 9) for x in a["density"].values} & {round(float(x), 9) for x in b["density"].values}
    )
    temps = sorted(
        {round(float(x), 9) for x in a["temperature"].values}
        & {round(float(x), 9) for x in b["temperature"].values}
    )
    if not dens or not temps:
        return [unresolved(row, INPUT_MISSING, f"{pa} and {pb} share no (density, T) point")]

    def grid(ds, name):
        return ds[name].sel(density=dens, temperature=temps, method="nearest").values

    def fragile(ds):
        return st.fragile_labels(
            grid(ds, "label"),
            grid(ds, "label_slow_anneal"),
            grid(ds, "s_q_peak"),
            grid(ds, "s_q_peak_err"),
            float(ds.attrs["classifier_s_q_threshold"]),
            cfg.n_sigmas,
        )

    res = st.label_changes(grid(a, "label"), grid(b, "label"), fragile(a), fragile(b))
    names = a["label"].attrs.get("flag_meanings", "non_clustered clustered percolated").split()
    values = [int(v) for v in a["label"].attrs.get("flag_values", range(len(names)))]
    name = dict(zip(values, names, strict=False))
    la, lb = grid(a, "label"), grid(b, "label")
    changed = [
        f"(rho={dens[i]:g}, T={temps[j]:g}): {name.get(int(la[i, j]), la[i, j])} -> "
        f"{name.get(int(lb[i, j]), lb[i, j])}"
        for i, j in zip(*np.nonzero(res["changed"]), strict=True)
    ]
    note = (
        f"{_label(*ka)} vs {_label(*kb)} on {len(dens)} x {len(temps)} points; changed: "
        f"{'; '.join(changed) or 'none'}; anneal check: {_label(*ka)} {a.attrs.get('anneal_check', '-')}, "
        f"{_label(*kb)} {b.attrs.get('anneal_check', '-')}; " + "; ".join(fits)
    )
    return [bounded(row, res["n_changed"], res["lower"], res["upper"], note)]


CLAIMS = {"a": claim_a, "b": claim_b, "c": claim_c, "d": claim_d, "e": claim_e, "f": claim_f, "g": claim_g}


def statements(cfg: Settings) -> dict:
    """Each claim in a line, with the configured packing fractions."""
    c, d, p = f"{cfg.phi_cst:g}", f"{cfg.phi_dst:g}", f"{cfg.phi_pdf_cst:g}"
    return {
        "a": "thickening steepens with phi; beta >= 1 only above phi_C; "
        f"phi_C against the paper's {cfg.paper_phi_c:g}",
        "b": f"strain-rate PDFs near Gaussian at phi = {p}, markedly non-Gaussian at {d} in the DST range",
        "c": f"real-space N_c(s) indistinguishable between phi = {c} and {d}",
        "d": f"force-space N_c(s*) has a plateau at {d} that grows with the stress, none at {c}",
        "e": f"a repulsive shoulder of V* near h* = 2 at {c}, suppressed at {d}",
        "f": f"the q^2 coefficient is lower at {d} and falls with the stress there, flat at {c}",
        "g": f"the MD state diagrams of the phi = {d} and {c} potentials differ",
    }


def evaluate(inp: Inputs, cfg: Settings) -> list[Row]:
    """Every claim's rows, in order."""
    return [row for claim in CLAIMS.values() for row in claim(inp, cfg)]
