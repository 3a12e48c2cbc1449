"""The tuned contact-stiffness rule's miss rate (docs/contact_model.md "The tuned rule").

A seed scan: for each state point and seed, one tuned run from a random start (strain 2, transient 1,
overlap_target 0.03 a), and the production's largest overlap over the target. The rule promises
that it exceeds the target in one run in ten (simulate.stiffness.BOUND_QUANTILE); the table gives,
per state point, the ratio per seed, the frozen kn, and the fraction above the target and above
(1 + overlap_tolerance) x target with its binomial probability under a 0.1 miss rate.

`--rule before` runs the rule's first version (mean + z std of q over the trailing
0.4 strain, Gaussian-Gumbel z) in place of the library's (block maxima, simulate.stiffness), for
the before/after comparison.
Runs go one at a time in this process; each run's row and time series (strain, max_overlap, kn)
are kept in OUT, so an interrupted scan continues where it stopped.

    .venv/bin/python benchmarks/tuned_rule.py [--quick] [--rule after|before] [--n 100] [--seeds 1-10]
"""

from __future__ import annotations

import argparse
import bisect
import io
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

import forcespace.simulate.run as run_module
from forcespace.simulate import stiffness
from forcespace.simulate.params import ModelParameters, RunParameters

ROOT = Path(__file__).resolve().parents[1]


POINTS = [(0.76, 1.0), (0.78, 5.0)]
TARGET = 0.03


#: the first version's trailing window (strain)
BEFORE_WINDOW = 0.4


def _before_adapted_kn(model, kn, ts, production):
    """The first version's step: kn_target = (mean(q) + z std(q)) / target over the trailing 0.4 strain."""
    strain = ts["strain"]
    now = strain[-1]
    dstrain = now - strain[-2] if len(strain) > 1 else now
    first = max(
        bisect.bisect_right(strain, now - BEFORE_WINDOW - 1e-12),
        bisect.bisect_left(strain, model.kn_start_strain - 1e-12),
    )
    q = np.asarray(ts["max_overlap"][first:]) * np.asarray(ts["kn"][first:])
    if not q.max() > 0:
        return kn
    if production < 2:
        z = 0.0
    else:
        a = math.sqrt(2 * math.log(production))
        z = a - math.log(-math.log(stiffness.BOUND_QUANTILE)) / a
    kn_target = (q.mean() + z * q.std()) / model.overlap_target
    return kn + (kn_target - kn) * min(1.0, dstrain / model.kn_memory_strain)


def run_one(phi, sigma, n, seed, strain, transient, window=None):
    extra = {} if window is None else {"kn_window_strain": window}
    model = ModelParameters(contact_stiffness="tuned", overlap_target=TARGET, **extra)
    p = RunParameters(
        phi=phi, sigma=sigma, model=model, n=n, strain=strain, transient_strain=transient, seed=seed
    )
    cpu = time.process_time()
    ds = run_module.simulate(p, progress=io.StringIO())
    cpu = time.process_time() - cpu
    a = ds.attrs
    row = {
        "phi": phi,
        "sigma": sigma,
        "n": n,
        "seed": seed,
        "stop": str(a["stop_reason"]),
        "ratio": float(a["production_max_overlap"]) / TARGET,
        "kn": float(a["kn"]),
        "flag": int(a["overlap_above_target"]),
        "tolerance": float(model.overlap_tolerance),
        "cpu": cpu,
    }
    series = {k: np.asarray(ds[k].values, float) for k in ("strain", "max_overlap", "kn")}
    return row, series


def binom_tail(k, n, p=0.1):
    """P(X >= k) for X ~ Binomial(n, p)."""
    return sum(math.comb(n, j) * p**j * (1 - p) ** (n - j) for j in range(k, n + 1))


def table(rows):
    lines = [
        "| phi | sigma/sigma0 | N | rule | seeds | largest overlap / target, per seed "
        "| kn frozen (F0/a), min-median-max | median ratio | runs that jammed | above target "
        "| P(>= that \\| 0.1) | above (1+tol) target | below 0.6 | CPU s a run |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    keys = sorted({(r["phi"], r["sigma"], r["n"], r["rule"]) for r in rows})
    for phi, sigma, n, rule in keys:
        rs = sorted((r for r in rows if (r["phi"], r["sigma"], r["n"], r["rule"]) == (phi, sigma, n, rule)),
                    key=lambda r: r["seed"])  # fmt: skip
        seeds = f"{rs[0]['seed']}-{rs[-1]['seed']}" if len(rs) > 1 else str(rs[0]["seed"])
        per = ", ".join(f"{r['ratio']:.2f}" + ("" if r["stop"] == "strain" else " (jam)") for r in rs)
        cpus = [r["cpu"] for r in rs]
        rs = [r for r in rs if r["stop"] == "strain"]  # the statistics: the runs that reached the strain
        ratios = np.array([r["ratio"] for r in rs])
        kns = np.array([r["kn"] for r in rs])
        above, m = int(np.sum(ratios > 1.0)), len(rs)
        tol = rs[0]["tolerance"]
        lines.append(
            f"| {phi:g} | {sigma:g} | {n} | {rule} | {seeds} | {per} "
            f"| {kns.min():.3g}-{np.median(kns):.3g}-{kns.max():.3g} "
            f"| {np.median(ratios):.2f} | {len(cpus) - m} | {above}/{m} | {binom_tail(above, m):.2f} "
            f"| {int(np.sum(ratios > 1 + tol))}/{m} | {int(np.sum(ratios < 0.6))}/{m} "
            f"| {np.mean(cpus):.1f} |"
        )
    return "\n".join(lines)


def seed_list(text):
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="N = 100, seeds 1-2, both points (about 15 CPU s)")
    ap.add_argument("--rule", choices=["after", "before"], default="after")
    ap.add_argument(
        "--window",
        type=float,
        help='kn_window_strain of the after rule (default: the library\'s); rule label "blocks, window W"',
    )
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--seeds", default="1-10", help="a range, e.g. 1-10")
    ap.add_argument("--strain", type=float, default=2.0)
    ap.add_argument("--transient", type=float, default=1.0)
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "out" / "tuned_rule")
    ap.add_argument("--table-only", action="store_true", help="print the table of the rows in OUT at --n")
    args = ap.parse_args(argv)
    if args.quick:
        args.n, args.seeds = 100, "1-2"
    args.out.mkdir(parents=True, exist_ok=True)
    rows_path = args.out / "rows.json"
    rows = json.loads(rows_path.read_text()) if rows_path.exists() else []
    if not args.table_only:
        if args.rule == "before":
            run_module.adapted_kn = _before_adapted_kn
        if args.window is not None and args.rule == "after":
            args.rule = f"blocks, window {args.window:g}"
        done = {(r["phi"], r["sigma"], r["n"], r["seed"], r["rule"]) for r in rows}
        for phi, sigma in POINTS:
            for seed in seed_list(args.seeds):
                key = (phi, sigma, args.n, seed, args.rule)
                if key in done:
                    continue
                window = None if args.rule in ("after", "before") else args.window
                row, series = run_one(phi, sigma, args.n, seed, args.strain, args.transient, window)
                row["rule"] = args.rule
                rows.append(row)
                stem = args.rule.replace(", ", "_").replace(" ", "")
                np.savez(args.out / f"{stem}_phi{phi}_sigma{sigma}_n{args.n}_seed{seed}.npz", **series)
                rows_path.write_text(json.dumps(rows, indent=1))
                print(
                    f"{key}: {row['ratio']:.3f} x target, kn {row['kn']:.4g}, {row['cpu']:.1f} CPU s",
                    flush=True,
                )
    sel = [r for r in rows if r["n"] == args.n]
    print(table(sel))
    return 0


if __name__ == "__main__":
    sys.exit(main())
