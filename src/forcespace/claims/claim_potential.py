"""Claims (e) and (f): the shoulder of V* near h* = 2, the q^2 coefficient of its transform
(potential/*.nc; docs/claims.md)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from forcespace.claims import statistics as st
from forcespace.claims.inputs import Inputs
from forcespace.claims.settings import UNUSABLE, Settings
from forcespace.claims.states import label, per_state, usable
from forcespace.claims.verdict import (
    FIT_NOT_OK,
    INPUT_MISSING,
    Row,
    tested,
    tested_all,
    unresolved,
)
from forcespace.potential.model import MODEL
from forcespace.units import HEIGHT_UNIT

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
    model = ds.attrs.get("fit_model", MODEL.full)
    status = ds.attrs.get("fit_status", "ok")
    chosen = "well only, bump not significant" if model == MODEL.well else "LJ + Gaussian"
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
        got, missing = per_state(
            inp.potentials, inp.grid(), phi, sigma_min, "potential", row, usable(inp, cfg)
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
            unresolved(row, INPUT_MISSING, f"no usable V* at {label(phi)}: {'; '.join(notes)}")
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
    got, missing = per_state(inp.potentials, inp.grid(), phi, -math.inf, "potential", row, usable(inp, cfg))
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
    units = f"({HEIGHT_UNIT})^4"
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
                f"needs c2 at >= 2 stresses of {label(phi)}: {text(series) or 'none'}; " + "; ".join(bad),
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
