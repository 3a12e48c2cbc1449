"""Claims (c) and (d): real-space N_c(s) between the packing fractions, the plateau of force-space
N_c(s*) (clusters/*.nc; docs/claims.md)."""

from __future__ import annotations

import math

import numpy as np

from forcespace.claims import statistics as st
from forcespace.claims.inputs import Inputs, state_key
from forcespace.claims.settings import Settings
from forcespace.claims.states import label, per_state, phi_missing, sigmas_at, usable
from forcespace.claims.verdict import (
    ERROR_TOO_LARGE,
    INPUT_MISSING,
    Row,
    tested,
    tested_all,
    unresolved,
)
from forcespace.units import HEIGHT_UNIT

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
        if phi_missing(row, phi, grid) is not None:
            return [row]
    common = sorted(set(sigmas_at(grid, cfg.phi_cst)) & set(sigmas_at(grid, cfg.phi_dst)))
    labels, values, errors, skipped = [], [], [], []
    check = usable(inp, cfg)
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
    got, missing = per_state(inp.clusters, inp.grid(), phi, sigma_min, "clusters", row, usable(inp, cfg))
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
            row, INPUT_MISSING, f"no usable force-space N_c at {label(phi)}: {'; '.join(notes)}"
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
            HEIGHT_UNIT,
            ">",
            cfg.plateau_min_length,
        ),
        Row(
            "d",
            "d2",
            f"the plateau at phi = {cfg.phi_dst:g} grows with the stress",
            "slope dL / d ln sigma of the weighted line through L(sigma) at phi_dst",
            HEIGHT_UNIT,
            ">",
            0.0,
        ),
        Row(
            "d",
            "d3",
            f"no plateau at phi = {cfg.phi_cst:g}",
            "L at every stress of phi_cst",
            HEIGHT_UNIT,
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
                f"needs >= 2 stresses at {label(cfg.phi_dst)}, has {_plateau_text(found)}. {got[1]}".strip(),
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
