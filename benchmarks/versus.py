"""Whole runs of two commits side by side: CPU s per strain of `simulate` at
the same state points, random start included.

    python benchmarks/versus.py BEFORE [AFTER] [--quick] [--runs NAME ...]

Each commit is checked out in its own git worktree under benchmarks/out/versus/ (AFTER defaults
to the working tree itself) and runs `python -m forcespace simulate` with its own defaults, one
thread. The two commits' runs of a state point run at the same time, one per core, so that both
see the same machine load; the CPU time of each process (user + system, from wait4) over its
final strain is the cost. The table gives the ratio after/before, the steps per strain, eta_r of
the production part (time average) and the stop reason, with the CPU model and the load average.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import xarray as xr
from step_error import machine_line

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
OUT = HERE / "out" / "versus"

#: the whole runs compared: (name, arguments)
RUNS = {
    "flow_2000": "--phi 0.78 --sigma 2 --n 2000 --strain 1.2 --transient-strain 0.2 --seed 1",
    "jamming_2000": "--phi 0.80 --sigma 5 --n 2000 --strain 3 --transient-strain 0.5 --seed 1",
    "flow_500": "--phi 0.78 --sigma 2 --n 500 --strain 3 --transient-strain 1 --seed 1",
    "jamming_500": "--phi 0.80 --sigma 5 --n 500 --strain 3 --transient-strain 1 --seed 1",
}
QUICK = {
    "flow_500": "--phi 0.78 --sigma 2 --n 500 --strain 0.1 --transient-strain 0.05 --seed 1",
}


def checkout(commit: str) -> Path:
    tree = OUT / commit
    if not tree.exists():
        OUT.mkdir(parents=True, exist_ok=True)
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), commit], check=True)
    return tree


def start(tree: Path, args: str, out: Path):
    env = dict(os.environ, PYTHONPATH=str(tree / "src"), OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    env["OMP_THREAD_LIMIT"] = "1"
    cmd = [sys.executable, "-m", "forcespace", "simulate", *args.split(), "--out", str(out)]
    log = open(out.with_suffix(".log"), "w")
    return subprocess.Popen(cmd, env=env, cwd=tree, stdout=log, stderr=subprocess.STDOUT)


def production_eta(path: Path, transient: float) -> float:
    with xr.open_dataset(path) as ds:
        s, t = ds["strain"].values, ds["time"].values
        k = s >= transient
        return (
            float(ds.attrs["sigma"] * (t[k][-1] - t[k][0]) / (s[k][-1] - s[k][0])) if k.sum() > 1 else np.nan
        )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("before")
    ap.add_argument("after", nargs="?", default=None, help="a commit; default: this working tree")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--runs", nargs="+", default=None)
    ap.add_argument("--after-args", default="", help="flags added to the after runs (a candidate setting)")
    ap.add_argument("--strain", type=float, default=None, help="every run's strain target (a shorter run)")
    args = ap.parse_args(argv)
    runs = QUICK if args.quick else RUNS
    names = args.runs or list(runs)
    trees = {"before": checkout(args.before), "after": checkout(args.after) if args.after else ROOT}
    labels = {
        "before": args.before,
        "after": (args.after or "working tree") + (f" {args.after_args}" if args.after_args else ""),
    }
    print(machine_line())
    print(
        "\n| run | code | CPU s | strain | CPU s / strain | after / before | steps / strain | eta_r | stop |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for name in names:
        run_args = (runs | RUNS)[name]
        if args.strain:
            run_args = re.sub(r"--strain \S+", f"--strain {args.strain:g}", run_args)
        transient = float(run_args.split("--transient-strain")[1].split()[0])
        procs = {}
        for which, tree in trees.items():
            out = OUT / f"{name}_{which}.nc"
            extra = f" {args.after_args}" if which == "after" and args.after_args else ""
            procs[start(tree, run_args + extra, out).pid] = (which, out)
        rows = {}
        t0 = time.time()
        while procs:
            pid, status, usage = os.wait4(-1, 0)
            if pid not in procs:
                continue
            which, out = procs.pop(pid)
            if status != 0:
                print(f"{name} {which}: exit status {status}, see {out.with_suffix('.log')}")
                continue
            with xr.open_dataset(out) as ds:
                strain, steps, stop = (
                    float(ds.attrs["final_strain"]),
                    int(ds.attrs["steps"]),
                    ds.attrs["stop_reason"],
                )
            cpu = usage.ru_utime + usage.ru_stime
            rows[which] = dict(cpu=cpu, strain=strain, rate=cpu / strain, steps=steps / strain, stop=stop,
                               eta=production_eta(out, transient))  # fmt: skip
        for which in ("before", "after"):
            if which not in rows:
                continue
            r = rows[which]
            ratio = r["rate"] / rows["before"]["rate"] if "before" in rows else np.nan
            print(
                f"| {name} | {labels[which]} | {r['cpu']:.0f} | {r['strain']:.3f} | {r['rate']:.1f} "
                f"| {ratio:.3f} | {r['steps']:.0f} | {r['eta']:.1f} | {r['stop']} |"
            )
        print(f"<!-- {name}: {time.time() - t0:.0f} s wall; {machine_line()} -->", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
