"""Claim (g): the MD state diagrams of the two potentials differ (md/*/state.nc; docs/claims.md)."""

from __future__ import annotations

import numpy as np

from forcespace.claims import statistics as st
from forcespace.claims.inputs import Inputs
from forcespace.claims.settings import UNUSABLE, Settings
from forcespace.claims.states import grid_text, label, near
from forcespace.claims.verdict import (
    FIT_NOT_OK,
    INPUT_MISSING,
    Row,
    bounded,
    unresolved,
)
from forcespace.potential.model import MODEL

# --------------------------------------------------------------------------- (g)


def _md_pick(inp: Inputs, phi: float) -> list:
    """[((phi, sigma), (state.nc dataset, path))] of the potentials at phi, by stress."""
    return sorted((k, v) for k, v in inp.md_states.items() if near(k[0], phi))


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
    ((ka, (a, pa)), (kb, (b, pb))) = pairs[-1]
    fits = [
        f"{label(*k)}: potential fit {ds.attrs.get('potential_fit_status', 'ok')} "
        f"({ds.attrs.get('potential_fit_model', MODEL.full)})"
        for k, ds in ((ka, a), (kb, b))
    ]
    jammed = [label(*k) for k in (ka, kb) if k in inp.jammed()]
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
        f"{label(*ka)} vs {label(*kb)} on {len(dens)} x {len(temps)} points; changed: "
        f"{'; '.join(changed) or 'none'}; anneal check: {label(*ka)} {a.attrs.get('anneal_check', '-')}, "
        f"{label(*kb)} {b.attrs.get('anneal_check', '-')}; " + "; ".join(fits)
    )
    return [bounded(row, res["n_changed"], res["lower"], res["upper"], note)]
