"""The cost of a workflow's jobs, from Snakemake's benchmark files (results/benchmarks/RULE.tsv for
a rule of one job, RULE/WILDCARDS.tsv for the others; columns `s` wall and `cpu_time` CPU seconds).
A job resumed from a checkpoint writes its last part only, so a resumed run counts less than it
cost."""

from __future__ import annotations

import csv
from pathlib import Path

import pandas as pd


def job_cpu(tsv: Path) -> float:
    """CPU seconds of one finished job (NaN without its benchmark file)."""
    if not Path(tsv).exists():
        return float("nan")
    with open(tsv) as handle:
        return float(next(csv.DictReader(handle, delimiter="\t"))["cpu_time"])


def rule_costs(benchmarks: Path) -> pd.DataFrame:
    """Jobs, wall seconds and CPU seconds per rule of the benchmark files below `benchmarks`:
    columns rule, jobs, wall_s, cpu_s (one row a rule). A table of shape (rule, 4); wall_s and cpu_s in
    seconds of the machine, jobs a count (no unit of the physics)."""
    rows = []
    for tsv in sorted(Path(benchmarks).rglob("*.tsv")):
        table = pd.read_csv(tsv, sep="\t")
        rule = tsv.relative_to(benchmarks).parts[0].removesuffix(".tsv")
        cpu = float(table["cpu_time"].iloc[-1]) if "cpu_time" in table else float("nan")
        rows.append({"rule": rule, "wall_s": float(table["s"].iloc[-1]), "cpu_s": cpu})
    if not rows:
        return pd.DataFrame(columns=["rule", "jobs", "wall_s", "cpu_s"])
    df = pd.DataFrame(rows)
    out = df.groupby("rule").agg(jobs=("wall_s", "size"), wall_s=("wall_s", "sum"), cpu_s=("cpu_s", "sum"))
    return out.reset_index()


def md_runs(md: Path) -> dict:
    """The MD of the bisections below `md` (a results/md folder), from their boundary.nc files: a
    bisection is one job of rule md_bisect holding an anneal and one production per temperature it
    visits. Returns {"bisections", "runs", "lammps_processes", "cpu_s"}: counts, runs the
    productions (one per potential, density, replica and temperature), and the CPU seconds of its
    LAMMPS processes (anneal and production blocks)."""
    from forcespace.md.dataset import read_boundary

    out = {"bisections": 0, "runs": 0, "lammps_processes": 0, "cpu_s": 0.0}
    for path in sorted(Path(md).rglob("boundary.nc")):
        boundary = read_boundary(path)
        out["bisections"] += 1
        out["runs"] += boundary.sizes["temperature"]
        out["lammps_processes"] += boundary.sizes["lammps_process"]
        out["cpu_s"] += float(boundary["cpu_seconds"].sum())
    return out
