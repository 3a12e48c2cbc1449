"""Run every benchmark in benchmarks/ (each `benchmarks/*.py` except this one, the libraries
`_*.py`, and without --quick those in NEEDS_STUDY, which read a study's files), one after another.

    python benchmarks/run_all.py [--quick] [--only NAME ...]

Each benchmark runs in its own process on one core (OMP/BLAS threads limited to 1), prints its
tables and writes its CSV files to benchmarks/out/. `--quick` is passed on to every benchmark
(each keeps its quick mode under about two minutes). The exit code is non-zero when any failed.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
THREADS = ("OMP_THREAD_LIMIT", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
SINGLE_CORE = dict.fromkeys(THREADS, "1")
#: benchmarks whose full mode needs a study's files, or (md_cost.py) hours of MD with subcommands
#: (benchmarks/README.md says how to run them); their quick mode makes a study of its own, or says
#: it has none
NEEDS_STUDY = {"decorrelation.py", "md_cost.py"}


def benchmarks(only=None, quick=False) -> list[Path]:
    mine = Path(__file__).name
    skip = {mine} if quick else {mine, *NEEDS_STUDY}
    found = sorted(p for p in HERE.glob("*.py") if p.name not in skip and not p.name.startswith("_"))
    if only:
        found = [p for p in found if p.stem in only]
    return found


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="each benchmark's quick mode")
    parser.add_argument("--only", nargs="+", metavar="NAME", help="run only these (file stems)")
    args = parser.parse_args(argv)
    env = {**os.environ, **SINGLE_CORE, "MPLBACKEND": "Agg"}
    env.setdefault("NUMBA_CACHE_DIR", str(HERE.parent / ".cache" / "numba"))
    (HERE / "out").mkdir(exist_ok=True)
    scripts = benchmarks(args.only, args.quick)
    if not scripts:
        print("no benchmarks found", file=sys.stderr)
        return 2
    summary = []
    for script in scripts:
        cmd = [sys.executable, str(script)] + (["--quick"] if args.quick else [])
        print(f"\n===== {script.name} =====", flush=True)
        start = time.perf_counter()
        rc = subprocess.call(cmd, env=env, cwd=HERE.parent)
        summary.append((script.name, rc, time.perf_counter() - start))
    print("\n===== summary =====")
    print(f"{'benchmark':<32} {'exit':>4} {'wall s':>9}")
    for name, rc, wall in summary:
        print(f"{name:<32} {rc:>4} {wall:>9.1f}")
    return int(any(rc != 0 for _, rc, _ in summary))


if __name__ == "__main__":
    sys.exit(main())
