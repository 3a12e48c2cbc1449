"""Which state points a claim uses: matching phi and sigma on the grid, and the not-resolved row
naming a state point, file or usable run that is missing (nothing falls back to a neighbour)."""

from __future__ import annotations

import math

from forcespace.claims.inputs import Inputs, state_key
from forcespace.claims.settings import Settings
from forcespace.claims.verdict import ERROR_TOO_LARGE, INPUT_MISSING, Row, unresolved


def near(a: float, b: float) -> bool:
    """Whether two state-point coordinates (phi dimensionless, or sigma in sigma0) are one, to 1e-6."""
    return abs(a - b) < 1e-6


def label(phi, sigma=None) -> str:
    """A state point as text, "phi=0.8 sigma=2" (phi dimensionless, sigma in sigma0)."""
    return f"phi={phi:g}" if sigma is None else f"phi={phi:g} sigma={sigma:g}"


def grid_text(values) -> str:
    """The distinct values, sorted, as comma-separated text ("none" when there are none)."""
    return ", ".join(f"{v:g}" for v in sorted(set(values))) or "none"


def phi_missing(row: Row, phi: float, grid) -> Row | None:
    """The not-resolved row when phi is not simulated, else None. phi dimensionless; `grid` the simulated
    (phi, sigma) pairs, sigma in sigma0."""
    phis = {p for p, _ in grid}
    if any(near(phi, p) for p in phis):
        return None
    return unresolved(
        row, INPUT_MISSING, f"phi = {phi:g} is not on the grid (simulated phi: {grid_text(phis)})"
    )


def sigmas_at(grid, phi, sigma_min=-math.inf) -> list[float]:
    """The simulated stresses (sigma0) at phi (dimensionless) of the (phi, sigma) `grid`, sorted, those >=
    sigma_min."""
    return sorted(s for p, s in grid if near(p, phi) and s >= sigma_min - 1e-9)


def usable(inp: Inputs, cfg: Settings):
    """Why a per-state file cannot give a force-space statistic ('' when it can): its run jammed
    (no steady state), or it has fewer than min_snapshots snapshots (errors over snapshots are
    then themselves uncertain by more than 1/sqrt(2 (min_snapshots - 1))). The per-state files as
    docs/contracts.md "clusters.nc" and "potential.nc" give them (attribute n_snapshots)."""
    jammed = inp.jammed()

    def check(key, ds) -> str:
        if key in jammed:
            return "run jammed"
        n = int(ds.attrs.get("n_snapshots", cfg.min_snapshots))
        return f"{n} snapshot(s) < {cfg.min_snapshots}" if n < cfg.min_snapshots else ""

    return check


def per_state(files: dict, grid, phi, sigma_min, kind: str, row: Row, check=None):
    """The files of phi at stresses >= sigma_min that pass `check` (key, dataset) -> reason, or a
    not-resolved row naming what is missing. Returns (([(sigma in sigma0, entry)], notes), None) or
    (None, the row); an entry is the dataset of `files` (docs/contracts.md "clusters.nc", "potential.nc"),
    or for the PDFs the state's index in shear_rate_pdf.nc."""
    if (missing := phi_missing(row, phi, grid)) is not None:
        return None, missing
    sigmas = sigmas_at(grid, phi, sigma_min)
    if not sigmas:
        return None, unresolved(
            row,
            INPUT_MISSING,
            f"no stress >= {sigma_min:g} at phi = {phi:g} "
            f"(simulated sigma: {grid_text(sigmas_at(grid, phi))})",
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
    notes = ([f"no {kind} file for sigma {grid_text(absent)}"] if absent else []) + excluded
    if not got:
        cause = ERROR_TOO_LARGE if few and few == len(excluded) and not absent else INPUT_MISSING
        reason = f"no usable {kind} file for {label(phi)} at sigma {grid_text(sigmas)}"
        return None, unresolved(row, cause, "; ".join([reason, *notes]))
    return (got, "; ".join(notes)), None
