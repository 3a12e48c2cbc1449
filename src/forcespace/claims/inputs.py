"""The workflow files the claims read, validated with the stages' own readers and grouped by state.

A file that is missing, unreadable or lacks a variable a claim needs is a ContractError naming the
file and the variable. A state point that is simply not on the grid is not an error here: the
claim that needs it comes out "not resolved" naming it (`forcespace.claims.paper`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr

from forcespace.clusters.dataset import read_clusters
from forcespace.errors import ContractError
from forcespace.md.dataset import read_md_state
from forcespace.potential.dataset import read_potential
from forcespace.rheology.dataset import read_flowcurve, read_meanfield, read_pdf
from forcespace.statepoint import DECIMALS, state_key


def _key_of(ds, path):
    for key in ("phi", "sigma"):
        if key not in ds.attrs:
            raise ContractError(path, None, f"global attribute {key!r} is missing")
    return state_key(ds.attrs["phi"], ds.attrs["sigma"])


def _unique_states(files) -> dict:
    """{(phi, sigma): (dataset, path)} of (dataset, path) pairs; two of one state are an error."""
    out = {}
    for ds, path in files:
        key = _key_of(ds, path)
        if key in out:
            raise ContractError(
                path, None, f"state point phi={key[0]:g}, sigma={key[1]:g} also in {out[key][1]}"
            )
        out[key] = (ds, str(path))
    return out


def by_state(paths, reader) -> dict:
    """{(phi, sigma): (dataset, path)} of per-state files; two files of one state are an error. Keys phi
    (dimensionless) and sigma (sigma0); each dataset as its file's contract gives it (docs/contracts.md
    "clusters.nc", "potential.nc")."""
    return _unique_states((reader(path), path) for path in paths)


def by_lbin(paths, reader) -> dict:
    """{l_bin: {(phi, sigma): (dataset, path)}} of potential files (attribute l_bin, rounded to
    DECIMALS), l_bins in the order of the files; two files of one state at one l_bin are an error. l_bin in
    h*, phi dimensionless, sigma in sigma0; the datasets as docs/contracts.md "potential.nc" gives them."""
    groups: dict = {}
    for path in paths:
        ds = reader(path)
        if "l_bin" not in ds.attrs:
            raise ContractError(path, None, "global attribute 'l_bin' is missing")
        groups.setdefault(round(float(ds.attrs["l_bin"]), DECIMALS), []).append((ds, path))
    return {l_bin: _unique_states(files) for l_bin, files in groups.items()}


def replicas_by_state(paths, reader) -> dict:
    """{(phi, sigma): [(dataset, path), ...]} of per-state files with seed replicas (attribute seed;
    two files of one state and one seed are an error). phi dimensionless, sigma in sigma0; the datasets as
    docs/contracts.md "state.nc" gives them."""
    out: dict = {}
    for path in paths:
        ds = reader(path)
        key = _key_of(ds, path)
        seed = ds.attrs.get("seed", 0)
        if any(d.attrs.get("seed", 0) == seed for d, _ in out.get(key, [])):
            raise ContractError(
                path, None, f"state point phi={key[0]:g}, sigma={key[1]:g} with seed {seed} given twice"
            )
        out.setdefault(key, []).append((ds, str(path)))
    return out


@dataclass
class Inputs:
    """Everything the claims read (None or empty where a file was not given)."""

    flowcurve: xr.Dataset | None = None
    meanfield: xr.Dataset | None = None
    pdf: xr.Dataset | None = None
    clusters: dict = field(default_factory=dict)
    potentials: dict = field(default_factory=dict)  # at the primary l_bin
    potentials_by_lbin: dict = field(default_factory=dict)  # l_bin -> {state: (dataset, path)}
    md_states: dict = field(default_factory=dict)  # state -> [(dataset, path)] per seed
    sources: dict = field(default_factory=dict)  # kind -> list of paths

    def grid(self) -> list[tuple[float, float]]:
        """The simulated state points: those of flowcurve.nc, else of every per-state file given."""
        if self.flowcurve is not None:
            pairs = zip(self.flowcurve["phi"].values, self.flowcurve["sigma"].values, strict=True)
            return sorted({state_key(p, s) for p, s in pairs})
        return sorted(set(self.clusters) | set(self.potentials))

    def summary(self) -> str:
        """What the statistics rest on, in a line: the grid, N, strain averaged and snapshots per run."""

        def span(values, fmt="{:g}"):
            lo, hi = min(values), max(values)
            return fmt.format(lo) if lo == hi else f"{fmt.format(lo)} to {fmt.format(hi)}"

        parts = []
        grid = self.grid()
        if grid:
            phis = ", ".join(f"{p:g}" for p in sorted({p for p, _ in grid}))
            sigmas = ", ".join(f"{s:g}" for s in sorted({s for _, s in grid}))
            parts.append(f"grid phi {phis} x sigma/sigma0 {sigmas}")
        if self.flowcurve is not None and "sampled_strain" in self.flowcurve:
            strain = [float(x) for x in self.flowcurve["sampled_strain"].values if np.isfinite(x)]
            if strain:
                parts.append(f"strain averaged per run {span(strain, '{:.3g}')}")
        files = [ds for ds, _ in self.clusters.values()]
        if n := [int(ds.attrs["N"]) for ds in files if "N" in ds.attrs]:
            parts.append(f"N = {span(n)}")
        if snaps := [int(ds.attrs["n_snapshots"]) for ds in files if "n_snapshots" in ds.attrs]:
            parts.append(f"snapshots per run {span(snaps)}")
        for (phi, sigma), reps in sorted(self.md_states.items()):
            ds = reps[0][0]
            shape = f"{ds.sizes['density']} densities x {ds.sizes['temperature']} temperatures"
            parts.append(f"MD phi={phi:g} sigma={sigma:g}: {shape}, {len(reps)} seed(s)")
        if len(self.potentials_by_lbin) > 1:
            parts.append("l_bin table " + ", ".join(f"{lb:g}" for lb in self.potentials_by_lbin))
        return "; ".join(parts) or "no inputs"

    def jammed(self) -> set:
        """State points whose run jammed (flowcurve.nc run_state, else its status bit 1): no steady
        state, so no force-space statistic of one."""
        if self.flowcurve is None:
            return set()
        fc = self.flowcurve
        flags = fc["run_state"].values == 1 if "run_state" in fc else (fc["status"].values & 1) > 0
        pairs = zip(fc["phi"].values, fc["sigma"].values, flags, strict=True)
        return {state_key(p, s) for p, s, j in pairs if j}


def read_inputs(
    flowcurve=None, meanfield=None, pdf=None, clusters=(), potentials=(), md_states=(), l_bin=None
) -> Inputs:
    """Read and validate every file given; a bad one raises ContractError naming it.

    Potentials are grouped by their l_bin; those at `l_bin` (default: the first file's) are the
    primary ones the claims decide on, the others form the l_bin table. MD state files of one
    state point with different seeds are replicas. The files as their contracts give them:
    docs/contracts.md "flowcurve.nc", "meanfield.nc", "shear_rate_pdf.nc", "clusters.nc", "potential.nc"
    and "state.nc"."""
    sources = {
        "flowcurve": [flowcurve],
        "meanfield": [meanfield],
        "shear_rate_pdf": [pdf],
        "clusters": list(clusters),
        "potential": list(potentials),
        "md_state": list(md_states),
    }
    for kind, paths in sources.items():
        for path in paths:
            if path is not None and not Path(path).exists():
                raise ContractError(path, None, f"{kind} file does not exist")
    groups = by_lbin(potentials, read_potential)
    if l_bin is None and groups:
        l_bin = next(iter(groups))  # the first file's
    primary = groups.get(round(float(l_bin), DECIMALS), {}) if l_bin is not None else {}
    if groups and not primary:
        have = ", ".join(f"{lb:g}" for lb in groups)
        raise ContractError(potentials[0], "l_bin", f"no potential file at l_bin = {l_bin:g} (have {have})")
    return Inputs(
        flowcurve=read_flowcurve(flowcurve) if flowcurve else None,
        meanfield=read_meanfield(meanfield) if meanfield else None,
        pdf=read_pdf(pdf) if pdf else None,
        clusters=by_state(clusters, read_clusters),
        potentials=primary,
        potentials_by_lbin=groups,
        md_states=replicas_by_state(md_states, read_md_state),
        sources={k: [str(p) for p in v if p is not None] for k, v in sources.items()},
    )
