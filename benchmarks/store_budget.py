"""The study store's bytes per kind, per snapshot and per run, and the whole paper-size study against
the budget (benchmarks/README.md "Study store"; docs/design.md "The study store").

From a results directory of segment-0 runs analysed in the segment layout and its store export:
each stored kind of each run split into a part per file and a part per snapshot (the file packed
with its first snapshot and with all of them: per snapshot = the difference over the snapshots
between), the time series per unit strain, then a run of the paper's protocol (sweeps/paper.yaml:
strain 11, transient 1, a snapshot every 0.1, segments of 2). The study: 3 seeds x 40 runs at
N = 2000 and 40 at N = 500, the jammed ones at the strain they jammed at (JAMMED), and the MD.

    python benchmarks/store_budget.py --results RESULTS --store STORE \\
        [--n500 RESULTS_500] [--md BISECTIONS]

--n500: a results directory of N = 500 runs (the default run's): their clusters.nc as curves and
their end states, as stored. --md: a directory of md_bisect outputs (KEY/seedS/rhoR/, as
benchmarks/md_cost.py writes them): each bisection's files whole and as the store keeps them
(boundary.nc; the Fig. 10 runs T0.2.nc and T1.5.nc of the N = 2000 bisection).
"""

from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

import numpy as np
import xarray as xr

from forcespace.store import layout, packing
from forcespace.store.export import md_kind
from forcespace.store.reductions import counts_of, curves_of, start_state_of
from forcespace.store.segments import stored_segment

#: the paper's protocol (sweeps/paper.yaml) and the study (3 seeds x 40 runs at N = 2000, one x 40
#: at N = 500, 8 stresses a phi)
STRAIN, TRANSIENT, SNAPSHOT, SEGMENT = 11.0, 1.0, 0.1, 2.0
SEEDS_2000, RUNS, SIGMAS = 3, 40, 8
#: the MD of sweeps/paper.yaml: two potentials x six densities x three seeds, md_bisect each; Fig. 10
#: draws two runs (T 0.2 and 1.5) of each potential's N = 2000 bisection, first seed
MD_N, MD_POTENTIALS, MD_SEEDS = (1000, 2000, 3000, 4000, 6000, 8000), 2, 3
FIGURE_RUNS = ("T0.2.nc", "T1.5.nc")
#: runs that jam, at the strain they jammed at (docs/reproduction/paper/progress.md, the study before
#: store-2: seed 1 at N = 2000, and N = 500), by (N, phi, sigma); phi 0.80 at sigma 100, N = 2000, was
#: at strain 0.04 and counted at 1 (every higher stress jammed sooner). Other seeds: not counted.
JAMMED = {
    (2000, 0.80, 10): 1.31, (2000, 0.80, 20): 0.17, (2000, 0.80, 50): 0.03, (2000, 0.80, 100): 1.0,
    (500, 0.79, 20): 1.55, (500, 0.79, 50): 0.17, (500, 0.79, 100): 0.14,
    (500, 0.80, 5): 1.20, (500, 0.80, 10): 1.96, (500, 0.80, 20): 0.08, (500, 0.80, 50): 0.04,
    (500, 0.80, 100): 0.06,
}  # fmt: skip


def packed_bytes(ds: xr.Dataset) -> int:
    with tempfile.TemporaryDirectory() as tmp:
        target = Path(tmp) / "x.nc"
        packing.pack(ds, target)
        return sum(p.stat().st_size for p in packing.packed_files(target))


def split(ds: xr.Dataset) -> tuple[float, float]:
    """(bytes per file, bytes per snapshot) of a reduced per-snapshot file."""
    n = ds.sizes["snapshot"]
    whole, one = packed_bytes(ds), packed_bytes(ds.isel(snapshot=slice(0, 1)))
    per = (whole - one) / (n - 1)
    return one - per, per


def end_state_bytes(ds: xr.Dataset) -> int:
    """An end state as the store keeps it (store-3): without the time series its segments hold."""
    return packed_bytes(ds.drop_vars([n for n, v in ds.data_vars.items() if v.dims == ("sample",)]))


def run_bytes(mean: dict, strain: float) -> dict:
    """A run of the paper's protocol to `strain` (its jam, or STRAIN), by kind."""
    snapshots = max(0, math.floor((strain - TRANSIENT) / SNAPSHOT + 1e-9) + 1)
    segments = max(1, math.ceil(strain / SEGMENT - 1e-9))
    return {
        "curves": segments * mean["curves"][0] + snapshots * mean["curves"][1],
        "counts": segments * mean["counts"][0] + snapshots * mean["counts"][1],
        "segment time series": strain * mean["series"][1],
        "end state (the continuation's start)": mean["end_state"][0],
        # all but a phi's highest stress start from the stress below's end state
        "step-up start": (SIGMAS - 1) / SIGMAS * mean["start_state"][0],
    }


def segment_strain(seg: xr.Dataset) -> float:
    return float(seg.attrs["segment_end_strain"]) - float(seg.attrs.get("segment_start_strain", 0.0))


def measure_2000(results: Path, index: dict) -> dict:
    rows = {"curves": [], "counts": [], "series": [], "end_state": [], "start_state": []}
    for key in sorted(index["runs"]):
        c = curves_of(packing.read_raw(results / f"clusters/seg0/{key}.nc"))
        rows["curves"].append(split(c))
        rows["counts"].append(split(counts_of(packing.read_raw(results / f"coarse/seg0/{key}.nc"))))
        seg = packing.read_raw(results / f"sim/seg0/{key}.nc")
        rows["series"].append((0.0, packed_bytes(stored_segment(seg)) / segment_strain(seg)))
        end = packing.read_raw(results / f"sim/seg0/{key}.end.nc")
        rows["end_state"].append((end_state_bytes(end), 0.0))
        rows["start_state"].append((packed_bytes(start_state_of(end)), 0.0))
        print(f"{key}: {c.sizes['snapshot']} snapshots")
    return {k: np.mean(v, axis=0) for k, v in rows.items()}


def measure_500(results: Path, like: dict) -> dict:
    """N = 500: curves from the runs' clusters.nc, end states from their segments; the counts, the
    series per strain and the start state scaled as in `like` (N = 2000) where not measured."""
    curves, ends, starts, series = [], [], [], []
    for path in sorted(results.glob("clusters/*.nc")):
        ds = packing.read_raw(path)
        if ds.sizes.get("snapshot", 0) > 2:
            curves.append(split(curves_of(ds)))
    for path in sorted(results.glob("sim/seg*/*.end.nc")):
        end = packing.read_raw(path)
        ends.append(end_state_bytes(end))
        starts.append(packed_bytes(start_state_of(end)))
    for path in sorted(results.glob("sim/seg0/*.nc")):
        if not path.name.endswith(".end.nc"):
            seg = packing.read_raw(path)
            series.append(packed_bytes(stored_segment(seg)) / segment_strain(seg))
    out = dict(like)
    out["curves"] = np.mean(curves, axis=0)
    out["end_state"] = np.array([np.mean(ends), 0.0])
    out["start_state"] = np.array([np.mean(starts), 0.0])
    out["series"] = np.array([0.0, np.mean(series)])
    # the default run's sample interval is the paper's (0.01): its series per strain is the paper's
    print(f"N = 500: {len(curves)} clusters files, {len(ends)} end states")
    return out


def measure_md(root: Path) -> tuple[float, float]:
    """(bytes whole, bytes stored) of the paper's MD, from bisections at N 1000 and 2000, linear in N
    per job (frames of N particles), Fig. 10's runs from the N = 2000 bisections."""
    by_n: dict = {}
    figure = []
    for job in sorted(root.glob("*/seed*/rho*")):
        whole = sum(p.stat().st_size for p in job.iterdir() if p.is_file())
        kept = 0
        for p in job.iterdir():
            rel = f"md/{job.parent.parent.name}/{job.parent.name}/{job.name}/{p.name}"
            if md_kind(rel, set(), {f"md/{job.parent.parent.name}/{job.parent.name}"}) == "whole":
                kept += packed_bytes(packing.read_raw(p))
        n = round(float(job.name[3:]) * 1e4)  # rho in 1/h*^2 in the 100 x 100 box
        by_n.setdefault(n, []).append((whole, kept))
        if n == 2000:
            figure.append(sum(packed_bytes(packing.read_raw(job / name)) for name in FIGURE_RUNS))
    ns = sorted(by_n)
    whole = [np.mean([w for w, _ in by_n[n]]) for n in ns]
    kept = [np.mean([k for _, k in by_n[n]]) for n in ns]
    for n, w, k in zip(ns, whole, kept, strict=True):
        jobs = len(by_n[n])
        print(f"md_bisect job at N = {n}: {w / 1e6:.2f} MB whole, {k / 1e3:.1f} kB stored ({jobs} jobs)")
    slope, offset = np.polyfit(ns, whole, 1) if len(ns) > 1 else (whole[0] / ns[0], 0.0)
    jobs = MD_POTENTIALS * MD_SEEDS
    total_whole = jobs * sum(offset + slope * n for n in MD_N)
    total_kept = jobs * len(MD_N) * float(np.mean(kept)) + MD_POTENTIALS * float(np.mean(figure))
    return total_whole, total_kept


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", required=True)
    parser.add_argument("--store", required=True)
    parser.add_argument("--n500", default=None)
    parser.add_argument("--md", default=None)
    # the MD files the store keeps beside the bisections: state.nc per potential and seed, the
    # LAMMPS inputs per potential, as measured in the default run's store (bytes)
    parser.add_argument("--md-other", type=float, default=None, help="bytes of state.nc and inputs")
    args = parser.parse_args(argv)
    results, index = Path(args.results), layout.read_index(args.store)
    mean = measure_2000(results, index)
    print("kind: per file, per snapshot (per unit strain for the time series), bytes (mean over runs)")
    for k, (fixed, per) in mean.items():
        print(f"  {k}: {fixed:.0f}, {per:.0f}")
    run = run_bytes(mean, STRAIN)
    print("a run of the paper's protocol at N = 2000, strain 11:")
    for k, b in run.items():
        print(f"  {k}: {b / 1e6:.3f} MB")
    print(f"  the run: {sum(run.values()) / 1e6:.3f} MB (budget 1 MB)")
    means = {2000: mean}
    if args.n500:
        means[500] = measure_500(Path(args.n500), mean)
        print(f"  a run at N = 500, strain 11: {sum(run_bytes(means[500], STRAIN).values()) / 1e6:.3f} MB")
    phis, sigmas = (0.76, 0.77, 0.78, 0.79, 0.80), (0.5, 1, 2, 5, 10, 20, 50, 100)
    total = {}
    for n, m in means.items():
        full = sum(run_bytes(m, STRAIN).values())
        jammed = [JAMMED[(n, p, s)] for p in phis for s in sigmas if (n, p, s) in JAMMED]
        seed1 = (RUNS - len(jammed)) * full + sum(sum(run_bytes(m, e).values()) for e in jammed)
        seeds = SEEDS_2000 if n == 2000 else 1
        total[n] = seed1 + (seeds - 1) * RUNS * full  # other seeds: every run to strain 11
        print(
            f"N = {n}: {seeds} x {RUNS} runs, {len(jammed)} of seed 1's jammed: {total[n] / 1e6:.1f} MB "
            f"(all flowing: {seeds * RUNS * full / 1e6:.1f} MB)"
        )
    if args.md:
        whole, kept = measure_md(Path(args.md))
        kept += args.md_other or 0.0
        total["md"] = kept
        print(f"MD at the paper's size: {whole / 1e6:.0f} MB whole, {kept / 1e6:.2f} MB stored")
    study = sum(total.values()) + RUNS * (SEEDS_2000 + 1) * 5e3  # the index, about 5 kB a run
    print(f"the study: {study / 1e6:.1f} MB (budget 100 MB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
