"""Claims (c) and (d): real-space N_c(s) between the packing fractions against the density's
geometric shift, force-space N_c(s*) between them, and the plateau of force-space N_c(s*) with its
hump: present at phi_dst, moving with the stress, deeper than at phi_cst (clusters/*.nc;
docs/claims.md)."""

from __future__ import annotations

import math

import numpy as np

from forcespace.claims import curves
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

# --------------------------------------------------------------------------- per-snapshot curves

#: the spaces of clusters.nc: (grid, unit of s)
SPACES = {"real": ("s_real", "a"), "force": ("s_force", HEIGHT_UNIT)}


def snapshot_curves(ds, space: str, width=None):
    """Per-snapshot N_c(s)/n (S, G) of one clusters.nc and, with a smoothing width, N_c and dN_c/ds.

    From the ragged `mst_length_{space}` (docs/contracts.md); None when the file predates it.
    Returns (s, fractions, counts, derivatives); n is N (real space) or the snapshot's vertex count.
    s (G,) in a (real space) or h* (force space); fractions and counts (S, G) dimensionless; derivatives
    (S, G) in 1/a or 1/h*, None without a width (docs/contracts.md "clusters.nc")."""
    name = f"mst_length_{space}"
    if f"n_clusters_{space}_snapshot" in ds and name not in ds:  # held as curves (the study store)
        return _held_curves(ds, space, width)
    if name not in ds or f"{space}_edge_count" not in ds:
        return None
    s = ds[SPACES[space][0]].values.astype(float)
    edges = ds[f"{space}_edge_count"].values.astype(np.int64)
    offsets = np.concatenate([[0], np.cumsum(edges)])
    flat = ds[name].values.astype(float)
    lengths = [flat[offsets[k] : offsets[k + 1]] for k in range(len(edges))]
    n = [int(ds.attrs["N"])] * len(edges) if space == "real" else ds["n_points_force"].values.astype(int)
    counts, deriv = curves.count_curves(lengths, n, s, width)
    return s, counts / np.asarray(n, float)[:, None], counts, deriv


def _held_curves(ds, space: str, width):
    """`snapshot_curves` of a clusters.nc that holds its snapshots' curves on the grid instead of
    their MST lengths (`clusters.dataset.as_curves`): the derivative at the file's own smoothing."""
    s = ds[SPACES[space][0]].values.astype(float)
    counts = ds[f"n_clusters_{space}_snapshot"].values.astype(float)
    n = [int(ds.attrs["N"])] * len(counts) if space == "real" else ds["n_points_force"].values.astype(int)
    deriv = None
    if width is not None:
        if not math.isclose(width, float(ds.attrs[f"smoothing_{space}"])):
            raise ValueError(f"clusters.nc holds dN_c/ds at smoothing_{space} only, not at {width}")
        deriv = ds[f"dn_clusters_{space}_ds_snapshot"].values.astype(float)
    return s, counts / np.asarray(n, float)[:, None], counts, deriv


def _no_snapshot_curves(space):
    return f"clusters.nc has no per-snapshot MST lengths (mst_length_{space}); rerun the clusters stage"


# --------------------------------------------------------------------------- (c)


def dilation_distance(ds, phi_from: float, phi_to: float) -> float:
    """The real-space D that a uniform dilation from phi_from to phi_to would make (a): every length
    scaled by the mean spacing ratio sqrt(phi_from / phi_to) shifts the MST lengths by
    (1 - sqrt(phi_from / phi_to)) <L>, times (N - 1)/N as D is (`curves.curve_distance`). `ds` a
    clusters.nc (docs/contracts.md "clusters.nc"); phi_from, phi_to dimensionless."""
    n = int(ds.attrs["N"])
    if "mst_length_real" in ds:
        mean = float(ds["mst_length_real"].values.astype(float).mean())
    else:  # held as curves: the lengths' sums per snapshot (the same mean, to rounding)
        mean = float(ds["mst_length_real_sum"].values.sum() / ds["real_edge_count"].values.sum())
    return (1 - math.sqrt(phi_from / phi_to)) * mean * (n - 1) / n


def claim_c(inp: Inputs, cfg: Settings) -> list[Row]:
    """Claim (c)'s rows (docs/contracts.md "claims.nc"): c1 the real-space distance D in units of a uniform
    dilation's (dimensionless), c2 the force-space excess distance in h*, each at every common stress
    (sigma in sigma0)."""
    src = (
        "integral over s of |N_c/N (phi_cst) - N_c/N (phi_dst)| (the W1 distance of the MST length "
        "distributions) minus its noise floor, the same distance between the halves of one run "
        "(clusters/*.nc mst_length_{space}; block bootstrap over snapshots)"
    )
    rows = [
        Row(
            "c",
            "c1",
            f"real-space N_c(s) virtually identical at phi = {cfg.phi_cst:g} and {cfg.phi_dst:g}",
            f"real space, at every common stress: {src.format(space='real')}, in units of the D of a "
            "uniform dilation between the two, (1 - sqrt(phi_cst/phi_dst)) <L>",
            "1",
            "<",
            cfg.real_space_max_dilation,
        ),
        Row(
            "c",
            "c2",
            "force-space N_c(s*) differ between the two (the contrast of Figs. 6 and 7)",
            f"force space, at every common stress >= {cfg.dst_sigma_min:g}: {src.format(space='force')}",
            HEIGHT_UNIT,
            ">",
            cfg.force_space_min_excess,
        ),
    ]
    grid = inp.grid()
    for phi in (cfg.phi_cst, cfg.phi_dst):
        if (missing := phi_missing(rows[0], phi, grid)) is not None:
            unresolved(rows[1], missing.cause, missing.note)
            return rows
    common = sorted(set(sigmas_at(grid, cfg.phi_cst)) & set(sigmas_at(grid, cfg.phi_dst)))
    check = usable(inp, cfg)
    for row, space, sigma_min in ((rows[0], "real", -math.inf), (rows[1], "force", cfg.dst_sigma_min)):
        labels, values, errors, notes, skipped = [], [], [], [], []
        for sigma in [s for s in common if s >= sigma_min - 1e-9]:
            pair = [inp.clusters.get(state_key(phi, sigma)) for phi in (cfg.phi_cst, cfg.phi_dst)]
            if any(p is None for p in pair):
                skipped.append(f"sigma={sigma:g} (no clusters file)")
                continue
            why = [
                w
                for phi, (ds, _) in zip((cfg.phi_cst, cfg.phi_dst), pair, strict=True)
                if (w := check(state_key(phi, sigma), ds))
            ]
            if why:
                skipped.append(f"sigma={sigma:g} ({'; '.join(why)})")
                continue
            a, b = (snapshot_curves(ds, space) for ds, _ in pair)
            if a is None or b is None:
                skipped.append(f"sigma={sigma:g} ({_no_snapshot_curves(space)})")
                continue
            if a[0].shape != b[0].shape or not np.allclose(a[0], b[0]):
                skipped.append(f"sigma={sigma:g} (different s grids)")
                continue
            res = curves.distance_excess(
                a[1], b[1], a[0], cfg.bootstrap_block, cfg.bootstrap_samples, cfg.bootstrap_seed
            )
            labels.append(f"sigma={sigma:g}")
            floors = res["distance"] / res["floor"] if res["floor"] > 0 else math.inf
            text = (
                f"sigma={sigma:g}: D {res['distance']:.3g} ± {res['distance_err']:.2g} "
                f"({floors:.3g} floors of {res['floor']:.2g})"
            )
            if space == "real":  # in units of what the density change alone would do to the lengths
                dilation = dilation_distance(pair[0][0], cfg.phi_cst, cfg.phi_dst)
                values.append(res["excess"] / dilation)
                errors.append(res["excess_err"] / dilation)
                text += f", excess {res['excess']:.3g} a, dilation D {dilation:.3g} a"
            else:
                values.append(res["excess"])
                errors.append(res["excess_err"])
            notes.append(text)
        note = "; ".join(notes + ([f"skipped {', '.join(skipped)}"] if skipped else []))
        if not values:
            reason = (
                f"no stress simulated at both phi = {cfg.phi_cst:g} and {cfg.phi_dst:g} with cluster curves"
            )
            few = skipped and all("snapshot(s) <" in x for x in skipped)
            unresolved(row, ERROR_TOO_LARGE if few else INPUT_MISSING, f"{reason}. {note}".strip())
        else:
            tested_all(row, labels, values, errors, cfg.n_sigmas, note)
    return rows


# --------------------------------------------------------------------------- (d)


def hump_of(ds, cfg: Settings) -> dict | None:
    """The hump of -d ln N_c/ds* of one clusters.nc (curves.rate_hump), None without per-snapshot
    lengths. `ds` a clusters.nc (docs/contracts.md "clusters.nc"); the dict's depths dimensionless, its
    positions (s_dip, s_h) in h*."""
    got = snapshot_curves(ds, "force", float(ds.attrs["smoothing_force"]))
    if got is None:
        return None
    s, _, counts, deriv = got
    return curves.rate_hump(
        s,
        counts,
        deriv,
        cfg.hump_s_min,
        cfg.hump_s_max,
        cfg.bootstrap_block,
        cfg.bootstrap_samples,
        cfg.bootstrap_seed,
        cfg.hump_tail_fraction,
    )


def _humps(inp, cfg, phi, sigma_min, row, cache):
    """[(sigma, hump dict)] for phi at stresses >= sigma_min, notes, or a not-resolved row."""
    got, missing = per_state(inp.clusters, inp.grid(), phi, sigma_min, "clusters", row, usable(inp, cfg))
    if missing:
        return None, missing
    found, notes = [], [got[1]] if got[1] else []
    for sigma, ds in got[0]:
        if (phi, sigma) not in cache:
            cache[phi, sigma] = hump_of(ds, cfg)
        p = cache[phi, sigma]
        if p is None:
            notes.append(f"sigma={sigma:g}: {_no_snapshot_curves('force')}")
            continue
        if not math.isfinite(p["depth"]):
            notes.append(f"sigma={sigma:g}: N_c(s*) not usable in the window")
            continue
        found.append((sigma, p))
    if not found:
        return None, unresolved(
            row, INPUT_MISSING, f"no usable force-space N_c at {label(phi)}: {'; '.join(notes)}"
        )
    return (found, "; ".join(notes)), None


def _hump_text(found) -> str:
    def where(p):
        if not math.isfinite(p["s_h"]):
            return ""
        end = " (the window's end)" if p["s_h"] >= p["s_end"] - 1e-9 else ""
        return f", hump at s_h {p['s_h']:.3g} ± {p['s_h_err']:.2g}{end} after the dip at {p['s_dip']:.3g}"

    return "; ".join(
        f"sigma={s:g}: depth {p['depth']:.3g} ± {p['depth_err']:.2g}{where(p)} "
        f"(window to s* {p['s_end']:.3g})"
        for s, p in found
    )


def _direction(line, n_sigmas) -> str:
    """Which way the hump moves with the stress, as measured."""
    slope, err = line["slope"], line["slope_err"]
    way = "larger" if slope > 0 else "smaller"
    within = f" (within {n_sigmas:g} errors of no shift)" if abs(slope) < n_sigmas * err else ""
    return f"s_h moves to {way} s* with the stress: {slope:+.3g} ± {err:.2g} {HEIGHT_UNIT} per e-fold{within}"


def claim_d(inp: Inputs, cfg: Settings) -> list[Row]:
    """Claim (d)'s rows (docs/contracts.md "claims.nc"): d1 and d3 relative dip depths (dimensionless), d2
    the slope d s_h / d ln sigma of the hump position in h*."""
    src = (
        f"clusters/*.nc mst_length_force: relative depth of the deepest dip of -d ln N_c/ds* (of the "
        f"mean over snapshots) before the hump, on s* in [{cfg.hump_s_min:g}, {cfg.hump_s_max:g}] up to "
        f"<N_c> = max(2, {cfg.hump_tail_fraction:g} n); error the larger of a block bootstrap over "
        "snapshots and the two halves of the run"
    )
    rows = [
        Row(
            "d",
            "d1",
            f"a hump after the plateau of N_c(s*) at phi = {cfg.phi_dst:g} in the DST range",
            f"dip depth at the highest stress >= {cfg.dst_sigma_min:g} ({src})",
            "1",
            ">",
            cfg.hump_min_depth,
        ),
        Row(
            "d",
            "d2",
            f"the hump at phi = {cfg.phi_dst:g} goes on decreasing in s* for larger stresses",
            "slope d s_h / d ln sigma of the weighted line through the hump position s_h(sigma) at every "
            "stress of phi_dst where a hump is measured (its dip above hump_min_contrast by n_sigmas errors, "
            "not gated by hump_min_depth)",
            HEIGHT_UNIT,
            "<",
            -cfg.hump_min_shift,
        ),
        Row(
            "d",
            "d3",
            f"no hump at phi = {cfg.phi_cst:g} (at most the paper's 'small plateau'): the plateau at "
            f"{cfg.phi_dst:g} is deeper",
            f"paired depth(phi_dst, sigma) - depth(phi_cst, sigma) at every common stress >= "
            f"{cfg.dst_sigma_min:g} ({src}; in quadrature)",
            "1",
            ">",
            cfg.hump_min_contrast,
        ),
    ]
    cache = {}
    got, missing = _humps(inp, cfg, cfg.phi_dst, cfg.dst_sigma_min, rows[0], cache)
    if not missing:
        sigma, p = got[0][-1]
        note = "; ".join(x for x in (f"decided by sigma={sigma:g}", _hump_text(got[0]), got[1]) if x)
        tested(rows[0], p["depth"], p["depth_err"], cfg.n_sigmas, note)
    got, missing = _humps(inp, cfg, cfg.phi_dst, -math.inf, rows[1], cache)
    if not missing:
        # a hump has a position only after a dip deeper than structureless points make by noise
        # (hump_min_contrast), however far below hump_min_depth
        floor = cfg.hump_min_contrast
        found = [
            (s, p)
            for s, p in got[0]
            if p["depth"] - cfg.n_sigmas * p["depth_err"] > floor
            and math.isfinite(p["s_h"])
            and p["s_h_err"] > 0
        ]
        note = "; ".join(x for x in (_hump_text(got[0]), got[1]) if x)
        if len(found) < 2:
            unresolved(
                rows[1],
                INPUT_MISSING,
                f"needs a measured hump (a dip above {floor:g} by {cfg.n_sigmas:g} errors, s_h with an "
                f"error) at >= 2 stresses of {label(cfg.phi_dst)}: {note}",
            )
        else:
            line = st.weighted_line(
                [math.log(s) for s, _ in found],
                [p["s_h"] for _, p in found],
                [p["s_h_err"] for _, p in found],
            )
            used = "stresses " + ", ".join(f"{s:g}" for s, _ in found)
            tested(
                rows[1],
                line["slope"],
                line["slope_err"],
                cfg.n_sigmas,
                f"{_direction(line, cfg.n_sigmas)} ({used}); {note}",
            )
    got_dst, missing = _humps(inp, cfg, cfg.phi_dst, cfg.dst_sigma_min, rows[2], cache)
    if not missing:
        got_cst, missing = _humps(inp, cfg, cfg.phi_cst, cfg.dst_sigma_min, rows[2], cache)
    if not missing:
        cst = {round(s, 6): p for s, p in got_cst[0]}
        pairs = [(s, p, cst[round(s, 6)]) for s, p in got_dst[0] if round(s, 6) in cst]
        text = "; ".join(
            x
            for x in (
                f"{label(cfg.phi_dst)}: {_hump_text(got_dst[0])}",
                f"{label(cfg.phi_cst)}: {_hump_text(got_cst[0])}",
                got_dst[1],
                got_cst[1],
            )
            if x
        )
        if not pairs:
            unresolved(
                rows[2], INPUT_MISSING, f"no common stress >= {cfg.dst_sigma_min:g} with a usable N_c: {text}"
            )
        else:
            tested_all(
                rows[2],
                [f"sigma={s:g}" for s, _, _ in pairs],
                [a["depth"] - b["depth"] for _, a, b in pairs],
                [math.hypot(a["depth_err"], b["depth_err"]) for _, a, b in pairs],
                cfg.n_sigmas,
                text,
            )
    return rows
