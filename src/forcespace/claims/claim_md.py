"""Claim (g): the MD state diagrams of the two potentials differ (md/*/seed*/state.nc, every seed
replica; docs/claims.md)."""

from __future__ import annotations

import math

import numpy as np

from forcespace.claims import statistics as st
from forcespace.claims.inputs import Inputs
from forcespace.claims.settings import UNUSABLE, Settings
from forcespace.claims.states import grid_text, label, near
from forcespace.claims.verdict import (
    FIT_NOT_OK,
    INPUT_MISSING,
    Row,
    tested,
    unresolved,
)
from forcespace.md.dataset import LABELS
from forcespace.potential.model import MODEL

#: state.nc label of a run that its statistics do not decide
MARGINAL = next(k for k, v in LABELS.items() if v == "marginal")

# --------------------------------------------------------------------------- (g)


def _md_pick(inp: Inputs, phi: float) -> list:
    """[((phi, sigma), [(state.nc dataset, path) per seed])] of the potentials at phi, by stress."""
    return sorted((k, v) for k, v in inp.md_states.items() if near(k[0], phi))


def clustering_temperatures(ds) -> dict:
    """{density: T_cl} of one state.nc: where the S(q) pre-peak falls through the classifier's
    threshold on heating (statistics.clustering_temperature; NaN outside the grid).

    The labels do not enter: a marginal point (a statistic within n_sigmas block errors of its
    threshold) enters with its pre-peak like any other, and lies next to the crossing; the error of
    T_cl is the spread between seed replicas. `ds` a state.nc (docs/contracts.md "state.nc"); T_cl in
    eps_well, the densities in 1/h*^2 (docs/physics.md "Force-space MD")."""
    temps = ds["temperature"].values.astype(float)
    thr = float(ds.attrs["classifier_s_q_threshold"])
    return {
        round(float(rho), 9): st.clustering_temperature(temps, ds["s_q_peak"].values[i], thr)
        for i, rho in enumerate(ds["density"].values)
    }


def _tcl(replicas) -> dict:
    """{density: (mean T_cl, standard error between seeds, seeds with a T_cl)}."""
    per_seed = [clustering_temperatures(ds) for ds, _ in replicas]
    densities = sorted(set().union(*per_seed))
    return {rho: st.replica_mean([t.get(rho, math.nan) for t in per_seed]) for rho in densities}


def _label_note(a, b) -> str:
    """The (density, T) points whose label differs between the first seeds of the two diagrams."""
    dens = sorted(
        {round(float(x), 9) for x in a["density"].values} & {round(float(x), 9) for x in b["density"].values}
    )
    temps = sorted(
        {round(float(x), 9) for x in a["temperature"].values}
        & {round(float(x), 9) for x in b["temperature"].values}
    )
    if not dens or not temps:
        return "no common (density, T) point"
    la = a["label"].sel(density=dens, temperature=temps, method="nearest").values
    lb = b["label"].sel(density=dens, temperature=temps, method="nearest").values
    changed = [f"(rho={dens[i]:g}, T={temps[j]:g})" for i, j in zip(*np.nonzero(la != lb), strict=True)]
    return f"labels differ at {len(changed)} of {la.size} points: {', '.join(changed) or 'none'}"


def _marginal_note(key, replicas) -> str:
    """How many of a potential's labels (over its seeds) are marginal, and where (first seed)."""
    labels = np.stack([ds["label"].values for ds, _ in replicas])
    first = replicas[0][0]
    where = [
        f"(rho={float(first['density'].values[i]):g}, T={float(first['temperature'].values[j]):g})"
        for i, j in zip(*np.nonzero(labels[0] == MARGINAL), strict=True)
    ]
    text = f"{label(*key)}: {int(np.sum(labels == MARGINAL))} of {labels.size} labels marginal"
    return text + (f" ({', '.join(where)} in the first seed)" if where else "")


def claim_g(inp: Inputs, cfg: Settings) -> list[Row]:
    """Claim (g)'s row (docs/contracts.md "claims.nc"): the mean shift T_cl(phi_dst) - T_cl(phi_cst) over
    common densities, in eps_well, its error between seed replicas."""
    row = Row(
        "g",
        "g1",
        f"the clustering transition of the phi = {cfg.phi_dst:g} and {cfg.phi_cst:g} potentials happens at "
        "different temperatures",
        "mean over common densities of T_cl(phi_dst) - T_cl(phi_cst), T_cl where the S(q) pre-peak falls "
        "through the classifier threshold on heating (md/*/seed*/state.nc s_q_peak); error between seed "
        "replicas",
        "T",
        "|x| >",
        cfg.md_min_shift,
    )
    dst, cst = _md_pick(inp, cfg.phi_dst), _md_pick(inp, cfg.phi_cst)
    have = grid_text(k[0] for k in inp.md_states)
    for phi, at in ((cfg.phi_dst, dst), (cfg.phi_cst, cst)):
        if not at:
            return [
                unresolved(
                    row, INPUT_MISSING, f"no MD state diagram of a phi = {phi:g} potential (have phi: {have})"
                )
            ]
    # the same stress on both sides when possible (the paper compares potentials at one stress)
    pairs = [(a, b) for a in dst for b in cst if near(a[0][1], b[0][1])] or [(dst[-1], cst[-1])]
    ((ka, ra), (kb, rb)) = pairs[-1]
    fits = [
        f"{label(*k)}: potential fit {reps[0][0].attrs.get('potential_fit_status', 'ok')} "
        f"({reps[0][0].attrs.get('potential_fit_model', MODEL.full)}), {len(reps)} seed(s)"
        for k, reps in ((ka, ra), (kb, rb))
    ]
    jammed = [label(*k) for k in (ka, kb) if k in inp.jammed()]
    if jammed:
        reason = f"the potential of {' and '.join(jammed)} comes from a jammed run (no steady state)"
        return [unresolved(row, INPUT_MISSING, reason)]
    if any(str(ds.attrs.get("potential_fit_status", "ok")) in UNUSABLE for ds, _ in ra + rb):
        reason = "the MD runs simulate a potential whose fit is not usable: " + "; ".join(fits)
        return [unresolved(row, FIT_NOT_OK, reason)]
    ta, tb = _tcl(ra), _tcl(rb)
    common = [
        rho for rho in sorted(set(ta) & set(tb)) if math.isfinite(ta[rho][0]) and math.isfinite(tb[rho][0])
    ]
    listing = "; ".join(
        f"rho={rho:g}: T_cl {ta[rho][0]:.3g} ± {ta[rho][1]:.2g} ({ta[rho][2]} seeds) vs "
        f"{tb[rho][0]:.3g} ± {tb[rho][1]:.2g} ({tb[rho][2]} seeds)"
        for rho in sorted(set(ta) & set(tb))
    )
    marginal = [_marginal_note(k, reps) for k, reps in ((ka, ra), (kb, rb))]
    marginal[-1] += " (T_cl reads the pre-peaks, not the labels)"
    note = "; ".join(
        [f"{label(*ka)} vs {label(*kb)}", listing, _label_note(ra[0][0], rb[0][0]), *marginal, *fits]
    )
    if not common:
        return [unresolved(row, INPUT_MISSING, f"no density with T_cl inside both temperature grids: {note}")]
    shifts = [ta[rho][0] - tb[rho][0] for rho in common]
    errors = [math.hypot(ta[rho][1], tb[rho][1]) for rho in common]
    value = float(np.mean(shifts))
    error = math.sqrt(sum(e**2 for e in errors)) / len(errors)
    if not math.isfinite(error):
        few = [f"{label(*k)} ({len(reps)})" for k, reps in ((ka, ra), (kb, rb)) if len(reps) < 2]
        lacking = ", ".join(few) or "a density with T_cl in fewer than two seeds"
        note = f"one seed: no error between replicas for {lacking}; config md.seeds needs two or more. {note}"
    return [tested(row, value, error, cfg.n_sigmas, note)]
