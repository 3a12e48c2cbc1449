"""The cost of a fresh `make run` (the target: at most 12 minutes on a 2-core machine, install
included) and where it goes.

    python benchmarks/make_run.py [--commit HEAD] [--dir DIR]   # fresh clone, make install, make run
    python benchmarks/make_run.py --summarise DIR               # the tables of a finished run in DIR
    python benchmarks/make_run.py --quick                       # the checkout's own last run, if any

The full mode clones COMMIT into DIR (no virtualenv, no results), runs `make install` and then
`make run` in a clean environment (`env -i`, as .ci/run does), and times each. The tables, from
snakemake's benchmark files (results/benchmarks) and its newest log (.snakemake/log): per rule the
jobs, their CPU seconds and job wall seconds, and when its first job started and its last ended,
in minutes from the start of snakemake, which shows what the run waits for at the end. Wall times
depend on the machine's load, printed beside them; CPU seconds much less.
"""

from __future__ import annotations

import argparse
import csv
import os
import re
import subprocess
import sys
import time
from collections import defaultdict
from datetime import datetime
from pathlib import Path

from _tables import machine_line, write_table

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
OUT = HERE / "out"
#: the 12-minute target of a fresh `make run` (install included)
TARGET_MINUTES = 12.0
STAMP = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]$")


def timed(cmd: list[str], cwd: Path, log) -> float:
    """Wall seconds of `cmd` in a clean environment; a failure stops the benchmark."""
    env = {k: os.environ[k] for k in ("HOME", "PATH") if k in os.environ}
    start = time.monotonic()
    code = subprocess.run(cmd, cwd=cwd, env=env, stdout=log, stderr=subprocess.STDOUT).returncode
    if code:
        sys.exit(f"make_run: {' '.join(cmd)} in {cwd} failed (exit {code}); see {log.name}")
    return time.monotonic() - start


def job_times(log: Path) -> tuple[dict, dict, datetime | None]:
    """{jobid: (rule, start, end)}, {benchmark file: rule} and the first time stamp, from a
    snakemake log."""
    jobs, rule_of, stamp, first, rule = {}, {}, None, None, None
    for line in log.read_text().splitlines():
        m = STAMP.match(line.strip())
        if m:
            stamp = datetime.strptime(m.group(1), "%a %b %d %H:%M:%S %Y")
            first = first or stamp
            rule = None
            continue
        s = line.strip()
        if s.startswith(("localrule ", "rule ")) and s.endswith(":"):
            rule = s.split()[1][:-1]
        elif s.startswith("jobid:") and rule is not None:
            jobs[s.split()[1]] = [rule, stamp, None]
        elif s.startswith("benchmark:") and rule is not None:
            rule_of[s.split()[1]] = rule
        elif s.startswith("Finished jobid:"):
            jid = s.split()[2]
            if jid in jobs:
                jobs[jid][2] = stamp
    return jobs, rule_of, first


def summarise(tree: Path, preface: str, phases: dict | None = None) -> list[dict]:
    """The per-rule table of the run in `tree`."""
    # the run's log: the one with the most jobs (make run's `--report` writes a later one)
    logs = sorted((tree / ".snakemake" / "log").glob("*.snakemake.log"))
    logs.sort(key=lambda p: p.read_text().count("Finished jobid"))
    jobs, rule_of, first = job_times(logs[-1]) if logs else ({}, {}, None)
    cost = defaultdict(lambda: [0, 0.0, 0.0])
    for tsv in sorted((tree / "results" / "benchmarks").rglob("*.tsv")):
        if (tsv.parent / "seg0" / tsv.name).exists():  # a run's cost, the sum of its segments' files
            continue
        path = str(tsv.relative_to(tree))
        rule = rule_of.get(path, tsv.relative_to(tree / "results" / "benchmarks").parts[0])
        with open(tsv) as handle:
            for row in csv.DictReader(handle, delimiter="\t"):
                c = cost[rule]
                c[0] += 1
                c[1] += float(row["cpu_time"])
                c[2] += float(row["s"])
    span = defaultdict(lambda: [None, None, 0])
    for rule, start, end in jobs.values():
        s = span[rule]
        s[0] = start if s[0] is None else min(s[0], start)
        s[1] = end if s[1] is None or (end and end > s[1]) else s[1]
        s[2] += 1

    def minutes(t):
        return f"{(t - first).total_seconds() / 60:.1f}" if t and first else "-"

    rows = []
    for rule in sorted(set(cost) | set(span), key=lambda r: span[r][0] or datetime.max):
        n, cpu, wall = cost.get(rule, (span[rule][2], float("nan"), float("nan")))
        rows.append(
            {
                "rule": rule,
                "jobs": n,
                "CPU s": f"{cpu:.0f}",
                "job wall s": f"{wall:.0f}",
                "first start (min)": minutes(span[rule][0]),
                "last end (min)": minutes(span[rule][1]),
            }
        )
    total = sum(c[1] for c in cost.values())
    rows.append({"rule": "all (benchmarked jobs)", "jobs": sum(c[0] for c in cost.values()),
                 "CPU s": f"{total:.0f}", "job wall s": f"{sum(c[2] for c in cost.values()):.0f}",
                 "first start (min)": "", "last end (min)": ""})  # fmt: skip
    lines = [preface] + [f"{k}: {v}" for k, v in (phases or {}).items()]
    write_table(OUT / "make_run.csv", rows, "make run: cost per rule", preface="\n".join(lines))
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--commit", default="HEAD")
    ap.add_argument("--dir", type=Path, default=Path("/tmp/forcespace_make_run"))
    ap.add_argument("--summarise", type=Path, default=None, help="only the tables of a finished run")
    ap.add_argument("--quick", action="store_true", help="the tables of this checkout's last run, if any")
    args = ap.parse_args(argv)
    if args.quick or args.summarise:
        tree = args.summarise or ROOT
        if not (tree / "results" / "benchmarks").is_dir():
            print(f"make_run: no finished run in {tree} (results/benchmarks); nothing to summarise")
            return 0
        now = machine_line("make run on every core")
        summarise(tree, f"{now} (now; the run's own load is not known)")
        return 0
    if args.dir.exists():
        sys.exit(f"make_run: --dir {args.dir} exists; give a new folder (the clone must be fresh)")
    commit = subprocess.run(
        ["git", "-C", str(ROOT), "rev-parse", args.commit], check=True, capture_output=True, text=True
    ).stdout.strip()
    subprocess.run(["git", "clone", "-q", str(ROOT), str(args.dir)], check=True)
    subprocess.run(["git", "-C", str(args.dir), "checkout", "-q", commit], check=True)
    before = machine_line("make run on every core")
    with open(args.dir / "make_run.log", "w") as log:
        install = timed(["make", "install"], args.dir, log)
        run = timed(["make", "run"], args.dir, log)
    total = (install + run) / 60
    verdict = "meets" if total <= TARGET_MINUTES else "misses"
    phases = {
        "commit": commit[:10],
        "make install (wall)": f"{install:.0f} s",
        "make run after it (wall)": f"{run:.0f} s",
        "total": f"{total:.1f} min, {verdict} the {TARGET_MINUTES:g}-minute target",
        "machine after the run": machine_line("make run on every core"),
    }
    summarise(args.dir, f"before the run: {before}", phases)
    return 0


if __name__ == "__main__":
    sys.exit(main())
