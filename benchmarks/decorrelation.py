"""Samples worth their cost: the decorrelation strain of each claim input at N = 2000, and the
error of each claim part per CPU-hour at today's sampling and at the measured one.

    python benchmarks/decorrelation.py --seg0 STUDY/results/sim/seg0 [--work DIR] [--unresolved PAGE]
    python benchmarks/decorrelation.py --quick            # the pipeline on a short N = 500 run

1. Dense runs: the study's segment-0 end states (`{key}.end.nc`, copied, never written) are
   continued with `python -m forcespace simulate --initial` for 4.2 strain (8.2 far from DST; the
   first 0.2 a transient for the tangential springs, which an end state read as an initial
   configuration does not carry), kn fixed at the segment's tuned value, samples every 0.001
   strain (at most one a step) and snapshots every 0.05. States: (0.76, 2) far from DST,
   (0.79, 10) and (0.80, 5) near it (all flow in segment 0).
2. The stages through their command lines (tile, clusters, coarse-grain at l_bin 1.1, potential)
   with the CPU seconds of each, then per claim input its decorrelation strain
   (`forcespace.decorrelation`): tau_int of the eta_r series (a), of z^3 and z^4 of the
   standardised shear rate (b: the skewness and kurtosis), of the real-space N_c(s = 2.2 a) per
   snapshot (c), of N_c(s*) per snapshot at the hump s_h of claim (d), of the coarse-grained
   points' g*(h) per snapshot over the shoulder window [1.55, 2.1] l_bin (e) and over the fit range
   [l_bin, 4] h* (f); and the batch inefficiency of c2 (f) and of the shoulder's V* - V*_null (e)
   from the potential stage run on about 10 batches of consecutive snapshots (two methods each).
3. Error per CPU-hour: an input of per-sample standard deviation s and decorrelation strain g,
   sampled every D over a production strain T, has err^2 = s^2 D coth(D / 2 g) / T (the exact
   variance of the mean of an exponential correlation, 2 g at D << g, D at D >> g); a CPU-hour buys
   T = 3600 / (CPU s of the simulator per strain + CPU s of the analysis per snapshot / D). The
   tables give the error at one CPU-hour of the run at today's sampling (0.01, 0.5) and at the
   best interval of each input, and per claim part the strain and error at candidate intervals.
`--unresolved PAGE` rewrites docs/reproduction/paper/unresolved.md with the measured figures.
Writes benchmarks/out/decorrelation*.csv and prints the tables.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import xarray as xr

from forcespace.claims.claim_clusters import hump_of, snapshot_curves
from forcespace.claims.claim_potential import shoulder_of, shoulder_window
from forcespace.claims.settings import Settings
from forcespace.decorrelation import batch_inefficiency, integrated_time

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _tables import machine_line, write_table  # noqa: E402

OUT = Path(__file__).resolve().parent / "out"
#: (run key, phi, sigma, where, strain of the continuation with its transient): 8.2 where a strain
#: costs 9 CPU s, 4.2 near DST (70-90 CPU s a strain)
STATES = [
    ("phi0.76_sigma2", 0.76, 2.0, "far", 8.2),
    ("phi0.79_sigma10", 0.79, 10.0, "near", 4.2),
    ("phi0.8_sigma5", 0.8, 5.0, "near", 4.2),
]
TODAY = {"sample": 0.01, "snapshot": 0.5}
DENSE = {"sample": 0.001, "snapshot": 0.05, "transient": 0.2}
L_BIN = 1.1  # the primary coarse-graining (config coarse.l_bin[0])
S_REAL = 2.2  # a: between the contact steps at 2 and 2.4 a, where c1's D collects
MIN_BATCH, BATCHES = 8, 10  # snapshots per batch of the potential stage (>= 0.4 strain), batches a run
FIT_H_MAX = 4.0  # upper end of V*'s fit range (potential --fit-h-max)
#: the workflow's stage options (config.yaml; the paper's sweep changes none of them)
MODEL = (
    "--method ab2 --disp-max 0.02 --solver auto --lubrication-model tangential --jam-viscosity 100000 "
    "--kt-ratio 0.5 --mu 1.0 --max-overlap 0.1"
)
CLUSTERS = "--s-real 0.0 4.0 401 --s-force 0.0 3.0 601 --smoothing-real 0.03 --smoothing-force 0.05"
POTENTIAL = (
    "--dh 0.05 --h-max 5.0 --bootstrap 200 --bootstrap-seed 1 --null-seed 1 --null-realizations 20 "
    "--fit-h-max 4.0 --p0 auto,auto,0.5,auto,auto --lower 0.001,auto,-20.0,auto,auto "
    "--upper 50.0,5.0,20.0,8.0,3.0 --max-evaluations 2000 --h0-starts 4 --bump-delta-chi2-min 11.34 "
    "--on-fit-failure note --q-max 10.0 --n-q 401 --q-fit-max 0.5 --q-fit-stability 0.3,0.4,0.5,0.6,0.8"
)


def stage(args: list[str], log: Path) -> float:
    """Run `python -m forcespace ARGS` at nice 10 with one thread; returns its CPU seconds. An output
    (the value after --out) already made is kept, with the CPU seconds it took (log.json)."""
    out = args[args.index("--out") + 1]
    book = log.with_suffix(".json")
    done = json.loads(book.read_text()) if book.exists() else {}
    if Path(out).exists() and out in done:
        return done[out]
    env = os.environ | {"OMP_THREAD_LIMIT": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    with open(log, "a") as handle:
        subprocess.run(
            ["nice", "-n", "10", sys.executable, "-m", "forcespace", *args],
            stdout=handle,
            stderr=subprocess.STDOUT,
            env=env,
            check=True,
        )
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    done[out] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    book.write_text(json.dumps(done, indent=0))
    return done[out]


def simulate(work: Path, seg0: Path | None, quick: bool, states) -> dict:
    """The dense continuations; returns {key: CPU s}."""
    work.mkdir(parents=True, exist_ok=True)
    cpu = {}
    for key, phi, sigma, _, strain in states:
        strain = 1.4 if quick else strain
        out = work / f"{key}.nc"
        common = ["--phi", str(phi), "--sigma", str(sigma), "--strain", str(strain)]
        common += ["--transient-strain", str(DENSE["transient"]), "--sample-interval", str(DENSE["sample"])]
        common += ["--snapshot-interval", str(DENSE["snapshot"]), "--seed", "1", *MODEL.split()]
        if quick:  # a seeded random start at N = 500, scaled kn: the pipeline, not the physics
            start = ["--n", "500", "--contact-stiffness", "scaled"]
        else:
            shutil.copy2(seg0 / f"{key}.end.nc", work / f"{key}.start.nc")
            with xr.open_dataset(seg0 / f"{key}.nc") as ds:
                kn = float(ds.attrs["kn"])
            start = ["--n", "2000", "--contact-stiffness", "fixed", "--kn", repr(kn)]
            start += ["--initial", str(work / f"{key}.start.nc")]
        cpu[key] = stage(["simulate", *common, *start, "--out", str(out)], work / "simulate.log")
    return cpu


def thinned(strain: np.ndarray, interval: float) -> np.ndarray:
    """Indices of the samples a run sampled every `interval` would have kept (the first at or after
    each multiple)."""
    marks = np.arange(strain[0], strain[-1], interval)
    return np.unique(np.searchsorted(strain, marks - 1e-12))


def series_inputs(sim: Path) -> tuple[list[dict], float]:
    """Decorrelation of the time-series inputs (a, b), densely and at today's sampling; returns the
    rows and the production strain."""
    with xr.open_dataset(sim) as ds:
        strain = ds["strain"].values
        keep = strain >= DENSE["transient"]
        strain, eta, rate = strain[keep], ds["viscosity"].values[keep], ds["shear_rate"].values[keep]
    z = (rate - rate.mean()) / rate.std()
    rows = []
    for name, x in (("a: eta_r", eta), ("b: z^3 (skewness)", z**3), ("b: z^4 (kurtosis)", z**4)):
        for label, idx in (("dense", np.arange(len(x))), ("today", thinned(strain, TODAY["sample"]))):
            step = (strain[idx[-1]] - strain[idx[0]]) / (len(idx) - 1)
            d = integrated_time(x[idx])
            g, e = d.strain(step)
            rows.append(
                {
                    "input": name,
                    "sampling": label,
                    "interval": step,
                    "n": len(idx),
                    "tau_samples": d.tau,
                    "strain": g,
                    "strain_err": e,
                    "sd": float(np.std(x)),
                }
            )
    return rows, float(strain[-1] - strain[0])


def window_pairs(coarse: Path, lo: float, hi: float) -> np.ndarray:
    """g*(h) of each snapshot's coarse-grained points averaged over lo <= h <= hi: pair count over
    the ideal-gas count n (n - 1) / 2 x pi (hi^2 - lo^2) / cell area (periodic images +-2)."""
    with xr.open_dataset(coarse) as ds:
        counts, pts, lat = ds["point_count"].values, ds["height"].values, ds["lattice"].values
    offsets = np.concatenate([[0], np.cumsum(counts)])
    shifts = np.array([(i, j) for i in range(-2, 3) for j in range(-2, 3)], float)
    g = []
    for k, n in enumerate(counts):
        p, a = pts[offsets[k] : offsets[k + 1]], lat[k]
        frac = p @ np.linalg.inv(a)
        d = (frac[:, None, :] - frac[None, :, :]) % 1.0
        r = np.linalg.norm((d[:, :, None, :] + shifts[None, None]) @ a, axis=-1)  # i, j, image
        pairs = np.count_nonzero((r >= lo) & (r <= hi)) / 2  # each unordered pair twice (i-j, j-i)
        area = abs(np.linalg.det(a))
        g.append(pairs / (n * (n - 1) / 2 * math.pi * (hi**2 - lo**2) / area))
    return np.asarray(g)


def subset(ds: xr.Dataset, first: int, stop: int, ragged: dict[str, str]) -> xr.Dataset:
    """Snapshots first..stop-1 of a file with ragged dimensions (dim -> per-snapshot count)."""
    out = ds.isel(snapshot=slice(first, stop))
    for dim, count in ragged.items():
        offsets = np.concatenate([[0], np.cumsum(ds[count].values)])
        out = out.isel({dim: slice(int(offsets[first]), int(offsets[stop]))})
    return out


def snapshot_inputs(sim: Path, work: Path, log: Path, cfg: Settings) -> tuple[list[dict], dict, dict]:
    """The stages on one dense run; returns the decorrelation rows of (c-f), the full-run
    values and the CPU seconds per stage."""
    d = work / sim.stem
    d.mkdir(exist_ok=True)
    tiles, clusters, coarse, potential = (d / f"{n}.nc" for n in ("tiles", "clusters", "coarse", "potential"))
    cpu = {
        "tile": stage(["tile", str(sim), "--max-unplaced-force-fraction", "0.05", "--out", str(tiles)], log)
    }
    cpu["clusters"] = stage(
        ["clusters", str(sim), str(tiles), *CLUSTERS.split(), "--out", str(clusters)], log
    )
    cpu["coarse-grain"] = stage(
        ["coarse-grain", str(tiles), "--l-bin", str(L_BIN), "--seed", "1", "--out", str(coarse)], log
    )
    cpu["potential"] = stage(
        ["potential", str(coarse), "--tiles", str(tiles), *POTENTIAL.split(), "--out", str(potential)], log
    )
    step = DENSE["snapshot"]
    rows, full = [], {}
    with xr.open_dataset(clusters) as ds:
        hump = hump_of(ds, cfg)
        s, _, counts, _ = snapshot_curves(ds, "force", float(ds.attrs["smoothing_force"]))
        s_real, _, counts_real, _ = snapshot_curves(ds, "real")
    s_h = hump["s_h"] if math.isfinite(hump["s_h"]) else 1.0
    nc = counts[:, int(np.argmin(abs(s - s_h)))]
    nc_real = counts_real[:, int(np.argmin(abs(s_real - S_REAL)))]
    full["d: s_h"], full["d: depth"] = (hump["s_h"], hump["s_h_err"]), (hump["depth"], hump["depth_err"])
    lo, hi = shoulder_window(L_BIN, cfg)
    per_snapshot = (
        (f"c: N_c(s = {S_REAL:g} a), real space", nc_real),
        (f"d: N_c(s* = {s_h:.2f})", nc),
        ("e: g* over the shoulder window", window_pairs(coarse, lo, hi)),
        ("f: g* over the fit range", window_pairs(coarse, L_BIN, FIT_H_MAX)),  # what c2's fit reads
    )
    for name, x in per_snapshot:
        t = integrated_time(x)
        g, e = t.strain(step)
        rows.append(
            {
                "input": name,
                "method": "tau_int per snapshot",
                "n": len(x),
                "inefficiency": 2 * t.tau,
                "strain": g,
                "strain_err": e,
                "sd": float(np.std(x)),
                "mean": float(np.mean(x)),
            }
        )
    with xr.open_dataset(potential) as ds:
        full["e: V* - V*_null"] = shoulder_of(ds, cfg)[:2]
        full["f: c2"] = _c2(ds)
    # batches of consecutive snapshots through coarse-grain and potential
    with xr.open_dataset(tiles) as ds:
        ds.load()
    n_snap = ds.sizes["snapshot"]
    batch = max(MIN_BATCH, n_snap // BATCHES)
    values = {"e: V* - V*_null (batches)": [], "f: c2 (batches)": []}
    cpu["potential per batch"] = []
    for b, first in enumerate(range(0, n_snap - batch + 1, batch)):
        bt, bc, bp = (d / f"b{batch}_{b}_{n}.nc" for n in ("tiles", "coarse", "potential"))
        subset(ds, first, first + batch, {"vertex": "vertex_count", "edge": "edge_count"}).to_netcdf(bt)
        stage(["coarse-grain", str(bt), "--l-bin", str(L_BIN), "--seed", "1", "--out", str(bc)], log)
        cpu["potential per batch"].append(
            stage(["potential", str(bc), "--tiles", str(bt), *POTENTIAL.split(), "--out", str(bp)], log)
        )
        with xr.open_dataset(bp) as p:
            values["e: V* - V*_null (batches)"].append(shoulder_of(p, cfg)[:2])
            values["f: c2 (batches)"].append(_c2(p))
    for name, got in values.items():
        v, e = np.array(got).T
        try:
            ineff, ineff_err = batch_inefficiency(v, e)
        except ValueError:
            ineff, ineff_err = math.nan, math.nan
        rows.append(
            {
                "input": name,
                "method": f"batches of {batch} snapshots",
                "n": len(v),
                "inefficiency": ineff,
                "strain": ineff / 2 * step,
                "strain_err": ineff_err / 2 * step,
                "sd": float(np.sqrt(np.nanmean(e**2) * batch)),
                "mean": float(np.nanmean(v)),
            }
        )
    cpu["potential per batch"] = float(np.mean(cpu["potential per batch"]))
    return rows, full, cpu


def _c2(ds) -> tuple[float, float]:
    """c2 of the LJ + Gaussian fit and its statistical error (the fit covariance, whose V* errors
    come from the bootstrap over snapshots: the error of independent snapshots)."""
    models = [str(m) for m in ds["model"].values]
    k = models.index("lj_gauss")
    return float(ds["c2_model"].values[k]), float(ds["c2_model_err"].values[k])


def variance_factor(interval: float, g: float) -> float:
    """D coth(D / 2 g): strain per independent sample of an exponential correlation g sampled every D."""
    x = interval / (2 * g)
    return interval / math.tanh(x) if x < 350 else interval


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--seg0", type=Path, help="the study's segment 0 (sim/seg0 of its results: {key}.nc, {key}.end.nc)"
    )
    ap.add_argument("--work", type=Path, default=OUT / "decorrelation", help="dense runs and stage outputs")
    ap.add_argument("--unresolved", type=Path, help="rewrite this unresolved.md with the measured figures")
    ap.add_argument("--states", nargs="+", help="run keys of STATES to use (default: all)")
    ap.add_argument("--quick", action="store_true", help="one N = 500 run from a random start, strain 1.4")
    args = ap.parse_args(argv)
    if not args.quick and args.seg0 is None:
        ap.error("--seg0 is needed (or --quick)")
    work = (args.work / "quick" if args.quick else args.work).resolve()
    states = STATES[:1] if args.quick else [s for s in STATES if args.states is None or s[0] in args.states]
    sim_cpu = simulate(work, args.seg0, args.quick, states)
    known = sim_cpu
    cfg = Settings()
    series, snaps, costs, fulls = [], [], [], []
    for key, phi, sigma, where, _ in states:
        sim = work / f"{key}.nc"
        label = {"state": f"({phi:g}, {sigma:g}) {where}"}
        rows, production = series_inputs(sim)
        series += [label | r for r in rows]
        rows, full, cpu = snapshot_inputs(sim, work, work / f"{key}.stages.log", cfg)
        snaps += [label | r for r in rows]
        fulls += [label | {"value": k, "mean": v[0], "err": v[1]} for k, v in full.items()]
        with xr.open_dataset(sim) as ds:
            n_snap, out_s = ds.sizes["snapshot"], float(ds.attrs["timing_output"])
        per_snapshot = (cpu["tile"] + cpu["clusters"] + cpu["coarse-grain"] + cpu["potential"]) / n_snap
        costs.append(
            label
            | {
                "sim CPU s / strain": known.get(key, math.nan) / (production + DENSE["transient"]),
                "output s / strain": out_s / (production + DENSE["transient"]),
                "snapshots": n_snap,
                **{f"{k} CPU s": v for k, v in cpu.items()},
                "analysis CPU s / snapshot": per_snapshot,
            }
        )
    fmt = lambda v: f"{v:.3g}" if isinstance(v, float) else str(v)  # noqa: E731
    pre = machine_line("stages at nice 10, one thread each")
    write_table(
        OUT / "decorrelation_series.csv", series, "Decorrelation strain of the time-series inputs", fmt, pre
    )
    write_table(
        OUT / "decorrelation_snapshots.csv", snaps, "Decorrelation strain of the snapshot inputs", fmt
    )
    write_table(OUT / "decorrelation_values.csv", fulls, "Full-run values of the dense runs", fmt)
    write_table(OUT / "decorrelation_cost.csv", costs, "CPU cost of the dense runs and their stages", fmt)
    print_per_cpu_hour(series, snaps, costs, fmt)
    parts = part_decorrelation(series, snaps)
    print_parts(parts, costs, fmt)
    if args.unresolved:
        rewrite_unresolved(args.unresolved, parts, costs)
    return 0


#: the claim parts and the inputs (row names' starts) their errors rest on
PARTS = {
    "a": ("a: eta_r",),
    "b": ("b: z^3", "b: z^4"),
    "c": ("c: N_c", "d: N_c"),
    "d": ("d: N_c",),
    "e": ("e: g*",),
    "f": ("f: c2", "f: g*"),
}
CANDIDATES = (0.05, 0.1, 0.2, 0.5)  # snapshot intervals compared (strain)
RECOMMENDED = {"sample": 0.01, "snapshot": 0.1}
RECORD_TRANSIENT = 1.0  # the record's transient strain (sweeps/paper.yaml)
RECORD_FLOWING_RUNS = 30  # flowing runs of one seed in the record (progress.md)


def part_decorrelation(series, snaps) -> dict:
    """Per claim part the longest decorrelation strain of its inputs over the states (the
    conservative one: a sampling chosen by it is dense enough for every state)."""
    rows = [r for r in series if r["sampling"] == "dense"] + snaps
    out = {}
    for part, starts in PARTS.items():
        mine = [r for r in rows if r["input"].startswith(starts) and math.isfinite(r["strain"])]
        worst = max(mine, key=lambda r: r["strain"])
        out[part] = {
            "strain": worst["strain"],
            "err": worst["strain_err"],
            "input": worst["input"],
            "state": worst["state"],
            "snapshot": part not in ("a", "b"),
        }
    return out


def sampling_ratios(part: dict, costs, interval: float) -> tuple[float, float]:
    """(production strain needed at `interval` over today's, error at one CPU-hour over today's),
    with the simulator and analysis costs averaged over the measured states."""
    g = part["strain"]
    sim = float(np.mean([c["sim CPU s / strain"] for c in costs]))
    snap = float(np.mean([c["analysis CPU s / snapshot"] for c in costs]))
    if not part["snapshot"]:  # the time series: samples cost next to nothing
        strain = variance_factor(interval, g) / variance_factor(TODAY["sample"], g)
        return strain, math.sqrt(strain)
    strain = variance_factor(interval, g) / variance_factor(TODAY["snapshot"], g)
    cost = (sim + snap / interval) / (sim + snap / TODAY["snapshot"])
    return strain, math.sqrt(strain * cost)


def print_parts(parts, costs, fmt) -> None:
    rows = []
    for part, p in parts.items():
        row = {
            "part": part,
            "longest input": f"{p['input']} at {p['state']}",
            "decorrelation strain": f"{p['strain']:.3g} ± {p['err']:.2g}",
        }
        for i, d in enumerate(CANDIDATES if p["snapshot"] else (0.001, 0.01, 0.02, 0.05)):
            strain, err = sampling_ratios(p, costs, d)
            row[f"interval {i + 1}: strain, err/CPU-h"] = f"{d:g}: {strain:.2f}, {err:.2f}"
        rows.append(row)
    title = "Per claim part, over today's: production strain and error at one CPU-hour, by interval"
    write_table(
        OUT / "decorrelation_parts.csv",
        rows,
        title,
        fmt,
        "sample interval for a, b; snapshot interval for c-f",
    )


def rewrite_unresolved(page: Path, parts: dict, costs) -> None:
    """docs/reproduction/paper/unresolved.md: the record's table (sweeps/paper_study.py, its first six
    columns, kept) and the production strain and CPU-hours each part needs at the recommended
    snapshot interval, from the measured decorrelation strains."""
    lines = page.read_text().splitlines()
    head = next(i for i, line in enumerate(lines) if line.startswith("| part |"))
    table = []
    for line in lines[head + 2 :]:
        if not line.startswith("|"):
            break
        table.append([c.strip() for c in line.strip("|").split(" | ")][:6])
    # the record's cost: CPU h = ((strain + transient) c0 + c1) / 3600, fitted to its rows
    done = [(float(r[4]), float(r[5])) for r in table if r[4].replace(".", "").isdigit()]
    a = np.array([[x + RECORD_TRANSIENT, 1.0] for x, _ in done])
    c0, c1 = np.linalg.lstsq(a, np.array([3600 * y for _, y in done]), rcond=None)[0]
    snap = float(np.mean([c["analysis CPU s / snapshot"] for c in costs]))
    extra = RECORD_FLOWING_RUNS * snap * (1 / RECOMMENDED["snapshot"] - 1 / TODAY["snapshot"])
    rows = []
    for r in table:
        p = parts[r[0][0]]
        ratio = sampling_ratios(
            p, costs, RECOMMENDED["snapshot"] if p["snapshot"] else RECOMMENDED["sample"]
        )[0]
        need = float(r[4]) * ratio if r[4].replace(".", "").isdigit() else math.nan
        cpu = ((need + RECORD_TRANSIENT) * (c0 + (extra if p["snapshot"] else 0.0)) + c1) / 3600
        rests = f"{p['input']} at {p['state']}: {p['strain']:.2g} ± {p['err']:.1g}"
        rows.append(
            r
            + [
                f"{need:.3g}" if math.isfinite(need) else "-",
                f"{cpu:.3g}" if math.isfinite(cpu) else "-",
                rests,
            ]
        )
    interval = RECOMMENDED["snapshot"]
    longest = max(p["strain"] for p in parts.values() if p["snapshot"])
    half = TODAY["snapshot"] / 2
    shortest = min(p["strain"] for p in parts.values() if not p["snapshot"])
    intro = (
        "The first six columns are the paper-size record's (statistics version 2, written by "
        "`sweeps/paper_study.py --record`): each part not resolved with an error too large, and the "
        "production strain at which its open components would be decided, the error falling as "
        f"strain^-1/2 at today's sampling (snapshots every {TODAY['snapshot']:g}, samples every "
        f"{TODAY['sample']:g} strain). The last three columns rest on the decorrelation strains measured "
        'at N = 2000 (`python benchmarks/decorrelation.py`; benchmarks/README.md, "Samples worth their '
        f'cost"). Every snapshot input decorrelates within {longest:.2g} strain, so snapshots every '
        f"{TODAY['snapshot']:g} are independent or nearly so (a statistical inefficiency of at most "
        f"coth({half:g} / {longest:.2g}) = {1 / math.tanh(half / longest):.2f}) "
        f"and the record's errors stand; snapshots every {interval:g} "
        "give each unit of strain more independent ones, and the strain a part needs falls by "
        "[D coth(D / 2 g)] / [0.5 coth(0.25 / g)], D the interval and g the longest decorrelation strain of "
        "the part's inputs over the three measured states (last column). The time series (a, b) are "
        f"sampled densely enough already (every {TODAY['sample']:g} against {shortest:.2g} strain or more): "
        "their strain does not change. CPU-hours: the record's cost per strain "
        f"({c0:.0f} CPU s per unit strain over its flowing runs and {c1:.0f} s in its jammed ones, fitted to "
        f"its column) plus the analysis of the extra snapshots ({snap:.2f} CPU s each, "
        f"{RECORD_FLOWING_RUNS} flowing runs). What rests on the measurement: one seed, three state "
        "points ((0.76, 2), (0.79, 10), (0.80, 5); a part's open components at other stresses, e.g. c1's "
        "sigma 0.5 and 1, are assumed to decorrelate alike) and 4-8 strain each, so each decorrelation "
        "strain is uncertain by the error beside it; near DST g*(h) is uncorrelated already between "
        "snapshots 0.05 apart, and its 0.025 is the bound half an interval gives. Not used here: the "
        "batch scatter of V* - V*_null over the shoulder window is 0.08-0.10 of its stage error squared "
        "(the bound for fully correlated bins is conservative by about 3 in standard deviation), so "
        "the e rows overstate the strain; statistics version 3 defines that error and keeps it."
    )
    text = [
        "# What the record leaves open, and the production strain to decide it",
        "",
        intro,
        "",
        "| part | decisive value ± error | test | components still open | production strain to decide "
        "them (now 2) | CPU h per seed at that strain | production strain with snapshots every "
        f"{interval:g} | CPU h per seed there | rests on (input, state, decorrelation strain) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    text += ["| " + " | ".join(r) + " |" for r in rows]
    page.write_text("\n".join(text) + "\n")
    print(f"\n{page} rewritten")


def print_per_cpu_hour(series, snaps, costs, fmt) -> None:
    """Error at one CPU-hour of a run, today's sampling against the best interval for the input."""
    rows = []
    cost = {c["state"]: c for c in costs}
    for r in [s for s in series if s["sampling"] == "dense"] + snaps:
        c = cost[r["state"]]
        per_strain, snap_cost, g = c["sim CPU s / strain"], c["analysis CPU s / snapshot"], r["strain"]
        snapshot_input = not r["input"].startswith(("a", "b"))
        if not (math.isfinite(g) and g > 0 and math.isfinite(per_strain)):
            continue

        def err(interval, snap_interval, sd=r["sd"], g=g, sim=per_strain, snap=snap_cost):
            return sd * math.sqrt(variance_factor(interval, g) * (sim + snap / snap_interval) / 3600)

        grid = np.geomspace(0.01, 2.0, 200)
        best = min(grid, key=lambda d: variance_factor(d, g) * (per_strain + snap_cost / d))
        if snapshot_input:
            before, after = err(TODAY["snapshot"], TODAY["snapshot"]), err(best, best)
        else:
            best = min(TODAY["sample"], g)
            before, after = err(TODAY["sample"], TODAY["snapshot"]), err(best, TODAY["snapshot"])
        rows.append(
            {
                "state": r["state"],
                "input": r["input"],
                "decorrelation strain": g,
                "best interval": best,
                "err / CPU-h today": before,
                "err / CPU-h best": after,
                "ratio": after / before,
            }
        )
    write_table(
        OUT / "decorrelation_per_cpu_hour.csv", rows, "Error of each input at one CPU-hour of its run", fmt
    )


if __name__ == "__main__":
    sys.exit(main())
