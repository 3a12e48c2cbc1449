"""Speed against error of the claim statistics (issue 12, item 3): the library of
benchmarks/claims_cost.py, which is its command line.

A claims study (a worktree that ran `snakemake --configfile sweeps/claims.yaml`: results/sim, tiles,
coarse, clusters, potential) is cut into subsets of each run:

- strain windows: the first 25 %, 50 %, 100 % of the post-transient strain (time series and
  snapshots up to that strain);
- snapshot interval: every 1st, 2nd, 4th snapshot (and sample of the time series) of the whole run;
- N: runs of the same state points at another N (sim.nc files made with the study's config and
  another simulate.n_particles), against the study's runs over the same strain.

Each subset goes through the stages the workflow runs, with the flags its rule scripts give them
(`stage_args` of the table in workflow/scripts/_common.py, for the study's config: the schema's
defaults, config.yaml and the sweep, as the Snakefile merges them): flowcurve, meanfield and
shear-rate-pdf over every run; the clusters files cut to the subset's snapshots (the claims read
only their per-snapshot MST lengths); the potential stage on the cut coarse.nc and tiles.nc at the
measured state points (the other runs keep the study's potential.nc, whole run). The claims stage's
own tests (`forcespace.claims.paper.CLAIMS`, a-f) then give every part's value and error on each
subset, one per state point for a part tested at each (`Row.components`); claim g rests on the MD
grids, not on the simulated strain, and is left out.

From the windows, ln(error) against ln(strain) gives p in error ~ strain^-p (one slope, one intercept
per component; a component whose error is the same on every window, a run not recomputed, is left
out). The strain that resolves a part is where value +- n_sigmas error clears its threshold, each
component's error extrapolated as (strain / study strain)^-p with its value held; a part tested at
every stress needs every stress resolved. CPU hours = (that strain + the transient) x the CPU seconds
per unit strain of every run of the grid the part needs (results/benchmarks/simulate/*.tsv cpu_time,
else sim.nc wall_seconds; a run not yet finished costs the mean of those that are).
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "workflow" / "scripts"))

import _common  # noqa: E402  (the rule scripts' table from config key to flag)

from forcespace import schema  # noqa: E402
from forcespace.claims.inputs import read_inputs  # noqa: E402
from forcespace.claims.paper import CLAIMS  # noqa: E402
from forcespace.claims.settings import Settings  # noqa: E402
from forcespace.claims.verdict import NOT_RESOLVED  # noqa: E402
from forcespace.cli import main as forcespace_main  # noqa: E402
from forcespace.rheology.flowcurve import read_timeseries  # noqa: E402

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
#: the subset of a study run over the post-transient strain of its run at the other N
MATCH = "same strain as other N"
#: the claims whose statistics rest on the simulated strain (g rests on the MD grids)
STRAIN_CLAIMS = "abcdef"
MARK_START, MARK_END = "<!-- claims_cost tables -->", "<!-- /claims_cost tables -->"

# --------------------------------------------------------------------------- configuration


def study_config(study: Path, configfiles=()) -> dict:
    """The config a study ran with: the schema's defaults, STUDY/config.yaml and each of
    `configfiles` (relative to the study), merged as the Snakefile merges them, and checked as
    common.smk checks it."""
    cfg = schema.config(study / "config.yaml", *(study / f for f in configfiles))
    _common.check_config(cfg)
    return cfg


def run_stage(cfg: dict, rule: str, inputs, out: Path, *extra) -> Path:
    """`python -m forcespace` of a rule's stage in-process, with the flags its rule script gives it
    for `cfg` (`stage_args`), its output kept out of the tables."""
    stage = _common.STAGES[rule]
    flags = _common.stage_args(rule, _common.stage_params(cfg, rule), cfg)
    argv = [str(a) for a in (stage.command, *inputs, *extra, *flags, "--out", out)]
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(buf):
        code = forcespace_main(argv)
    if code:
        raise RuntimeError(f"forcespace {' '.join(argv)} failed ({code}): {buf.getvalue()[-800:]}")
    return Path(out)


def key_of(phi, sigma) -> str:
    return f"phi{float(phi):g}_sigma{float(sigma):g}"


def near(a, b) -> bool:
    return abs(a - b) < 1e-6


# --------------------------------------------------------------------------- runs


@dataclass
class Run:
    """One sim.nc, the files the workflow made of it (tiles, coarse and potential at the primary
    l_bin, clusters) and its cost."""

    sim: Path
    phi: float
    sigma: float
    N: int
    jammed: bool
    strain_end: float
    cost_per_strain: float
    cost_source: str
    files: dict = field(default_factory=dict)

    @property
    def key(self) -> str:
        return key_of(self.phi, self.sigma)


def read_run(sim: Path, results: Path | None) -> Run:
    """A run and its files under `results` (a study's), or alone (a run at another N)."""
    with xr.open_dataset(sim) as ds:
        a = ds.attrs
        phi, sigma, n = float(a["phi"]), float(a["sigma"]), int(a["N"])
        jammed, wall = bool(int(a.get("jammed", 0))), float(a.get("wall_seconds", math.nan))
        strain_end = float(a.get("final_strain", ds["strain"].values[-1]))
    key, cpu = key_of(phi, sigma), math.nan
    if results is not None:
        bench = results / "benchmarks" / "simulate" / f"{key}.tsv"
        if bench.exists():
            rows = bench.read_text().splitlines()
            head, vals = rows[0].split("\t"), rows[-1].split("\t")
            if "cpu_time" in head:
                cpu = float(vals[head.index("cpu_time")])
    elif (timing := sim.with_suffix(".cpu")).exists():  # `/usr/bin/time -f "%U %S %e"` of the run
        words = timing.read_text().split()
        cpu = float(words[0]) + float(words[1]) if len(words) >= 2 else math.nan
    seconds = cpu if math.isfinite(cpu) else wall
    files = {}
    if results is not None:
        for kind in ("tiles", "coarse", "clusters", "potential"):
            if (path := results / kind / f"{key}.nc").exists():
                files[kind] = path
    return Run(
        sim, phi, sigma, n, jammed, strain_end,
        seconds / strain_end if strain_end > 0 else math.nan,
        "cpu_time" if math.isfinite(cpu) else "wall_seconds", files,
    )  # fmt: skip


def load_runs(folder: Path, results: Path | None, phis=None) -> dict:
    """{key: Run} of the phi{phi}_sigma{sigma}.nc in `folder` (at `phis` only, if given)."""
    runs = {}
    for sim in sorted(folder.glob("phi*_sigma*.nc")) if folder.exists() else []:
        run = read_run(sim, results)
        if phis is None or any(near(run.phi, p) for p in phis):
            runs[run.key] = run
    return runs


def make_files(run: Run, cfg: dict, out: Path) -> Run:
    """The tiles, coarse (primary l_bin), clusters and potential files of a run, made by the stages
    with the study's flags into out/{kind}/KEY.nc (a run at another N, the quick study's runs)."""
    if run.jammed:
        return run
    l_bin = cfg["coarse"]["l_bin"][0]
    f = run.files
    steps = (  # (kind, rule, its inputs and options from the files before it)
        ("tiles", "tile", lambda: [run.sim]),
        ("coarse", "coarse_grain", lambda: [f["tiles"], "--l-bin", l_bin]),
        ("clusters", "clusters", lambda: [run.sim, f["tiles"]]),
        ("potential", "potential", lambda: [f["coarse"], "--tiles", f["tiles"]]),
    )
    for kind, rule, inputs in steps:
        path = out / kind / f"{run.key}.nc"
        if not path.exists():
            run_stage(cfg, rule, inputs(), path)
        f[kind] = path
    return run


# --------------------------------------------------------------------------- subsets of a run


def cut_strain(run: Run, transient: float, fraction: float) -> float:
    """The strain up to which a window of `fraction` of the post-transient strain reaches."""
    return transient + fraction * (run.strain_end - transient) + 1e-9


def kept_snapshots(strains, cut: float, stride: int):
    """Indices of the snapshots up to strain `cut`, every stride-th."""
    return np.flatnonzero(np.asarray(strains, float) <= cut)[::stride]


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


def _write(ds: xr.Dataset, out: Path) -> Path:
    out.parent.mkdir(parents=True, exist_ok=True)
    for var in ds.variables.values():
        var.encoding = {}  # the source's chunking may not fit the cut sizes
    tmp = out.with_name(f".{out.name}.tmp")
    ds.to_netcdf(tmp)
    tmp.replace(out)
    return out


def cut_timeseries(run: Run, out: Path, transient: float, fraction: float, stride: int) -> Path:
    """The time series of a run up to the window's strain, every stride-th sample after the transient
    (what the rheology stages read of a sim.nc: `read_timeseries`)."""
    if out.exists():
        return out
    ts = read_timeseries(run.sim)
    strain = ts["strain"].values
    post = np.flatnonzero(strain > transient)
    post = post[strain[post] <= cut_strain(run, transient, fraction)][::stride]
    return _write(ts.isel(sample=np.concatenate([np.flatnonzero(strain <= transient), post])), out)


def cut_snapshots(src: Path, out: Path, run: Run, transient: float, fraction: float, stride: int) -> Path:
    """A per-snapshot file (tiles, coarse, clusters) cut to the window's snapshots, every stride-th."""
    if out.exists():
        return out
    with xr.open_dataset(src) as ds:
        ds = ds.load()
    keep = kept_snapshots(ds["snapshot_strain"].values, cut_strain(run, transient, fraction), stride)
    cut = subset_ragged(ds, keep)
    if "n_snapshots" in cut.attrs:
        cut.attrs["n_snapshots"] = int(keep.size)
    return _write(cut, out)


# --------------------------------------------------------------------------- claims on a subset


@dataclass
class Subset:
    """One subset of the runs: its label, window and stride, and the runs it recomputes V* for."""

    label: str
    fraction: float
    stride: int
    measured: frozenset = frozenset()


def slug(label: str) -> str:
    return label.replace(" ", "_").replace("%", "pc")


def subset_rows(runs: dict, subset: Subset, cfg: dict, settings: Settings, work: Path) -> dict:
    """{part: Row} of claims a-f on the subset of `runs` (the stages rerun on the cut files)."""
    folder = work / slug(subset.label)
    transient = float(cfg["rheology"]["transient_strain"])
    snap_transient = float(cfg["simulate"]["transient_strain"])
    ordered = sorted(runs.values(), key=lambda r: (r.phi, r.sigma))
    series = [
        cut_timeseries(r, folder / "sim" / f"{r.key}.nc", transient, subset.fraction, subset.stride)
        for r in ordered
    ]
    rheology = folder / "rheology"
    flowcurve = rheology / "flowcurve.nc"
    if not flowcurve.exists():
        run_stage(cfg, "flowcurve", series, flowcurve)
    meanfield, pdf = rheology / "meanfield.nc", rheology / "shear_rate_pdf.nc"
    for path, rule, inputs in ((meanfield, "meanfield", [flowcurve]), (pdf, "shear_rate_pdf", series)):
        if not path.exists():
            try:
                run_stage(cfg, rule, inputs, path)
            except RuntimeError as err:  # e.g. too few flowing runs on a short window: claims a, b unresolved
                print(f"  {subset.label}: {err}", file=sys.stderr)
    clusters, potentials = [], []
    for r in ordered:
        if r.jammed:
            continue
        kinds = ("clusters", "tiles", "coarse") if r.key in subset.measured else ("clusters",)
        cut = {
            kind: cut_snapshots(
                r.files[kind],
                folder / kind / f"{r.key}.nc",
                r,
                snap_transient,
                subset.fraction,
                subset.stride,
            )  # fmt: skip
            for kind in kinds
            if kind in r.files
        }
        if "clusters" in cut:
            clusters.append(cut["clusters"])
        if r.key in subset.measured and {"tiles", "coarse"} <= set(cut):
            out = folder / "potential" / f"{r.key}.nc"
            try:
                if not out.exists():
                    run_stage(cfg, "potential", [cut["coarse"]], out, "--tiles", cut["tiles"])
                potentials.append(out)
            except RuntimeError as err:  # e.g. no snapshot in a short window: the claims say it is missing
                print(f"  {subset.label}: {str(err)[-300:]}", file=sys.stderr)
        elif "potential" in r.files:
            potentials.append(r.files["potential"])
    inp = read_inputs(
        flowcurve, meanfield if meanfield.exists() else None, pdf if pdf.exists() else None,
        clusters, potentials, (), settings.l_bin,
    )  # fmt: skip
    return {row.part: row for claim in STRAIN_CLAIMS for row in CLAIMS[claim](inp, settings)}


def study_stamp(runs: dict, cfg: dict, measured) -> str:
    """A digest of the runs (paths, sizes, times) and the config: the cache folder of their subsets."""
    parts = [json.dumps(cfg, sort_keys=True, default=str), sorted(measured)]
    for run in runs.values():
        for path in (run.sim, *run.files.values()):
            info = Path(path).stat()
            parts.append(f"{Path(path).resolve()}:{info.st_size}:{info.st_mtime_ns}")
    return hashlib.sha1(json.dumps(parts, default=str).encode()).hexdigest()[:12]


# --------------------------------------------------------------------------- errors and cost


def needs(part: str, s: Settings) -> list:
    """The runs a claim part reads, [(phi or None for every phi, lowest sigma)] (forcespace.claims:
    claim_rheology, claim_clusters, claim_potential); a part not listed is an error."""
    lo, every = s.dst_sigma_min, -math.inf
    table = {
        "a": [(None, every)],
        "b1": [(s.phi_pdf_cst, lo), (s.phi_dst, lo)],
        "c1": [(s.phi_cst, every), (s.phi_dst, every)],
        "c2": [(s.phi_cst, lo), (s.phi_dst, lo)],
        "d1": [(s.phi_dst, lo)],
        "d2": [(s.phi_dst, every)],
        "d3": [(s.phi_cst, every)],
        "e1": [(s.phi_cst, lo), (s.phi_dst, lo)],
        "e2": [(s.phi_cst, every)],
        "f1": [(s.phi_cst, every), (s.phi_dst, every)],
        "f2": [(s.phi_dst, every)],
        "f3": [(s.phi_cst, every)],
    }
    found = table.get(part, table.get(part[0]))
    if found is None:
        raise ValueError(f"claim part {part}: the runs it reads are not in _claims_cost_lib.needs")
    return found


def wanted(phi, sigma, spec) -> bool:
    return any((q is None or near(phi, q)) and sigma >= lo - 1e-9 for q, lo in spec)


def components(row) -> dict:
    """{label: (value, error)} of a row's finite components."""
    if row is None:
        return {}
    return {lab: (v, e) for lab, v, e in row.components if math.isfinite(v) and math.isfinite(e)}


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
    if not np.sum(x * x) > 0:
        return math.nan, math.nan
    slope = float(np.sum(x * y) / np.sum(x * x))
    dof = x.size - 1 - len(xs)
    if dof < 1:
        return -slope, math.nan
    resid = y - slope * x
    return -slope, float(math.sqrt(np.sum(resid**2) / dof / np.sum(x * x)))


def strain_to_resolve(value, error, test, threshold, k, strain, p):
    """Post-transient strain at which value +- k error (error ~ strain^-p) clears the threshold."""
    gap = abs(abs(value) - threshold) if test.startswith("|x|") else abs(value - threshold)
    if not (math.isfinite(value) and math.isfinite(error) and error > 0 and gap > 0 and p > 0):
        return math.nan
    return strain * (k * error / gap) ** (1 / p)


def ratio(a: dict, b: dict) -> float:
    """Mean ratio of the errors of the components both have (a / b)."""
    r = [a[lab][1] / b[lab][1] for lab in a.keys() & b.keys() if b[lab][1] > 0]
    return float(np.mean(r)) if r else math.nan


@dataclass
class Study:
    """What the tables are made of: the study's rows per subset, the other N's, the runs, the config."""

    rows: dict  # subset label -> {part: Row}
    runs: dict  # key -> Run, every run of the study
    cfg: dict
    settings: Settings
    other: dict = field(default_factory=dict)  # key -> Run at the other N
    other_rows: dict = field(default_factory=dict)  # {part: Row} on the other-N runs
    measured: frozenset = frozenset()  # the runs whose V* is recomputed on every subset
    notes: list = field(default_factory=list)

    @property
    def transient(self) -> float:
        return float(self.cfg["simulate"]["transient_strain"])

    @property
    def strain(self) -> float:
        """The study's post-transient strain."""
        return float(self.cfg["simulate"]["strain"]) - self.transient


def part_row(part: str, st: Study) -> list:
    """One row of the CPU-hours table."""
    s, k = st.settings, st.settings.n_sigmas
    row = st.rows[FULL][part]
    full = components(row)
    spec = needs(part, s)
    have = [r for r in st.runs.values() if wanted(r.phi, r.sigma, spec)]
    sim = st.cfg["simulate"]
    grid = [(p, g) for p in sim["phi"] for g in sim["sigma"] if wanted(p, g, spec)]
    present = f"{len(have)} of {len(grid)}"
    head = [part, row.statement, f"{row.test} {row.threshold:g}"]
    if not full:
        return [*head, f"not measurable yet ({row.cause})", *["-"] * 9, present]
    fractions = {label: f for label, f, _ in SUBSETS}
    by_subset = {label: components(st.rows[label].get(part)) for label, _, _ in SUBSETS}
    series, constant = [], []
    for lab in full:
        errors = [by_subset[w][lab][1] for w in WINDOWS if lab in by_subset[w]]
        if len(errors) == len(WINDOWS) and len(set(errors)) == 1:
            constant.append(lab or "its value")  # not recomputed on the windows (the study's whole-run file)
            continue
        series.append(
            [(fractions[w] * st.strain, by_subset[w][lab][1]) for w in WINDOWS if lab in by_subset[w]]
        )
    p, p_err = pooled_exponent(series)
    if constant:
        st.notes.append(f"{part}: {', '.join(constant)} the same on every window, left out of p")
    # V* (claims e, f) is recomputed on the subsets only at the measured runs, the others keep the study's
    kept = [r.key for r in have if part[0] in "ef" and not r.jammed and r.key not in st.measured]
    if kept:
        st.notes.append(f"{part}*: the whole-run V* of {', '.join(kept)} on every subset")
    p_use = p if math.isfinite(p) and p > 0.1 else 0.5
    if p_use != p:
        st.notes.append(
            f"{part}: the error does not fall with the strain over the windows (p = {fmt(p, 2)}: a floor, "
            "a systematic or too few windows); its strain to resolve assumes p = 0.5"
        )
    t_need = [strain_to_resolve(v, e, row.test, row.threshold, k, st.strain, p_use) for v, e in full.values()]
    t_star = max(t_need) if all(math.isfinite(t) for t in t_need) else math.nan
    if part[0] in "cdef" and math.isfinite(t_star):  # errors over snapshots need min_snapshots of them
        t_star = max(t_star, s.min_snapshots * float(st.cfg["simulate"]["snapshot_interval"]))
    shortest = "none"
    for w in WINDOWS:
        got = st.rows[w].get(part)
        if got is not None and got.components and got.verdict != NOT_RESOLVED:  # decided on this window
            shortest = fmt(fractions[w] * st.strain) + ("*" if kept else "")
            break
    costs = [r.cost_per_strain for r in have if math.isfinite(r.cost_per_strain) and not r.jammed]
    mean_cost = float(np.mean(costs)) if costs else math.nan
    per_strain = sum(costs) + mean_cost * max(0, len(grid) - len(have))
    cpu_h = (t_star + st.transient) * per_strain / 3600
    n_ratio, cpu_other = math.nan, math.nan
    if st.other and part[0] != "a":  # claim a rests on the whole grid, not on the runs at another N
        n_ratio = ratio(components(st.other_rows.get(part)), components(st.rows.get(MATCH, {}).get(part)))
        matched = [q for q in st.other if q in st.runs and not st.runs[q].jammed]
        costs = [st.other[q].cost_per_strain / st.runs[q].cost_per_strain for q in matched]
        if math.isfinite(n_ratio) and costs:
            t_other = t_star * n_ratio ** (1 / p_use)
            cpu_other = (t_other + st.transient) * per_strain * float(np.mean(costs)) / 3600
    return [
        *head,
        "; ".join(f"{lab or 'value'}: {pm(ve)}" for lab, ve in full.items()),
        f"{fmt(p, 2)} ± {fmt(p_err, 2)}",
        fmt(ratio(by_subset["every 2nd"], full), 2),
        fmt(ratio(by_subset["every 4th"], full), 2),
        fmt(n_ratio, 2),
        shortest,
        fmt(t_star),
        fmt(cpu_h, 2),
        fmt(cpu_other, 2),
        ("yes" if t_star <= st.strain else "no") if math.isfinite(t_star) else "-",
        present,
    ]


# --------------------------------------------------------------------------- tables


def fmt(x, digits=3) -> str:
    if x is None or not math.isfinite(x):
        return "-"
    x = x + 0.0  # no "-0"
    if x != 0 and (abs(x) >= 1e4 or abs(x) < 1e-3):
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}g}"


def pm(pair) -> str:
    return f"{fmt(pair[0])} ± {fmt(pair[1], 2)}" if pair and math.isfinite(pair[0]) else "-"


def table(head, rows) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(str(c).replace("|", "\\|") for c in r) + " |" for r in rows]
    return "\n".join(lines)


def subset_table(st: Study) -> list:
    """Every part's verdict and components on every subset (and on the other N)."""
    rows = []
    labels = [label for label, _, _ in SUBSETS] + [label for label in (MATCH,) if label in st.rows]
    sources = [(label, st.rows[label]) for label in labels]
    if st.other_rows:
        sources.append((f"N = {next(iter(st.other.values())).N}, whole run", st.other_rows))
    for part in st.rows[FULL]:
        for label, got in sources:
            row = got.get(part)
            if row is None:
                continue
            comp = components(row)
            listing = "; ".join(f"{lab or 'value'}: {pm(ve)}" for lab, ve in comp.items()) or row.cause
            rows.append([part, label, row.verdict_name, listing])
    return rows


def cost_rows(groups) -> list:
    rows = []
    for runs in groups:
        for r in sorted(runs, key=lambda r: (r.N, r.phi, r.sigma)):
            rows.append([
                f"{r.phi:g}", f"{r.sigma:g}", r.N, fmt(r.strain_end), r.cost_source,
                fmt(r.cost_per_strain), "jammed" if r.jammed else "",
            ])  # fmt: skip
    return rows


def report(st: Study, seconds: float) -> str:
    """The markdown tables of a study."""
    n_study = sorted({r.N for r in st.runs.values()})
    other = f"N = {next(iter(st.other.values())).N}" if st.other else "other N"
    head1 = [
        "part", "claim", "test",
        f"value ± error (N = {','.join(map(str, n_study))}, strain {st.strain:g} after the transient)",
        "p (error ~ strain^-p)", "error every 2nd / every 1st snapshot", "error every 4th / every 1st",
        f"error {other} / study N (same strain)", "shortest window resolved (measured)",
        "strain to resolve (extrapolated)", "CPU h to resolve", f"CPU h to resolve at {other}",
        "resolved at study size", "runs present",
    ]  # fmt: skip
    rows = [part_row(part, st) for part in st.rows[FULL]]
    notes = [
        *dict.fromkeys(st.notes),
        "g (the MD state diagrams) is not in the table: its labels come from the MD grids, not from the "
        "simulated strain",
        "shortest window resolved: the first of the 25 %, 50 %, 100 % windows on which the claims decide "
        "the part; * marks parts some of whose runs keep their whole-run V* on the windows",
        f"at {other}: the strain to resolve is the study's times (error ratio)^(1/p) (the errors of a "
        "run at another N over the same strain, against the study's), at that N's CPU per unit strain",
    ]
    c = st.cfg["simulate"]
    return "\n".join([
        "### CPU hours per resolved claim part",
        "",
        table(head1, rows),
        "",
        *[f"- {n}" for n in notes],
        "",
        "### Each part on each subset (the claims' verdict and what it tested)",
        "",
        table(["part", "subset", "verdict", "value ± error"], subset_table(st)),
        "",
        "### Cost of the runs",
        "",
        table(
            ["phi", "sigma", "N", "strain reached", "cost from", "CPU s / unit strain", ""],
            cost_rows((st.runs.values(), st.other.values())),
        ),
        "",
        f"n_sigmas = {st.settings.n_sigmas:g}; claims tier {st.settings.tier}; study: N = "
        f"{','.join(map(str, n_study))}, strain {c['strain']:g} (transient {st.transient:g}), snapshots "
        f"every {c['snapshot_interval']:g}; this run of the benchmark: {seconds:.0f} CPU s (subsets "
        "read from its cache excluded).",
    ])  # fmt: skip


def write_md(path: Path, tables: str, header: str) -> None:
    """Replace the tables between the markers of an existing record (keeping its prose), else write one."""
    block = f"{MARK_START}\n{tables}\n{MARK_END}"
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.exists() and MARK_START in (old := path.read_text()) and MARK_END in old:
        head, rest = old.split(MARK_START, 1)
        path.write_text(head + block + rest.split(MARK_END, 1)[1])
    else:
        path.write_text(f"{header}\n\n{block}\n")


# --------------------------------------------------------------------------- the benchmark


def measure(study: Path, configfiles, work: Path, other_n: Path | None = None, measure_at=None):
    """The Study of a claims study's files: its rows on every subset and, with `other_n` (a folder of
    phi{phi}_sigma{sigma}.nc at another N), the other N's rows and the study's over the same strain.
    `measure_at`: [(phi, sigma)] whose V* is recomputed on every subset (default: every run of the
    claims' packing fractions phi_cst and phi_dst). Returns the Study and the CPU seconds it took."""
    t0 = time.process_time()
    cfg = study_config(study, configfiles)
    settings = Settings(**cfg["claims"])
    results = study / "results"
    runs = load_runs(results / "sim", results)
    if not runs:
        raise SystemExit(f"no sim.nc under {results / 'sim'}")
    force_phis = (settings.phi_cst, settings.phi_dst)
    at = measure_at or [(r.phi, r.sigma) for r in runs.values() if any(near(r.phi, p) for p in force_phis)]
    measured = frozenset(key_of(p, g) for p, g in at)
    cache = work / "cache" / study_stamp(runs, cfg, measured)
    subsets = [Subset(label, f, stride, measured) for label, f, stride in SUBSETS]
    other = {}
    if other_n is not None:
        found = load_runs(other_n, None)
        other = {k: make_files(r, cfg, work / "other_n" / f"N{r.N}") for k, r in found.items() if k in runs}
        transient = float(cfg["simulate"]["transient_strain"])
        fractions = [
            (o.strain_end - transient) / (runs[k].strain_end - transient)
            for k, o in other.items()
            if not (o.jammed or runs[k].jammed)
        ]
        if fractions:  # the study's runs over the other runs' strain (their V* recomputed where those are)
            fraction = round(min(1.0, float(np.mean(fractions))), 4)
            subsets.append(Subset(MATCH, fraction, 1, measured & set(other)))
    rows = {}
    for sub in subsets:
        print(f"claims on the subset {sub.label} ...", flush=True)
        rows[sub.label] = subset_rows(runs, sub, cfg, settings, cache)
    other_rows = {}
    if other:
        print(f"claims on the runs at N = {next(iter(other.values())).N} ...", flush=True)
        full = Subset("other N", 1.0, 1, frozenset(other))
        other_rows = subset_rows(other, full, cfg, settings, cache / "other_n")
    st = Study(rows, runs, cfg, settings, other, other_rows, measured)
    return st, time.process_time() - t0


# --------------------------------------------------------------------------- quick: a study of its own

#: the quick mode's study, over config.yaml: 2 x 2 state points at N = 64 (phi 0.78 for the DST side:
#: at this N, 0.8 jams at sigma 2) with enough snapshots for the force-space claims, bootstraps cut
#: down; its runs at another N have N = 32
QUICK_SWEEP = {
    "simulate": {
        "phi": [0.76, 0.78], "sigma": [0.5, 2], "n_particles": 64, "strain": 1.0,
        "transient_strain": 0.2, "snapshot_interval": 0.1, "max_wall_minutes": 10,
    },
    "rheology": {
        "transient_strain": 0.2, "bootstrap_samples": 50, "pdf_phi": [0.76, 0.78],
        "thickening_sigma_min": 0.5, "thickening_sigma_max": 2, "min_blocks": 2,
    },
    "coarse": {"l_bin": [1.1]},
    "potential": {"bootstrap_samples": 20},
    "md": {"potentials": [{"phi": 0.78, "sigma": 2}]},
    "claims": {
        "tier": "claims_cost quick", "phi_dst": 0.78, "phi_pdf_cst": 0.76, "min_snapshots": 2,
        "bootstrap_samples": 50,
    },
}  # fmt: skip
QUICK_OTHER_N = 32


def make_quick_study(folder: Path) -> tuple[Path, list]:
    """A claims study of its own in `folder` (config.yaml, quick.yaml, results/), made by the stages
    with the workflow's flags (`run_stage`): simulate, tile, coarse-grain, clusters, potential per
    state point; and its runs at N = QUICK_OTHER_N for two state points (folder/other_n). Returns
    the study folder and its config files."""
    import yaml

    folder.mkdir(parents=True, exist_ok=True)
    (folder / "config.yaml").write_text((ROOT / "config.yaml").read_text())
    (folder / "quick.yaml").write_text(yaml.safe_dump(QUICK_SWEEP, sort_keys=False))
    cfg = study_config(folder, ["quick.yaml"])
    results = folder / "results"
    for phi in cfg["simulate"]["phi"]:
        for sigma in cfg["simulate"]["sigma"]:
            key = key_of(phi, sigma)
            sim = results / "sim" / f"{key}.nc"
            if not sim.exists():
                cpu = time.process_time()
                run_stage(cfg, "simulate", [], sim, "--phi", phi, "--sigma", sigma)
                bench = results / "benchmarks" / "simulate" / f"{key}.tsv"  # as a rule's benchmark file
                bench.parent.mkdir(parents=True, exist_ok=True)
                bench.write_text(f"cpu_time\n{time.process_time() - cpu:.2f}\n")
            make_files(read_run(sim, None), cfg, results)  # the study's layout: results/{kind}/KEY.nc
    other = {**cfg, "simulate": {**cfg["simulate"], "n_particles": QUICK_OTHER_N}}
    for phi, sigma in ((0.76, 2), (0.78, 2)):
        sim = folder / "other_n" / f"{key_of(phi, sigma)}.nc"
        if not sim.exists():
            cpu, wall = time.process_time(), time.perf_counter()
            run_stage(other, "simulate", [], sim, "--phi", phi, "--sigma", sigma)
            # as `/usr/bin/time -f "%U %S %e"` of a run made by hand (read_run)
            sim.with_suffix(".cpu").write_text(
                f"{time.process_time() - cpu:.2f} 0 {time.perf_counter() - wall:.2f}\n"
            )
    return folder, ["quick.yaml"]
