"""Speed against error of the claim statistics (issue 12, item 3): CPU hours per resolved claim.

    python benchmarks/claims_cost.py [--study /work/study] [--measure PHI,SIGMA ...] [--other-n DIR]

Needs a claims study's files (`snakemake --configfile sweeps/claims.yaml` in the worktree --study:
results/sim, tiles, coarse, clusters, potential, rheology/meanfield.nc; its config.yaml merged with
sweeps/claims.yaml gives every stage option and the claims' thresholds), so `benchmarks/run_all.py`
skips it. Each claim statistic of docs/claims.md is recomputed with the library code the stages use
on subsets of a run:

- strain windows: the first 25 %, 50 %, 100 % of the post-transient strain (time series and
  snapshots up to that strain);
- snapshot interval: every 1st, 2nd, 4th snapshot of the whole run (every 1st, 2nd, 4th sample of
  the time series for claims a and b);
- N: runs of the same state points at another N (--other-n: sim.nc files made with the study's
  command line and another --n), against the study's runs over the same strain.

Time series, every run of the claims' packing fractions: `rheology.flowcurve.state_point_averages`
(eta_r, the input of claim a) and `rheology.pdf.shear_rate_distribution` (S, K -> d, claim b).
Snapshots, at the --measure state points: `clustering_cli.cluster_lengths` once per run, then
`clustering.mean_curves` per subset (N_c curves: claims c, d), and the potential stage (`python -m
forcespace potential` in-process with the study's options) on the subset of the snapshots of the
study's coarse.nc and tiles.nc (shoulder excess and c2: claims e, f). The other runs' snapshot
statistics are read from the study's clusters.nc and potential.nc (whole run); claim a's from its
meanfield.nc. The statistics and their errors are `forcespace.claims.statistics`.

From the windows, ln(error) against ln(strain) gives p in error ~ strain^-p (one slope, one
intercept per run). A part computed over several runs that are not all recomputed on subsets takes
p from its per-run statistic at the --measure state points (named in the table). The strain that
resolves a part is where value +- n_sigmas * error clears its threshold, each run's error
extrapolated as (strain / study strain)^-p with its value held; a part decided at every stress needs
every stress resolved. CPU hours = (that strain + the transient) x the CPU seconds per unit strain of
every run of the grid the part needs (the study's results/benchmarks/simulate/*.tsv cpu_time, else
sim.nc wall_seconds; a run not yet finished costs the mean of those that are).
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import io
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import xarray as xr
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from forcespace.claims import statistics as st  # noqa: E402
from forcespace.claims.claim_clusters import plateau_of  # noqa: E402
from forcespace.claims.claim_potential import shoulder_of  # noqa: E402
from forcespace.claims.inputs import read_meanfield  # noqa: E402
from forcespace.claims.settings import UNUSABLE, Settings  # noqa: E402
from forcespace.cli import main as forcespace_main  # noqa: E402
from forcespace.clusters.dataset import cluster_lengths, read_clusters  # noqa: E402
from forcespace.clusters.mst import mean_curves  # noqa: E402
from forcespace.potential.fit import read_potential  # noqa: E402
from forcespace.rheology.flowcurve import read_timeseries, sampled_series, state_point_averages  # noqa: E402
from forcespace.rheology.pdf import shear_rate_distribution  # noqa: E402
from forcespace.simulate.simfile import read_sim  # noqa: E402
from forcespace.tiling.tilesfile import read_tiles  # noqa: E402

HERE = Path(__file__).resolve().parent
#: (label, fraction of the post-transient strain, stride over snapshots and samples)
SUBSETS = (
    ("25 %", 0.25, 1),
    ("50 %", 0.5, 1),
    ("100 %", 1.0, 1),
    ("every 2nd", 1.0, 2),
    ("every 4th", 1.0, 4),
)
WINDOWS = ("25 %", "50 %", "100 %")
FULL = "100 %"


# --------------------------------------------------------------------------- configuration


def merged(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in over.items():
        out[k] = merged(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def load_config(study: Path) -> dict:
    cfg = yaml.safe_load((study / "config.yaml").read_text())
    return merged(cfg, yaml.safe_load((study / "sweeps" / "claims.yaml").read_text()))


def stage(argv) -> None:
    """`python -m forcespace ARGV` in-process, its output kept out of the tables."""
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = forcespace_main([str(a) for a in argv])
    if code:
        raise RuntimeError(f"forcespace {' '.join(map(str, argv))} failed ({code}): {buf.getvalue()[-500:]}")


def five(values):
    return ",".join("auto" if v is None else str(v) for v in values)


def potential_argv(cfg, coarse, tiles, out):
    pot, fit = cfg["potential"], cfg["potential"]["fit"]
    keys = ("eps", "s", "A", "h0", "w")
    return [
        "potential", coarse, "--tiles", tiles, "--dh", pot["dh"], "--h-max", pot["h_max"],
        "--bootstrap", pot["bootstrap_samples"], "--bootstrap-seed", pot["bootstrap_seed"],
        *(["--fit-h-min", fit["h_min"]] if fit["h_min"] is not None else []),
        "--fit-h-max", fit["h_max"],
        "--p0", five(fit["initial"][k] for k in keys),
        "--lower", five(fit["lower"][k] for k in keys),
        "--upper", five(fit["upper"][k] for k in keys),
        "--max-evaluations", fit["max_evaluations"], "--h0-starts", fit["h0_starts"],
        "--bump-delta-chi2-min", fit["bump_delta_chi2_min"], "--on-fit-failure", fit["on_failure"],
        "--q-max", pot["q_max"], "--n-q", pot["n_q"],
        *(["--cut", pot["fourier_cut"]] if pot["fourier_cut"] is not None else []),
        "--q-fit-max", pot["lowq_q_max"],
        "--q-fit-stability", ",".join(str(q) for q in pot["lowq_stability_q_max"]),
        "--out", out,
    ]  # fmt: skip


# --------------------------------------------------------------------------- runs


def key_of(phi, sigma) -> str:
    return f"phi{phi:g}_sigma{sigma:g}"


class Run:
    """One sim.nc with its tiles/coarse files (the study's, else made here) and its cost."""

    def __init__(self, sim: Path, results: Path | None, work: Path, cfg: dict):
        self.sim, self.work, self.cfg = sim, work, cfg
        with xr.open_dataset(sim) as ds:
            a = ds.attrs
            self.phi, self.sigma, self.N = float(a["phi"]), float(a["sigma"]), int(a["N"])
            self.jammed = bool(int(a.get("jammed", 0)))
            self.wall = float(a.get("wall_seconds", math.nan))
            self.strain_end = float(ds["strain"].values[-1])
        self.key = key_of(self.phi, self.sigma)
        self.tag = f"N{self.N}_{self.key}"
        self.results = results
        self.cpu = math.nan
        if results is not None:
            bench = results / "benchmarks" / "simulate" / f"{self.key}.tsv"
            if bench.exists():
                rows = bench.read_text().splitlines()
                head, vals = rows[0].split("\t"), rows[-1].split("\t")
                if "cpu_time" in head:
                    self.cpu = float(vals[head.index("cpu_time")])
        else:
            timing = sim.with_suffix(".cpu")
            words = timing.read_text().split() if timing.exists() else []
            if len(words) >= 2:  # `/usr/bin/time -f "%U %S %e"` of a run made for this benchmark
                self.cpu = float(words[0]) + float(words[1])
        seconds = self.cpu if math.isfinite(self.cpu) else self.wall
        self.cost_source = "cpu_time" if math.isfinite(self.cpu) else "wall_seconds"
        self.cost_per_strain = seconds / self.strain_end if self.strain_end > 0 else math.nan

    def _file(self, kind):
        if self.results is not None and (self.results / kind / f"{self.key}.nc").exists():
            return self.results / kind / f"{self.key}.nc"
        return None

    def tiles(self) -> Path:
        found = self._file("tiles")
        if found:
            return found
        out = self.work / "tiles" / f"{self.tag}.nc"
        if not out.exists():
            out.parent.mkdir(parents=True, exist_ok=True)
            frac = self.cfg["tiling"]["max_unplaced_force_fraction"]
            stage(["tile", self.sim, "--out", out, "--max-unplaced-force-fraction", frac])
        return out

    def coarse(self) -> Path:
        tiles = self.tiles()
        found = self._file("coarse") if tiles == self._file("tiles") else None
        if found:
            return found
        out = self.work / "coarse" / f"{self.tag}.nc"
        if not out.exists():
            out.parent.mkdir(parents=True, exist_ok=True)
            c = self.cfg["coarse"]
            stage(["coarse-grain", tiles, "--l-bin", c["l_bin"][0], "--seed", c["seed"], "--out", out])
        return out


def subset_snapshots(strains, transient, fraction, stride):
    """Snapshot indices up to transient + fraction x the post-transient strain, every stride-th."""
    strains = np.asarray(strains, float)
    cut = transient + fraction * (strains[-1] - transient) + 1e-9 if strains.size else 0.0
    return np.flatnonzero(strains <= cut)[::stride]


def subset_ragged(ds: xr.Dataset, keep) -> xr.Dataset:
    """The snapshots `keep` of a file with CF contiguous ragged arrays (every count variable)."""
    out = ds.isel(snapshot=keep)
    for name, var in ds.variables.items():
        dim = var.attrs.get("sample_dimension")
        if dim and var.dims == ("snapshot",):
            off = np.concatenate([[0], np.cumsum(ds[name].values)])
            idx = np.concatenate([np.arange(off[k], off[k + 1]) for k in keep] or [np.zeros(0, int)])
            out = out.isel({dim: idx})
    return out


# --------------------------------------------------------------------------- statistics of one run


def timeseries_stats(run: Run, cfg: dict, fraction: float, stride: int) -> dict:
    rh = cfg["rheology"]
    transient = float(rh["transient_strain"])
    ts = read_timeseries(run.sim)
    strain = ts["strain"].values
    cut = transient + fraction * (strain[-1] - transient) + 1e-9
    post = np.flatnonzero(strain > transient)
    keep = np.concatenate([np.flatnonzero(strain <= transient), post[strain[post] <= cut][::stride]])
    sub = ts.isel(sample=keep)
    out = {
        "strain": max(0.0, float(min(cut, strain[-1]) - transient)),
        "n_samples": int((sub["strain"] > transient).sum()),
    }
    avg = state_point_averages(
        sub, transient, int(rh["min_blocks"]), float(rh["block_tau_factor"]), rh["weighting"], str(run.sim)
    )
    gd, gde = avg["shear_rate"], avg["shear_rate_err"]
    out["eta_r"] = (run.sigma / gd, run.sigma * gde / gd**2)
    series = sampled_series(sub, transient, str(run.sim))
    edges = np.linspace(-rh["pdf_range"], rh["pdf_range"], rh["pdf_bins"] + 1)
    try:
        if rh["pdf_weighting"] == "time":
            raise ValueError("claims_cost follows the sample-weighted PDFs (pdf_weighting = sample)")
        p = shear_rate_distribution(
            series["shear_rate"],
            None,
            edges,
            rh["bootstrap_samples"],
            rh["bootstrap_seed"],
            rh["block_tau_factor"],
        )
        d, e = st.non_gaussianity(
            p["skewness"], p["skewness_err"], p["excess_kurtosis"], p["excess_kurtosis_err"]
        )
        out["d"] = (float(d), float(e))
    except ValueError:
        out["d"] = (math.nan, math.nan)
    return out


def snapshot_stats(run: Run, cfg: dict, settings: Settings, lengths, fraction, stride, label) -> dict:
    cl, transient = cfg["clusters"], float(cfg["simulate"]["transient_strain"])
    real, force, n_force, strains = lengths
    keep = subset_snapshots(strains, transient, fraction, stride)
    out = {"n_snapshots": int(keep.size)}
    if keep.size < 2:
        return out
    s_real = np.linspace(cl["s_real"]["min"], cl["s_real"]["max"], cl["s_real"]["count"])
    s_force = np.linspace(cl["s_force"]["min"], cl["s_force"]["max"], cl["s_force"]["count"])
    cr = mean_curves([real[k] for k in keep], [run.N] * keep.size, s_real, cl["smoothing_real"])
    out["nc_real"] = ((cr["n_clusters"] / run.N).tolist(), (cr["n_clusters_err"] / run.N).tolist())
    out["nc_err"] = (math.nan, float(np.nanmax(cr["n_clusters_err"])) / run.N)
    cf = mean_curves([force[k] for k in keep], n_force[keep], s_force, cl["smoothing_force"])
    p = st.plateau_length(
        s_force,
        cf["n_clusters"],
        cf["dn_ds"],
        cf["n_clusters_err"],
        cf["dn_ds_err"],
        settings.plateau_s_min,
        settings.plateau_s_max,
        settings.plateau_rate_fraction,
    )
    out["L"] = (p["length"], p["length_err"])
    # the potential stage on the subset of snapshots (coarse.nc and tiles.nc cut alike)
    tmp = run.work / "subsets" / run.tag / label.replace(" ", "").replace("%", "pc")
    tmp.mkdir(parents=True, exist_ok=True)
    for name, src in (("coarse.nc", run.coarse()), ("tiles.nc", run.tiles())):
        with xr.open_dataset(src) as ds:
            subset_ragged(ds.load(), keep).to_netcdf(tmp / name)
    stage(potential_argv(cfg, tmp / "coarse.nc", tmp / "tiles.nc", tmp / "potential.nc"))
    pot = read_potential(tmp / "potential.nc")
    out.update(potential_stats(pot, settings))
    pot.close()
    return out


def potential_stats(pot, settings: Settings) -> dict:
    """Shoulder excess (claim e) and c2 (claim f) of one potential.nc, as the claims take them."""
    out = {}
    sh = shoulder_of(pot, settings)
    out["excess"] = (sh["excess"], sh["excess_err"])
    statuses = [str(pot.attrs.get(a, "ok")) for a in ("fit_status", "lowq_status")]
    powers = [int(x) for x in pot["power"].values]
    if any(s in UNUSABLE for s in statuses) or 2 not in powers:
        out["c2"] = (math.nan, math.nan)
    else:
        k = powers.index(2)
        out["c2"] = (float(pot["lowq_coefficients"].values[k]), float(pot["lowq_coefficients_err"].values[k]))
    out["potential_status"] = statuses
    return out


def study_stats(run: Run, settings: Settings) -> dict:
    """The snapshot statistics of the whole run from the study's own clusters.nc and potential.nc."""
    out = {}
    clusters, potential = run._file("clusters"), run._file("potential")
    if clusters is not None:
        ds = read_clusters(clusters)
        out["n_snapshots"] = int(ds.attrs.get("n_snapshots", -1))
        y, e = ds["n_clusters_real"].values / run.N, ds["n_clusters_real_err"].values / run.N
        out["nc_real"] = (y.tolist(), e.tolist())
        out["nc_err"] = (math.nan, float(np.nanmax(e)) if np.any(np.isfinite(e)) else math.nan)
        p = plateau_of(ds, settings)
        out["L"] = (p["length"], p["length_err"])
        ds.close()
    if potential is not None:
        pot = read_potential(potential)
        out.update(potential_stats(pot, settings))
        pot.close()
    return out


def run_stats(run: Run, cfg: dict, settings: Settings, cache: Path, snapshots: str, subsets) -> dict:
    """{subset label: statistics} of one run, cached on the sim.nc's size and mtime.

    snapshots: "recompute" (every subset from the snapshots), "study" (the whole run from the
    study's clusters.nc and potential.nc, when they exist) or "" (time series only).
    """
    have = [bool(run._file(kind)) for kind in ("clusters", "potential")]
    info = run.sim.stat()
    stamp = f"{run.sim.resolve()}:{info.st_size}:{info.st_mtime}:{snapshots}:{have}"
    out, lengths = {}, None
    cache.mkdir(parents=True, exist_ok=True)
    for label, fraction, stride in subsets:
        digest = hashlib.sha1(f"{stamp}:{fraction}:{stride}".encode()).hexdigest()[:10]
        path = cache / f"{run.tag}_{digest}.json"
        if path.exists():
            out[label] = json.loads(path.read_text())
            continue
        if snapshots == "recompute" and not run.jammed and lengths is None:
            sim, tiles = read_sim(run.sim), read_tiles(run.tiles())
            real, force, n_force = cluster_lengths(sim, tiles, (str(run.sim), str(run.tiles())))
            lengths = (real, force, np.asarray(n_force), sim["snapshot_strain"].values)
        stats = timeseries_stats(run, cfg, fraction, stride)
        if lengths is not None:
            stats.update(snapshot_stats(run, cfg, settings, lengths, fraction, stride, label))
        elif snapshots == "study" and label == FULL and not run.jammed:
            stats.update(study_stats(run, settings))
        out[label] = stats
        path.write_text(json.dumps(stats))
    return out


# --------------------------------------------------------------------------- claim statistics


def near(a, b):
    return abs(a - b) < 1e-6


def wanted(phi, sigma, needs) -> bool:
    """Whether a run is one a part needs: needs = [(phi or None for any, lowest sigma)]."""
    return any((q is None or near(phi, q)) and sigma >= lo - 1e-9 for q, lo in needs)


def components(part: str, stats: dict, runs: dict, s: Settings, subset: str):
    """[(label, value, error)] of one claim part on one subset, and the runs it used.

    Parts decided at every stress give one component per stress; the others one component.
    """

    def at(phi, sigma_min=-math.inf):
        return sorted(
            (r.sigma, stats[k][subset])
            for k, r in runs.items()
            if near(r.phi, phi) and r.sigma >= sigma_min - 1e-9 and not r.jammed and subset in stats[k]
        )

    def finite(x):
        return x is not None and all(math.isfinite(v) for v in x)

    if part in ("b1", "b2"):
        phi = s.phi_pdf_cst if part == "b1" else s.phi_dst
        got = [(sg, v["d"]) for sg, v in at(phi, s.dst_sigma_min) if finite(v.get("d"))]
        if not got:
            return []
        m, e = st.mean_with_error([d for _, (d, _) in got], [e for _, (_, e) in got])
        return [(",".join(f"{sg:g}" for sg, _ in got), m, e)]
    if part == "c1":
        a, b = dict(at(s.phi_cst)), dict(at(s.phi_dst))
        out = []
        for sg in sorted(set(a) & set(b)):
            if "nc_real" in a[sg] and "nc_real" in b[sg]:
                (ya, ea), (yb, eb) = a[sg]["nc_real"], b[sg]["nc_real"]
                d, e, _ = st.curve_distance(ya, ea, yb, eb)
                out.append((f"{sg:g}", d, e))
        return out
    if part in ("d1", "d3", "e1", "e2"):
        phi = s.phi_dst if part in ("d1", "e2") else s.phi_cst
        lo = s.dst_sigma_min if part in ("d1", "e2") else -math.inf
        name = "L" if part[0] == "d" else "excess"
        got = [(f"{sg:g}", *v[name]) for sg, v in at(phi, lo) if finite(v.get(name))]
        return got[-1:] if part == "d1" else got
    if part in ("d2", "f2", "f3"):
        phi = s.phi_dst if part in ("d2", "f2") else s.phi_cst
        name = "L" if part == "d2" else "c2"
        got = [(sg, *v[name]) for sg, v in at(phi) if finite(v.get(name))]
        if len(got) < 2:
            return []
        line = st.weighted_line(np.log([g[0] for g in got]), [g[1] for g in got], [g[2] for g in got])
        value = st.relative_slope(line) if part == "f3" else (line["slope"], line["slope_err"])
        return [(",".join(f"{g[0]:g}" for g in got), *value)]
    if part == "f1":
        a = {sg: v["c2"] for sg, v in at(s.phi_cst) if finite(v.get("c2"))}
        b = {sg: v["c2"] for sg, v in at(s.phi_dst) if finite(v.get("c2"))}
        return [
            (f"{sg:g}", b[sg][0] - a[sg][0], math.hypot(a[sg][1], b[sg][1])) for sg in sorted(set(a) & set(b))
        ]
    raise ValueError(part)


def meanfield_parts(path: Path, s: Settings) -> dict:
    """Claim a's statistics from the study's meanfield.nc: {part: [(label, value, error)]}."""
    if not path.exists():
        return {}
    ds = read_meanfield(path)
    beta, err = ds["beta"].values.astype(float), ds["beta_err"].values.astype(float)
    ok = np.isfinite(beta) & np.isfinite(err)
    if "beta_status" in ds:
        ok &= np.array([str(v) not in UNUSABLE for v in ds["beta_status"].values])
    out = {}
    line = st.weighted_line(ds["phi_level"].values[ok], beta[ok], err[ok])
    out["a1"] = [("beta(phi)", line["slope"], line["slope_err"])]
    if str(ds.attrs["fit_status"]) not in UNUSABLE:
        c, ce = float(ds["phi_C"]), float(ds["phi_C_err"])
        o, oe = float(ds["phi_dst_onset"]), float(ds["phi_dst_onset_err"])
        out["a2"] = [("mean field", o - c, math.hypot(oe, ce))]
        out["a3"] = [("mean field", c - s.paper_phi_c, ce)]
    ds.close()
    return out


def parts(s: Settings):
    """(part, statistic, test, threshold, packing fractions and lowest stress of the runs it needs)."""
    inf = -math.inf
    every = [(None, inf)]  # claim a: every run of the grid
    return [
        ("a1", "d beta / d phi (meanfield.nc)", ">", 0.0, every),
        ("a2", "phi(beta = 1) - phi_C", "|x| <", s.phi_tolerance, every),
        ("a3", f"phi_C - {s.paper_phi_c:g}", "|x| <", s.phi_tolerance, every),
        (
            "b1",
            f"mean d, phi {s.phi_pdf_cst:g}, sigma >= {s.dst_sigma_min:g}",
            "<",
            s.gaussian_max,
            [(s.phi_pdf_cst, s.dst_sigma_min)],
        ),
        (
            "b2",
            f"mean d, phi {s.phi_dst:g}, sigma >= {s.dst_sigma_min:g}",
            ">",
            s.non_gaussian_min,
            [(s.phi_dst, s.dst_sigma_min)],
        ),
        (
            "c1",
            "max_s |dN_c/N| per common sigma",
            "<",
            s.real_space_max_distance,
            [(s.phi_cst, inf), (s.phi_dst, inf)],
        ),
        (
            "d1",
            f"plateau L, phi {s.phi_dst:g}, highest sigma",
            ">",
            s.plateau_min_length,
            [(s.phi_dst, s.dst_sigma_min)],
        ),
        ("d2", f"dL/d ln sigma, phi {s.phi_dst:g}", ">", 0.0, [(s.phi_dst, inf)]),
        ("d3", f"plateau L per sigma, phi {s.phi_cst:g}", "<", s.plateau_min_length, [(s.phi_cst, inf)]),
        (
            "e1",
            f"shoulder excess per sigma, phi {s.phi_cst:g}",
            ">",
            s.shoulder_min_excess,
            [(s.phi_cst, inf)],
        ),
        (
            "e2",
            f"shoulder excess per sigma >= {s.dst_sigma_min:g}, phi {s.phi_dst:g}",
            "<",
            s.shoulder_min_excess,
            [(s.phi_dst, s.dst_sigma_min)],
        ),
        ("f1", "c2(phi_dst) - c2(phi_cst) per common sigma", "<", 0.0, [(s.phi_cst, inf), (s.phi_dst, inf)]),
        ("f2", f"dc2/d ln sigma, phi {s.phi_dst:g}", "<", 0.0, [(s.phi_dst, inf)]),
        ("f3", f"relative dc2/d ln sigma, phi {s.phi_cst:g}", "|x| <", s.c2_flat_max, [(s.phi_cst, inf)]),
    ]


def pooled_exponent(series):
    """p and its error in error ~ strain^-p: least squares of ln error on ln strain with one
    intercept per component; series = [[(strain, error), ...] per component]."""
    xs, ys = [], []
    for pts in series:
        pts = [(t, e) for t, e in pts if t > 0 and e > 0 and math.isfinite(e)]
        if len(pts) < 2:
            continue
        x, y = np.log([t for t, _ in pts]), np.log([e for _, e in pts])
        xs.append(x - x.mean())
        ys.append(y - y.mean())
    if not xs:
        return math.nan, math.nan
    x, y = np.concatenate(xs), np.concatenate(ys)
    slope = float(np.sum(x * y) / np.sum(x * x))
    dof = x.size - 1 - len(xs)
    if dof < 1:
        return -slope, math.nan
    resid = y - slope * x
    return -slope, float(math.sqrt(np.sum(resid**2) / dof / np.sum(x * x)))


def resolved(value, error, test, threshold, k) -> bool:
    """Whether value +- k error lies wholly on one side of the threshold."""
    x = abs(value) if test == "|x| <" else value
    return bool(math.isfinite(x) and math.isfinite(error) and abs(x - threshold) > k * error)


def strain_to_resolve(value, error, test, threshold, k, strain, p):
    """Post-transient strain at which value +- k error (error ~ strain^-p) clears the threshold."""
    gap = abs(abs(value) - threshold) if test == "|x| <" else abs(value - threshold)
    if not (math.isfinite(value) and math.isfinite(error) and error > 0 and gap > 0 and p > 0):
        return math.nan
    return strain * (k * error / gap) ** (1 / p)


# --------------------------------------------------------------------------- tables


def fmt(x, digits=3):
    if x is None or not math.isfinite(x):
        return "-"
    x = x + 0.0  # no "-0"
    if x != 0 and (abs(x) >= 1e4 or abs(x) < 1e-3):
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}g}"


def pm(pair):
    return f"{fmt(pair[0])} ± {fmt(pair[1], 2)}" if pair and math.isfinite(pair[0]) else "-"


def table(head, rows):
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


MATCH = "same strain as other N"
MARK_START, MARK_END = "<!-- claims_cost tables -->", "<!-- /claims_cost tables -->"


def load_runs(folder: Path, results, work, cfg, phis) -> dict:
    found = {}
    for sim in sorted(folder.glob("phi*_sigma*.nc")) if folder.exists() else []:
        run = Run(sim, results, work, cfg)
        if phis is None or any(near(run.phi, p) for p in phis):
            found[run.key] = run
    return found


def cost_rows(groups):
    rows = []
    for grp in groups:
        for r in sorted(grp.values(), key=lambda r: (r.phi, r.sigma)):
            rows.append(
                [
                    f"{r.phi:g}",
                    f"{r.sigma:g}",
                    r.N,
                    fmt(r.strain_end),
                    r.cost_source,
                    fmt(r.cost_per_strain),
                    "jammed" if r.jammed else "",
                ]
            )
    return rows


def run_rows(groups):
    rows = []
    for runs, store in groups:
        for key in sorted(runs, key=lambda q: (runs[q].phi, runs[q].sigma)):
            run = runs[key]
            for label, v in store[key].items():
                if not isinstance(v, dict) or (run.jammed and label != FULL):
                    continue
                nc = v.get("nc_real")
                nc_err = float(np.nanmax(nc[1])) if nc else math.nan
                cpu = v["strain"] * run.cost_per_strain / 3600 if not run.jammed else math.nan
                rows.append(
                    [
                        f"{run.phi:g}",
                        f"{run.sigma:g}",
                        run.N,
                        label + (" (jammed)" if run.jammed else ""),
                        fmt(max(0.0, v["strain"])),
                        v.get("n_snapshots", "-"),
                        v["n_samples"],
                        fmt(cpu, 2),
                        pm(v["eta_r"]),
                        pm(v["d"]),
                        fmt(nc_err, 2),
                        pm(v.get("L")),
                        pm(v.get("excess")),
                        pm(v.get("c2")),
                    ]
                )
    return rows


def part_row(part, what, test, thr, needs, ctx):
    """One row of the CPU-hours table and its notes."""
    big, stats, other, other_stats, cfg, settings = (
        ctx[k] for k in ("big", "stats", "other", "other_stats", "cfg", "settings")
    )
    k, transient, strain_study = settings.n_sigmas, ctx["transient"], ctx["strain_study"]
    if part[0] == "a":  # from the study's meanfield.nc (whole runs): no subsets of its own
        comp = {label: [] for label, _, _ in SUBSETS} | {FULL: ctx["meanfield"].get(part, [])}
    else:
        comp = {label: components(part, stats, big, settings, label) for label, _, _ in SUBSETS}
    full = comp[FULL]
    need_runs = [r for r in ctx["all"].values() if wanted(r.phi, r.sigma, needs)]
    grid = [
        (p, sg) for p in cfg["simulate"]["phi"] for sg in cfg["simulate"]["sigma"] if wanted(p, sg, needs)
    ]
    present = f"{len(need_runs)} of {len(grid)}"
    if not full:
        return [part, what, f"{test} {thr:g}", "not measurable yet", *["-"] * 9, present], []
    fractions = {label: f for label, f, _ in SUBSETS}
    series = [
        [(fractions[w] * strain_study, c[2]) for w in WINDOWS for c in comp[w] if c[0] == lab]
        for lab, _, _ in full
    ]
    p, p_err = pooled_exponent(series)

    def ratio(a, b):
        r = [x[2] / y[2] for y in b for x in a if x[0] == y[0] and y[2] > 0 and math.isfinite(x[2])]
        return float(np.mean(r)) if r else math.nan

    notes = []
    stride2, stride4 = ratio(comp["every 2nd"], full), ratio(comp["every 4th"], full)
    source = "the part"
    if not math.isfinite(p):  # the part over its runs is not recomputed on subsets: its per-run statistic
        name = UNDERLYING[part[0]]
        p, p_err, stride2, stride4, used = underlying(stats, big, name, strain_study)
        source = f"{name} at {used}" if used else "-"
    p_use = p if math.isfinite(p) and p > 0.1 else 0.5
    if p_use != p:
        notes.append(
            f"{part}: the error does not fall with the strain over the windows (p = {fmt(p, 2)}: a floor or "
            "a systematic, see the reading); its strain to resolve assumes p = 0.5"
        )
    t_need = [strain_to_resolve(v, e, test, thr, k, strain_study, p_use) for _, v, e in full]
    t_star = max(t_need) if t_need and all(math.isfinite(t) for t in t_need) else math.nan
    if part[0] in "cdef" and math.isfinite(t_star):  # errors over snapshots need min_snapshots of them
        t_star = max(t_star, settings.min_snapshots * float(cfg["simulate"]["snapshot_interval"]))
    # measured: the shortest window on which every component is resolved
    shortest, partial = "-", False
    for w in WINDOWS:
        got = comp[w]
        if len(got) < len(full):  # some of the part's runs are not recomputed on this window
            partial = True
            continue
        if all(resolved(v, e, test, thr, k) for _, v, e in got):
            shortest = fmt(fractions[w] * strain_study) + ("*" if partial and w == FULL else "")
            break
    else:
        shortest = "none"
    # CPU s per unit strain of the runs the part needs; a run not yet present: the mean of those present
    # (a jammed run gives no statistic: its cost is spent once, it does not grow with the strain asked for)
    costs = [r.cost_per_strain for r in need_runs if math.isfinite(r.cost_per_strain) and not r.jammed]
    mean_cost = float(np.mean(costs)) if costs else math.nan
    per_strain = sum(costs) + mean_cost * max(0, len(grid) - len(need_runs))
    cpu_h = (t_star + transient) * per_strain / 3600
    # N: the part on the runs at the other N against the study's runs over the same strain
    n_ratio, cpu_other = math.nan, math.nan
    if other and part[0] != "a":  # claim a rests on the whole grid, not on the runs at another N
        matched = {key: big[key] for key in other if key in big}
        n_ratio = ratio(
            components(part, other_stats, other, settings, FULL),
            components(part, stats, matched, settings, MATCH),
        )
        if not math.isfinite(n_ratio):  # the part's per-run statistic instead
            name = UNDERLYING[part[0]]
            r = [
                other_stats[q][FULL][name][1] / stats[q][MATCH][name][1]
                for q in matched
                if name in other_stats[q].get(FULL, {}) and name in stats[q].get(MATCH, {})
            ]
            r = [x for x in r if math.isfinite(x) and x > 0]
            n_ratio = float(np.mean(r)) if r else math.nan
        cost_ratio = [other[q].cost_per_strain / big[q].cost_per_strain for q in matched if not big[q].jammed]
        c_ratio = float(np.mean(cost_ratio)) if cost_ratio else math.nan
        n_other = next(iter(other.values())).N
        if math.isfinite(n_ratio):
            t_other = t_star * n_ratio ** (1 / p_use)
            cpu_other = (t_other + transient) * per_strain * c_ratio / 3600
            ctx["n_note"] = (
                f"N = {n_other}: CPU per unit strain {fmt(c_ratio, 3)} times the study's on the runs made "
                f"(N^{fmt(math.log(c_ratio) / math.log(n_other / next(iter(big.values())).N), 3)}); "
                f"the strain at N = {n_other} is the study's times (error ratio)^(1/p)"
            )
    t_total = cfg["simulate"]["strain"]
    row = [
        part,
        what,
        f"{test} {thr:g}",
        "; ".join(f"{lab}: {fmt(v)} ± {fmt(e, 2)}" for lab, v, e in full),
        f"{fmt(p, 2)} ± {fmt(p_err, 2)} ({source})",
        fmt(stride2, 2),
        fmt(stride4, 2),
        fmt(n_ratio, 2),
        shortest,
        fmt(t_star),
        fmt(cpu_h, 2),
        fmt(cpu_other, 2),
        ("yes" if t_star <= strain_study else "no") if math.isfinite(t_star) else "-",
        present,
    ]
    del t_total
    return row, notes


#: the per-run statistic whose errors on subsets stand for a part's when the part itself is not recomputed
UNDERLYING = {"a": "eta_r", "b": "d", "c": "nc_err", "d": "L", "e": "excess", "f": "c2"}


def underlying(stats, runs, name, strain_study):
    """Exponent, its error and the stride ratios of a per-run statistic, pooled over the runs that
    have it on every subset, and which runs those are."""
    fractions = {label: f for label, f, _ in SUBSETS}
    series, r2, r4, used = [], [], [], []
    for key, run in sorted(runs.items(), key=lambda kv: (kv[1].phi, kv[1].sigma)):
        got = stats.get(key, {})
        if not all(name in got.get(label, {}) for label, _, _ in SUBSETS):
            continue
        err = {label: got[label][name][1] for label, _, _ in SUBSETS}
        if not all(math.isfinite(e) and e > 0 for e in err.values()):
            continue
        series.append([(fractions[w] * strain_study, err[w]) for w in WINDOWS])
        r2.append(err["every 2nd"] / err[FULL])
        r4.append(err["every 4th"] / err[FULL])
        used.append(f"{run.phi:g}/{run.sigma:g}")
    p, p_err = pooled_exponent(series)
    r2, r4 = (float(np.mean(r)) if r else math.nan for r in (r2, r4))
    if len(used) > 4:
        phis = sorted({u.split("/")[0] for u in used}, key=float)
        return p, p_err, r2, r4, f"{len(used)} runs, phi {', '.join(phis)}"
    return p, p_err, r2, r4, ", ".join(used)


def write_md(path: Path, tables: str, header: str) -> None:
    """Replace the tables between the markers of an existing record (keeping its prose), else write one."""
    block = f"{MARK_START}\n{tables}\n{MARK_END}"
    if path.exists() and MARK_START in (old := path.read_text()) and MARK_END in old:
        head, rest = old.split(MARK_START, 1)
        path.write_text(head + block + rest.split(MARK_END, 1)[1])
    else:
        path.write_text(f"{header}\n\n{block}\n")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", type=Path, default=Path("/work/study"), help="worktree of the claims study")
    ap.add_argument("--results", type=Path, help="the study's results folder (default STUDY/results)")
    ap.add_argument(
        "--other-n",
        type=Path,
        default=HERE / "out" / "claims_cost" / "n1000",
        help="folder of sim.nc files (phi{phi}_sigma{sigma}.nc) of the same state points at another N",
    )
    ap.add_argument("--work", type=Path, default=HERE / "out" / "claims_cost", help="scratch folder")
    ap.add_argument("--md", type=Path, default=HERE / "claims_cost.md", help="markdown record to write")
    ap.add_argument("--phi", type=float, nargs="*", help="only runs at these phi (default: the claims' phi)")
    ap.add_argument("--no-snapshots", action="store_true", help="time-series statistics only (claims a, b)")
    ap.add_argument(
        "--measure",
        type=lambda t: tuple(float(x) for x in t.split(",")),
        nargs="*",
        default=[(0.76, 2.0)],
        metavar="PHI,SIGMA",
        help="state points whose snapshot statistics are recomputed on every subset (default 0.76,2); "
        "the other runs' come from the study's clusters.nc and potential.nc (whole run only)",
    )
    args = ap.parse_args(argv)
    cfg = load_config(args.study)
    settings = Settings(**cfg["claims"])
    results = args.results or args.study / "results"
    transient = float(cfg["simulate"]["transient_strain"])
    strain_study = float(cfg["simulate"]["strain"]) - transient
    phis = args.phi or [settings.phi_cst, settings.phi_dst, settings.phi_pdf_cst]
    snapshot_phis = [settings.phi_cst, settings.phi_dst]  # claims c-f
    t_start = time.process_time()
    big = load_runs(results / "sim", results, args.work, cfg, phis)
    other = load_runs(args.other_n, None, args.work, cfg, phis)
    if not big:
        print(f"no sim.nc under {results / 'sim'} at phi {phis}", file=sys.stderr)
        return 2
    stats, other_stats = {}, {}
    for runs, store, is_study in ((big, stats, True), (other, other_stats, False)):
        for key, run in runs.items():
            snaps = ""
            if not args.no_snapshots and any(near(run.phi, p) for p in snapshot_phis):
                measured = any(near(run.phi, p) and near(run.sigma, sg) for p, sg in args.measure)
                snaps = "recompute" if measured or not is_study else "study"
            subsets = list(SUBSETS) if is_study else [("100 %", 1.0, 1)]
            if is_study and key in other:  # the study's run over the other run's post-transient strain
                frac = (other[key].strain_end - transient) / (run.strain_end - transient)
                subsets.append((MATCH, round(min(frac, 1.0), 4), 1))
            what = {"recompute": "time series and snapshots", "study": "time series; study's files"}.get(
                snaps, "time series"
            )
            print(f"statistics of {run.tag} ({what}) ...", flush=True)
            store[key] = run_stats(run, cfg, settings, args.work / "cache", snaps, tuple(subsets))
    ctx = dict(
        all=load_runs(results / "sim", results, args.work, cfg, None),
        meanfield=meanfield_parts(results / "rheology" / "meanfield.nc", settings),
        big=big,
        stats=stats,
        other=other,
        other_stats=other_stats,
        cfg=cfg,
        settings=settings,
        transient=transient,
        strain_study=strain_study,
    )
    n_study = sorted({r.N for r in big.values()})
    n_other = sorted({r.N for r in other.values()})
    other_label = f"N = {','.join(map(str, n_other))}" if other else "other N"
    rows, notes = [], []
    for spec in parts(settings):
        row, nts = part_row(*spec, ctx)
        rows.append(row)
        notes += nts
    if "n_note" in ctx:
        notes.append(ctx["n_note"])
    notes.append(
        "g (the MD state diagrams) is not in the table: its labels come from the MD grids, not from the "
        "simulated strain, and a count has no standard error to extrapolate"
    )
    notes.append(
        "shortest window resolved: the first of the 25 %, 50 %, 100 % windows on which every stress of the "
        "part clears its threshold; * marks parts whose runs were not all recomputed on the shorter windows"
    )
    head1 = [
        "phi", "sigma", "N", "subset", "strain averaged", "snapshots", "samples", "CPU h (those strains)",
        "eta_r (a)", "d (b)", "max err N_c/N (c)", "L (d)", "shoulder excess (e)", "c2 (f)",
    ]  # fmt: skip
    head2 = [
        "part", "statistic", "test",
        f"value ± error (N = {','.join(map(str, n_study))}, strain {strain_study:g} after the transient)",
        "p (error ~ strain^-p)", "error every 2nd / every 1st snapshot", "error every 4th / every 1st",
        f"error {other_label} / study N (same strain)", "shortest window resolved (measured)",
        "strain to resolve (extrapolated)", "CPU h to resolve",
        f"CPU h to resolve at {other_label}", "resolved at study size", "runs present",
    ]  # fmt: skip
    head3 = ["phi", "sigma", "N", "strain reached", "cost from", "CPU s / unit strain", ""]
    head4 = [
        "per-run statistic (claim)", "runs recomputed on every subset", "p (error ~ strain^-p)",
        "error every 2nd / every 1st", "error every 4th / every 1st",
    ]  # fmt: skip
    rows4 = []
    for name, claim in (
        ("eta_r", "a"),
        ("d", "b"),
        ("nc_err", "c"),
        ("L", "d"),
        ("excess", "e"),
        ("c2", "f"),
    ):
        p, p_err, r2, r4, used = underlying(stats, big, name, strain_study)
        rows4.append(
            [f"{name} ({claim})", used or "-", f"{fmt(p, 2)} ± {fmt(p_err, 2)}", fmt(r2, 2), fmt(r4, 2)]
        )
    text = "\n".join(
        [
            "### CPU hours per resolved claim part",
            "",
            table(head2, rows),
            "",
            *[f"- {n}" for n in notes],
            "",
            "### How the error of each per-run statistic falls with the strain and the snapshot interval",
            "",
            table(head4, rows4),
            "",
            "### Cost against error per run and subset (claim statistics of that run alone)",
            "",
            table(head1, run_rows(((big, stats), (other, other_stats)))),
            "",
            "### Cost of the runs",
            "",
            table(head3, cost_rows((big, other))),
            "",
            f"n_sigmas = {settings.n_sigmas:g}; study: N = {','.join(map(str, n_study))}, strain "
            f"{cfg['simulate']['strain']:g} (transient {transient:g}), snapshots every "
            f"{cfg['simulate']['snapshot_interval']:g}; this run of the benchmark: "
            f"{time.process_time() - t_start:.0f} CPU s (runs read from its cache excluded).",
        ]
    )
    print(text)
    header = "# Claim statistics: speed against error\n\n" + __doc__.split("\n\n", 2)[2]
    write_md(args.md, text, header)
    print(f"\n-> {args.md}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
