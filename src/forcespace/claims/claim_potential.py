"""Claims (e) and (f): the shoulder of V* near h* = 2, the q^2 coefficient of its transform
(potential/*.nc; docs/claims.md)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from forcespace.claims import statistics as st
from forcespace.claims.claim_clusters import snapshot_curves
from forcespace.claims.inputs import Inputs
from forcespace.claims.settings import L_BIN_RULE, UNUSABLE, Settings
from forcespace.claims.states import label, per_state, usable
from forcespace.claims.verdict import (
    FIT_NOT_OK,
    INPUT_MISSING,
    Row,
    tested,
    tested_all,
    unresolved,
)
from forcespace.potential.coarse import NULL_MODEL
from forcespace.potential.lbin import l_bin_rule, plateau_start_with_error
from forcespace.potential.model import MODEL

# --------------------------------------------------------------------------- (e)


def shoulder_window(l_bin: float, cfg: Settings) -> tuple[float, float]:
    """The shoulder window (h*) of a potential coarse-grained at l_bin (h*): [shoulder_x_min,
    shoulder_x_max] l_bin. The coarse-grained points' structure scales with l_bin (the hole below
    it, the first shell just above it, the paper's shoulder at 2 h* = 1.8 l_bin in the second)."""
    return cfg.shoulder_x_min * l_bin, cfg.shoulder_x_max * l_bin


def shoulder_of(ds, cfg: Settings) -> tuple[float, float, str]:
    """(mean of V* - V*_null over the shoulder window, its error, '') of one potential.nc, or NaNs
    and why (statistics.window_mean; no null model in a file that predates it, or one of the
    unmatched null model of statistics version 2). `ds` a potential.nc (docs/contracts.md "potential.nc");
    V* - V*_null is dimensionless (V* = -ln g*)."""
    if "V_excess" not in ds or "V_excess_err" not in ds:
        return math.nan, math.nan, "potential.nc has no null model (V_excess); rerun the potential stage"
    if ds.attrs.get("null_model") != NULL_MODEL:
        return math.nan, math.nan, "potential.nc's null model is not matched on the kept count; rerun it"
    value, err, n = st.window_mean(
        ds["h"].values, ds["V_excess"].values, ds["V_excess_err"].values,
        *shoulder_window(float(ds.attrs["l_bin"]), cfg),
    )  # fmt: skip
    return value, err, "" if n else "no bin of V* - V*_null in the window"


#: the largest ratio between the rule's l_bin and the potentials' l_bin the claims decide at: the
#: rule's spread over the states (0.19-0.23 h* on the default run) is well inside it, the paper's
#: 1.1 against a rule of 0.2 far outside
L_BIN_FACTOR = 1.5


def l_bin_of_rule(inp: Inputs, cfg: Settings) -> dict:
    """The l_bin rule (`potential.lbin`) on the clusters files: {"l_bin": the median plateau bottom
    s_dip over the usable states with a plateau, "err": its bootstrap error, "n": states used,
    "start", "end": the median plateau start and end over them (the admissible range), "why": ''
    or why there is no value}. From the clusters files (docs/contracts.md "clusters.nc"); l_bin, err, start
    and end in h*."""
    out = {"l_bin": math.nan, "err": math.nan, "n": 0, "start": math.nan, "end": math.nan, "why": ""}
    if not inp.clusters:
        return out | {"why": "no clusters files"}
    ok = usable(inp, cfg)
    found = []
    for key, (ds, _) in sorted(inp.clusters.items()):
        if ok(key, ds):  # a jammed run or too few snapshots
            continue
        got = snapshot_curves(ds, "force", float(ds.attrs["smoothing_force"]))
        if got is None:
            continue
        s, _, counts, deriv = got
        window = (cfg.hump_s_min, cfg.hump_s_max)
        boot = (cfg.bootstrap_block, cfg.bootstrap_samples, cfg.bootstrap_seed)
        found.append(plateau_start_with_error(s, counts, deriv, *window, *boot))
    if not found:
        return out | {"why": "no usable clusters file with per-snapshot MST lengths"}
    dips, depths = [f["s_dip"] for f in found], [f["depth"] for f in found]
    rule, n, err = l_bin_rule(dips, depths, cfg.hump_min_depth, [f["s_dip_boot"] for f in found])
    if not n:
        return out | {"why": f"no state with a plateau of N_c(s*) (valley depth >= {cfg.hump_min_depth:g})"}
    kept = [f for f in found if math.isfinite(f["s_dip"]) and f["depth"] >= cfg.hump_min_depth]
    return out | {
        "l_bin": rule,
        "err": err,
        "n": n,
        "start": float(np.median([f["s_start"] for f in kept])),
        "end": float(np.median([f["s_end"] for f in kept])),
    }


def decided_l_bin(inp: Inputs, cfg: Settings) -> tuple[Inputs, str, str]:
    """(inputs whose potentials are the ones claims e and f decide on, a note saying which, '' or
    why none). claims.l_bin a number: the potentials given at it (`read_inputs` chose them).
    'rule': the l_bin table's entry nearest in log to the rule's l_bin (`l_bin_of_rule`); none within
    a factor L_BIN_FACTOR, no rule value: why, naming the l_bin to add. The potentials as docs/contracts.md
    "potential.nc" gives them; l_bin in h*."""
    rule = l_bin_of_rule(inp, cfg)
    if math.isfinite(rule["l_bin"]):
        said = (
            f"l_bin rule: plateau bottom of N_c(s*) at s* = {rule['l_bin']:.3g} ± {rule['err']:.2g} h* "
            f"(median over {rule['n']} states with a plateau; plateau from {rule['start']:.3g} to "
            f"{rule['end']:.3g} h*); the paper's l_bin 1.1"
        )
    else:
        said = f"l_bin rule: {rule['why']}"
    if cfg.l_bin != L_BIN_RULE:
        return inp, f"{said}; decided at the fixed l_bin = {cfg.l_bin:g} (claims.l_bin)", ""
    if not math.isfinite(rule["l_bin"]):
        return inp, said, said
    table = inp.potentials_by_lbin
    if not table and inp.potentials:  # inputs built around one group
        table = {float(next(iter(inp.potentials.values()))[0].attrs["l_bin"]): inp.potentials}
    if not table:
        return inp, said, f"{said}; no potential files"
    entry = min(table, key=lambda lb: abs(math.log(lb / rule["l_bin"])))
    factor = max(entry, rule["l_bin"]) / min(entry, rule["l_bin"])
    if factor > L_BIN_FACTOR:
        have = ", ".join(f"{lb:g}" for lb in table)
        why = (
            f"{said}; the nearest potentials (l_bin = {entry:g}, of {have}) are a factor {factor:.3g} "
            f"> {L_BIN_FACTOR:g} away: add l_bin = {rule['l_bin']:.2g} to coarse.l_bin"
        )
        return inp, said, why
    at = dataclasses.replace(inp, potentials=table[entry])
    return at, f"{said}; decided at the table's nearest l_bin = {entry:g} (a factor {factor:.3g} away)", ""


def _with_rule(rows, rule):
    """Every row's note ends with the l_bin it was decided at and the rule's value."""
    for row in rows:
        row.note = f"{row.note}; {rule}" if row.note else rule
    return rows


def _shoulders(inp, cfg, phi, sigma_min, row):
    """({sigma: (excess, error)}, notes) at phi, or (None, the not-resolved row)."""
    got, missing = per_state(inp.potentials, inp.grid(), phi, sigma_min, "potential", row, usable(inp, cfg))
    if missing:
        return None, missing
    found, notes = {}, [got[1]] if got[1] else []
    for sigma, ds in got[0]:
        value, err, why = shoulder_of(ds, cfg)
        if why:
            notes.append(f"sigma={sigma:g}: {why}")
        else:
            found[sigma] = (value, err)
    if not found:
        return None, unresolved(row, INPUT_MISSING, f"no usable V* at {label(phi)}: {'; '.join(notes)}")
    return (found, notes), None


def claim_e(inp: Inputs, cfg: Settings) -> list[Row]:
    """Claim (e)'s rows (docs/contracts.md "claims.nc"): window means of V* - V*_null (dimensionless, V* =
    -ln g*), e1 their paired difference at every common stress, e2 their value at every stress of phi_cst."""
    window = f"h*/l_bin in [{cfg.shoulder_x_min:g}, {cfg.shoulder_x_max:g}]"
    src = (
        f"inverse-variance mean over {window} of V* - V*_null, V*_null of the data's kept count of "
        "uniform points at l_bin (potential/*.nc V_excess, paired bootstrap errors; bins taken as "
        "fully correlated)"
    )
    rows = [
        Row(
            "e",
            "e1",
            f"the shoulder near h* = 2 is present at phi = {cfg.phi_cst:g} and suppressed at {cfg.phi_dst:g}",
            f"paired [V* - V*_null](phi_cst) - [V* - V*_null](phi_dst) at every common stress >= "
            f"{cfg.dst_sigma_min:g} ({src})",
            "1",
            ">",
            cfg.shoulder_min_excess,
        ),
        Row(
            "e",
            "e2",
            f"a repulsive shoulder of V* near h* = 2 at phi = {cfg.phi_cst:g}, beyond its null model",
            f"V* - V*_null at every stress of phi_cst ({src})",
            "1",
            ">",
            cfg.shoulder_min_excess,
        ),
    ]
    inp, rule, refused = decided_l_bin(inp, cfg)
    if refused:
        return [unresolved(row, INPUT_MISSING, refused) for row in rows]
    cst, cst_missing = _shoulders(inp, cfg, cfg.phi_cst, -math.inf, dataclasses.replace(rows[1]))
    dst, dst_missing = _shoulders(inp, cfg, cfg.phi_dst, cfg.dst_sigma_min, dataclasses.replace(rows[0]))

    def text(phi, side):
        return "; ".join(f"{label(phi, s)}: {v:.3g} ± {e:.2g}" for s, (v, e) in sorted(side.items()))

    if cst_missing or dst_missing:
        m = cst_missing or dst_missing
        unresolved(rows[0], m.cause, m.note)
    else:
        common = sorted(set(cst[0]) & set(dst[0]))
        note = "; ".join([text(cfg.phi_cst, cst[0]), text(cfg.phi_dst, dst[0]), *cst[1], *dst[1]])
        if not common:
            unresolved(rows[0], INPUT_MISSING, f"no common stress >= {cfg.dst_sigma_min:g} with V*: {note}")
        else:
            tested_all(
                rows[0],
                [f"sigma={s:g}" for s in common],
                [cst[0][s][0] - dst[0][s][0] for s in common],
                [math.hypot(cst[0][s][1], dst[0][s][1]) for s in common],
                cfg.n_sigmas,
                note,
            )
    if cst_missing:
        unresolved(rows[1], cst_missing.cause, cst_missing.note)
    else:
        found = sorted(cst[0].items())
        tested_all(
            rows[1],
            [f"sigma={s:g}" for s, _ in found],
            [v for _, (v, _) in found],
            [e for _, (_, e) in found],
            cfg.n_sigmas,
            "; ".join(cst[1]),
        )
    return _with_rule(rows, rule)


# --------------------------------------------------------------------------- (f)


def _c2(ds) -> tuple[float, float, str, str]:
    """(c2 of the LJ + Gaussian fit, total error, '', error text) of one potential.nc, or NaNs and
    why. The model is fixed (the paper's LJ + Gaussian, whether or not the bump is significant);
    the spread over model choices (the well alone, and the low-q ranges of `lowq_stability` when the
    chosen model is the full one) is a systematic error added in quadrature to the statistical one
    (statistics.with_systematic). An `unresolved` c2 (|c2| below its error) is a measurement."""
    status = str(ds.attrs.get("full_fit_status", ds.attrs.get("fit_status", "ok")))
    if status in UNUSABLE:
        reason = ds.attrs.get("full_fit_status_reason", ds.attrs.get("fit_status_reason", ""))
        return math.nan, math.nan, f"LJ + Gaussian fit {status}" + (f" ({reason})" if reason else ""), ""
    chosen = str(ds.attrs.get("fit_model", MODEL.full))
    powers = [int(p) for p in ds["power"].values]
    k2 = powers.index(2) if 2 in powers else None
    alternatives = []
    if "c2_model" in ds:
        models = [str(m) for m in ds["model"].values]
        c2 = float(ds["c2_model"].values[models.index(MODEL.full)])
        stat = float(ds["c2_model_err"].values[models.index(MODEL.full)])
        alternatives += [float(ds["c2_model"].values[i]) for i, m in enumerate(models) if m != MODEL.full]
    elif chosen == MODEL.full and k2 is not None:  # a file from before c2_model: the chosen fit's c2
        c2, stat = float(ds["lowq_coefficients"].values[k2]), float(ds["lowq_coefficients_err"].values[k2])
    else:
        return math.nan, math.nan, "no c2 of the LJ + Gaussian model (potential.nc predates c2_model)", ""
    if chosen == MODEL.full and k2 is not None and "lowq_stability" in ds:
        alternatives += [float(x) for x in ds["lowq_stability"].values[:, k2]]
    if not math.isfinite(c2):
        return math.nan, math.nan, "c2 not finite", ""
    sys, total = st.with_systematic(c2, stat, alternatives)
    return c2, total, "", f"stat {stat:.2g}, model spread {sys:.2g}"


def _c2_series(inp, cfg, phi, row):
    got, missing = per_state(inp.potentials, inp.grid(), phi, -math.inf, "potential", row, usable(inp, cfg))
    if missing:
        return None, missing
    series, bad = {}, [got[1]] if got[1] else []
    for sigma, ds in got[0]:
        c2, err, why, parts = _c2(ds)
        if why:
            bad.append(f"sigma={sigma:g}: {why}")
        else:
            series[sigma] = (c2, err, parts)
    return (series, bad), None


def claim_f(inp: Inputs, cfg: Settings) -> list[Row]:
    """Claim (f)'s rows (docs/contracts.md "claims.nc"): relative differences and relative slopes d c2 / d
    ln sigma / |mean c2| of the q^2 coefficient c2, all dimensionless."""
    src = "potential/*.nc c2_model[lj_gauss] (the LJ + Gaussian fit), error: fit covariance and model spread"
    rows = [
        Row(
            "f",
            "f1",
            f"the q^2 coefficient is lower at phi = {cfg.phi_dst:g} than at {cfg.phi_cst:g}",
            f"relative difference (c2(phi_dst) - c2(phi_cst)) / |c2(phi_cst)| at every common stress ({src})",
            "1",
            "<",
            -cfg.c2_relative_change,
        ),
        Row(
            "f",
            "f2",
            f"c2 falls with the stress at phi = {cfg.phi_dst:g}",
            "relative slope (d c2 / d ln sigma) / |mean c2| of the weighted line through c2(sigma) "
            "at phi_dst",
            "1",
            "<",
            -cfg.c2_relative_change,
        ),
        Row(
            "f",
            "f3",
            f"c2 is flat in the stress at phi = {cfg.phi_cst:g}",
            "relative slope (d c2 / d ln sigma) / |mean c2| at phi_cst",
            "1",
            "|x| <",
            cfg.c2_relative_change,
        ),
    ]
    inp, rule, refused = decided_l_bin(inp, cfg)
    if refused:
        return [unresolved(row, INPUT_MISSING, refused) for row in rows]
    sides = {}
    for phi in (cfg.phi_dst, cfg.phi_cst):  # a scratch row carries a side's missing-input reason
        sides[phi] = _c2_series(inp, cfg, phi, dataclasses.replace(rows[0]))

    def text(series):
        return "; ".join(
            f"sigma={s:g}: c2 {c:.3g} ± {e:.2g} ({p})" for s, (c, e, p) in sorted(series.items())
        )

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
                *zip(*(st.relative_difference(*dst[0][s][:2], *cst[0][s][:2]) for s in common), strict=True),
                cfg.n_sigmas,
                "; ".join(
                    [
                        f"{label(cfg.phi_dst)}: {text(dst[0])}",
                        f"{label(cfg.phi_cst)}: {text(cst[0])}",
                        *dst[1],
                        *cst[1],
                    ]
                ),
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
        tested(row, *st.relative_slope(line), cfg.n_sigmas, note)
    return _with_rule(rows, rule)
