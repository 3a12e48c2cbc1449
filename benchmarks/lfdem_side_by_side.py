"""LF_DEM beside forcespace on one machine: CPU s per strain of
LF_DEM and of `python -m forcespace simulate` at the same state point and N, one process at a time.

    python benchmarks/lfdem_side_by_side.py --lfdem PATH [--generator PATH] [--n 500 2000]
        [--codes lfdem ab2 euler] [--seed K] [--table] [--quick]

PATH is an LF_DEM binary (ryseto/LF_DEM, built outside the repository; benchmarks/README.md
"LF_DEM beside us" says how). Without it the script says so and exits 0. LF_DEM starts from a
random configuration made by its own generator (`LF_DEM -g -a SEED`, answers on stdin; the
generator of 00fa7cc0 throws "Can't adapt dt!" on its first step, so a binary with that one line
patched can be given as --generator, which is never timed) and runs with the sample's
parameters.txt (`$FORCESPACE_LFDEM_SAMPLE`, default shared/samples/lfdem beside the checkout: Euler,
disp_max 1e-3, kn = 200 sigma), its time_end set to the case's strain, at `-s SIGMAr`. Ours runs
`simulate --seed SEED` with its defaults (ab2, disp_max 0.02) and with `--method euler
--disp-max 0.001` (LF_DEM's scheme in our code).

Every run is one child process with OMP_NUM_THREADS = OMP_THREAD_LIMIT = OPENBLAS_NUM_THREADS = 1,
and only one runs at a time; the cost is CPU time (user + system) over a strain window that
leaves out start-up (our JIT compilation, LF_DEM's set-up) and the transient from the random
start. LF_DEM: read from /proc/PID/stat at its progress lines (every 0.01 strain), from the first
at or past the window start to the end; its steps in the window are the sum of (time interval /
dt) over its 0.01-strain data lines (within 2 % of the exact count, which its t_*.dat gives after
strain 1 and which is kept beside it when the run gets there). Ours: the wait4 CPU time of the
run to the case's strain less that of the same seeded run to the window start (the same
trajectory up to there, so start-up and transient cancel), steps from the two sim.nc; the
long run's progress-line window (ours prints every 10 s of wall time, so it is coarse) is kept
as a check. The whole run's CPU time is given beside the window's. eta_r is the time average
sigma (t1 - t0) / (strain1 - strain0) over the window. Each run's row is kept as JSON in
benchmarks/out/lfdem_side_by_side/ (seed{K}/ for --seed K != 1; `--table` prints the table from
those without running anything). `--quick` (N = 500, short strain) for run_all.py; without an
LF_DEM binary (--lfdem or $FORCESPACE_LFDEM) it only says so.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from _sample import SAMPLE
from step_error import machine_line
from versus import production_eta

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
OUT = HERE / "out" / "lfdem_side_by_side"

PHI, SIGMA, SEED = 0.78, 2.0, 1
#: per N: strain of every run and the window start (the cost is measured from there to the end)
CASES = {500: dict(strain=1.5, window=0.5), 2000: dict(strain=0.4, window=0.15)}
QUICK = {500: dict(strain=0.15, window=0.05)}
#: our settings: label -> extra simulate flags
OURS = {"ab2": "", "euler": "--method euler --disp-max 0.001"}
LABELS = {"lfdem": "LF_DEM Euler disp_max 1e-3", "ab2": "ours ab2 disp_max 0.02 (default)",
          "euler": "ours euler disp_max 1e-3"}  # fmt: skip
ONE_THREAD = {"OMP_NUM_THREADS": "1", "OMP_THREAD_LIMIT": "1", "OPENBLAS_NUM_THREADS": "1"}
TICK = os.sysconf("SC_CLK_TCK")

LFDEM_LINE = re.compile(r"time:\s*\S+\s*,\s*strain:\s*([-+.\deE]+)\s*/")
OURS_LINE = re.compile(r"^strain ([-+.\deE]+)/\S+ .* steps (\d+)")


def cpu_seconds(pid: int) -> float:
    """User + system CPU seconds of a running process (all its threads)."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK


def run_logged(cmd, cwd, pattern, log, env_extra=None):
    """Run `cmd` with one thread; at each stdout line matching `pattern` record (strain, steps or
    -1, CPU s so far). Returns (records, total CPU s from wait4, exit status)."""
    env = dict(os.environ, **ONE_THREAD, PYTHONUNBUFFERED="1", **(env_extra or {}))
    records = []
    with open(log, "w") as logf:
        proc = subprocess.Popen(
            cmd, cwd=cwd, env=env, text=True, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
        )  # fmt: skip
        for line in proc.stdout:
            logf.write(line)
            m = pattern.search(line)
            if m:
                try:
                    cpu = cpu_seconds(proc.pid)
                except OSError:
                    continue
                steps = int(m.group(2)) if m.lastindex and m.lastindex > 1 else -1
                records.append((float(m.group(1)), steps, cpu))
        _, status, usage = os.wait4(proc.pid, 0)
    return records, usage.ru_utime + usage.ru_stime, status


def window(records, start):
    """(strain0, strain1, steps1 - steps0, CPU s) between the first record at or past `start`
    (else the last one before it) and the last one."""
    k = [r for r in records if r[0] >= start]
    if len(k) < 2:
        k = [r for r in records if r[0] < start][-1:] + k
    if len(k) < 2:
        raise RuntimeError(f"fewer than two progress records around strain {start}")
    (s0, n0, c0), (s1, n1, c1) = k[0], k[-1]
    return s0, s1, (n1 - n0 if n0 >= 0 else -1), c1 - c0


def generate(generator: Path, n: int, seed: int, where: Path) -> tuple[Path, float]:
    """LF_DEM's own random start (2D bidisperse 1:1.4, equal area fractions, square box)."""
    where.mkdir(parents=True, exist_ok=True)
    conf = where / f"D2N{n}VF{PHI:g}Bidi1.4_0.5Square_{seed}_.dat"
    if conf.exists():
        return conf, 0.0
    answers = (
        f"{n}\n2\n{PHI:g}\n1\nb\n1.4\n0.5\n-1\n"  # N, 2D, phi, Lx/Lz, bidisperse, a2, vf1/phi, iterations
    )
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    cmd, env = [str(generator), "-g", "-a", str(seed)], dict(os.environ, **ONE_THREAD)
    proc = subprocess.run(cmd, cwd=where, env=env, input=answers, text=True,
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)  # fmt: skip
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0 or not conf.exists():
        hint = ' (the generator of 00fa7cc0 throws this; see benchmarks/README.md "LF_DEM beside us")'
        raise RuntimeError(
            f"LF_DEM generator failed{hint if 'adapt dt' in proc.stderr else ''}: {proc.stderr[-300:]}"
        )
    return conf, (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)


def lfdem_run(binary: Path, generator: Path, n: int) -> dict:
    case = CASES[n]
    where = OUT / f"lfdem_{n}"
    conf, generation_cpu = generate(generator, n, SEED, where)
    params = (SAMPLE / "parameters.txt").read_text()
    params = re.sub(r"time_end\s*=\s*[^;]+;", f"time_end = {case['strain']:g}h;", params)
    (where / "parameters.txt").write_text(params)
    for old in where.glob("[a-z]*_D2N*_parameters_*"):
        old.unlink()
    cmd = [str(binary), "-s", f"{SIGMA:g}r", conf.name, "parameters.txt"]
    records, total, status = run_logged(cmd, where, LFDEM_LINE, where / "run.log")
    if status != 0:
        raise RuntimeError(f"LF_DEM exit status {status}, see {where / 'run.log'}")
    s0, s1, _, cpu = window(records, case["window"])
    data = np.loadtxt(next(where.glob("data_*.dat")))
    t, strain, dt = data[:, 0], data[:, 1], data[:, 23]
    k = (strain >= s0 - 1e-9) & (strain <= s1 + 1e-9)
    steps = float(np.sum(np.diff(t[k]) / dt[k][1:]))
    row = dict(code="lfdem", n=n, generation_cpu=generation_cpu, s0=s0, s1=s1, cpu=cpu, steps=steps,
               total_cpu=total, final_strain=float(strain[-1]),
               eta=float(SIGMA * (t[k][-1] - t[k][0]) / (s1 - s0)))  # fmt: skip
    timing = list(where.glob("t_*.dat"))
    if timing:  # np time_from_0 time_from_1 timestep_end timestep_from_1 (wall s, steps)
        values = np.loadtxt(timing[0])
        row["steps_total_exact"] = int(values[3])
        if strain[-1] > 1 + 1e-9:
            k1 = strain >= 1 - 1e-9
            row["steps_after_1_exact"] = int(values[4])
            row["steps_after_1_estimate"] = float(np.sum(np.diff(t[k1]) / dt[k1][1:]))
    return row


def simulate(setting: str, n: int, strain: float, transient: float, where: Path) -> dict:
    """One seeded `simulate` run: its progress records, wait4 CPU s, final strain, steps."""
    where.mkdir(parents=True, exist_ok=True)
    out = where / "sim.nc"
    args = (f"--phi {PHI:g} --sigma {SIGMA:g} --n {n} --strain {strain:g} "
            f"--transient-strain {transient:g} --seed {SEED} {OURS[setting]}")  # fmt: skip
    cmd = [sys.executable, "-m", "forcespace", "simulate", *args.split(), "--out", str(out)]
    env = {"PYTHONPATH": str(ROOT / "src")}
    records, total, status = run_logged(cmd, ROOT, OURS_LINE, where / "run.log", env)
    if status != 0:
        raise RuntimeError(f"simulate exit status {status}, see {where / 'run.log'}")
    import xarray as xr

    with xr.open_dataset(out) as ds:
        final, steps, stop = (
            float(ds.attrs["final_strain"]),
            int(ds.attrs["steps"]),
            str(ds.attrs["stop_reason"]),
        )
    records.append((final, steps, total))  # the end of the run (output written)
    return dict(records=records, total=total, final=final, steps=steps, stop=stop, out=out)


def ours_run(setting: str, n: int) -> dict:
    """The run to the case's strain less the same seeded run to the window start (the same
    trajectory up to there): start-up and transient cancel; the progress-line window beside it."""
    case = CASES[n]
    short = simulate(setting, n, case["window"], case["window"] / 2, OUT / f"{setting}_{n}_to_window")
    full = simulate(setting, n, case["strain"], case["window"], OUT / f"{setting}_{n}")
    p0, p1, p_steps, p_cpu = window(full["records"], case["window"])
    cpu, steps = full["total"] - short["total"], float(full["steps"] - short["steps"])
    return dict(code=setting, n=n, s0=short["final"], s1=full["final"], cpu=cpu, steps=steps,
                total_cpu=full["total"], short_cpu=short["total"], final_strain=full["final"],
                stop=full["stop"], eta=production_eta(full["out"], short["final"]),
                progress_window=[p0, p1, p_steps, p_cpu])  # fmt: skip


def table(rows) -> str:
    lines = [
        "| N | code | strain window | CPU s in window | steps / strain | CPU ms / step | CPU s / strain "
        "| LF_DEM / this | eta_r (window) | whole run: strain, CPU s | check: progress window, CPU s / strain"
        " | load at end |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for n in sorted({r["n"] for r in rows}):
        by = {r["code"]: r for r in rows if r["n"] == n}
        ref = by.get("lfdem")
        for code in ("lfdem", "ab2", "euler"):
            if code not in by:
                continue
            r = by[code]
            span = r["s1"] - r["s0"]
            rate = r["cpu"] / span
            ratio = f"{ref['cpu'] / (ref['s1'] - ref['s0']) / rate:.1f}" if ref else "-"
            check = "-"
            if "progress_window" in r:
                p0, p1, _, p_cpu = r["progress_window"]
                check = f"{p0:.2f}-{p1:.2f}, {p_cpu / (p1 - p0):.2f}"
            lines.append(
                f"| {n} | {LABELS[code]} | {r['s0']:.2f}-{r['s1']:.2f} | {r['cpu']:.1f} "
                f"| {r['steps'] / span:.0f} "
                f"| {1e3 * r['cpu'] / r['steps']:.2f} | {rate:.2f} | {ratio} | {r['eta']:.1f} "
                f"| {r['final_strain']:.2f}, {r['total_cpu']:.0f} | {check} | {r.get('load', '')} |"
            )
    return "\n".join(lines)


def main(argv=None) -> int:
    global OUT, SEED
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--lfdem", type=Path, default=os.environ.get("FORCESPACE_LFDEM"),
                    help="LF_DEM binary (default $FORCESPACE_LFDEM; skips cleanly without one)")  # fmt: skip
    ap.add_argument("--generator", type=Path, default=None, help="LF_DEM binary for `-g` (default --lfdem)")
    ap.add_argument("--n", type=int, nargs="+", default=sorted(CASES), choices=sorted(CASES))
    ap.add_argument("--codes", nargs="+", default=["lfdem", *OURS], choices=["lfdem", *OURS])
    ap.add_argument("--table", action="store_true", help="print the table of the stored rows only")
    ap.add_argument(
        "--seed", type=int, default=SEED, help="both codes' random start (other than 1: own folder)"
    )
    ap.add_argument("--quick", action="store_true", help=f"N = 500 only, strain {QUICK[500]['strain']:g}")
    args = ap.parse_args(argv)
    SEED = args.seed
    if SEED != 1:
        OUT = OUT / f"seed{SEED}"
    if args.quick:
        CASES.clear()
        CASES.update(QUICK)
        OUT = OUT / "quick"
        args.n = [n for n in args.n if n in CASES]
    OUT.mkdir(parents=True, exist_ok=True)
    if not args.table:
        if args.lfdem is None or not args.lfdem.exists():
            print(
                f"no LF_DEM binary ({args.lfdem or 'give --lfdem PATH'}): nothing to compare against; skipped"
            )
            return 0
        print(machine_line(), flush=True)
        for n in args.n:
            for code in args.codes:
                t0 = time.time()
                if code == "lfdem":
                    row = lfdem_run(args.lfdem, args.generator or args.lfdem, n)
                else:
                    row = ours_run(code, n)
                load = os.getloadavg()
                row["load"] = f"{load[0]:.1f} {load[1]:.1f} {load[2]:.1f}"
                row["wall"] = time.time() - t0
                (OUT / f"row_{code}_{n}.json").write_text(json.dumps(row, indent=1))
                print(f"{code} N={n}: {json.dumps(row)}", flush=True)
    rows = [json.loads(p.read_text()) for p in sorted(OUT.glob("row_*.json"))]
    rows = [r for r in rows if r["n"] in args.n]
    print(machine_line())
    print(table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
