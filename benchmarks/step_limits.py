"""Which bound sets the time step: the fraction of steps, and of strain, each one sets.

    python benchmarks/step_limits.py [--quick] [--case flow jamming] [--n 500] [--settings METHOD:S:GAP ...]
        [--seed 1] [--transient 1] [--strain 0.5]

dt = min(disp_max / v_max, gap_fraction (h+ + lambda) / |dh/dt|, c tau_n, dt_max), and for the
implicit methods at most twice the previous step (docs/physics.md "Time stepping"). Per case, one
run from a seeded random start with the default step (a seed whose run jams is passed over); after
`transient` strain every setting continues the same state for `strain` and each step records the
bound that set its dt (`System.step_limit`: "disp_max", "gap", "tau_n", "doubling", "dt_max") and
the step each bound allowed (`System.step_bounds`). Per bound: the fraction of steps and of strain
it set, its median dt, and an estimate of the steps per strain without it: the sum over steps of
dt / (the smallest of the other bounds) over the strain (the rates taken as they were; a step the
doubling cap set keeps its dt). With seed 1 and transient 1 the stretch is that of the flowing
states of step_error.py's local tables (one every 0.1 strain after 1 strain of the same run).
CPU seconds of this process, one thread.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
from _tables import write_table
from step_error import CASES, OUT, integrator, label, log, machine_line, parse_settings

from forcespace.simulate.params import IntegratorParameters
from forcespace.simulate.trajectory import Jammed, Trajectory, random_state

LIMITS = ("disp_max", "gap", "tau_n", "doubling", "dt_max", "unknown")
BOUNDS = ("disp_max", "gap", "tau_n")


def start_state(phi, sigma, n, seed, transient):
    """The state after `transient` strain of a default run from a seeded random start."""
    for s in range(seed, seed + 10):
        try:
            traj = Trajectory(random_state(n, phi, s), sigma, IntegratorParameters()).run_to(transient)
        except Jammed as err:
            log(f"seed {s} jammed ({err}); next seed")
            continue
        return traj.state_now(), s, traj.cpu
    raise Jammed(f"phi {phi}, sigma {sigma}, N {n}: seeds {seed}-{seed + 9} all jammed")


def record(start, sigma, setting, strain, jam_time=100.0):
    """Steps of one setting from `start` over `strain`: per step the limit, dt, the strain it made
    and the bounds; and the CPU seconds."""
    traj = Trajectory(start, sigma, integrator(setting))
    st, sy = traj.state, traj.system
    rows, mark = [], (0.0, 0.0)
    while st["strain"] < strain:
        s0, t0 = st["strain"], st["time"]
        traj.run_to(np.nextafter(s0, np.inf))  # exactly one step
        b = sy.step_bounds
        rows.append((sy.step_limit, st["time"] - t0, st["strain"] - s0, *(b.get(k, np.inf) for k in BOUNDS)))
        if st["time"] - mark[0] > jam_time:
            if st["strain"] - mark[1] < 1e-4:
                raise Jammed(f"strain {st['strain']:.4g}: less than 1e-4 in {jam_time:g} time units")
            mark = (st["time"], st["strain"])
    return rows, traj.cpu


def table(case, n, setting, rows, cpu):
    lim = np.array([r[0] for r in rows])
    dt, ds = (np.array([r[k] for r in rows]) for k in (1, 2))
    bounds = np.array([r[3:] for r in rows])
    total = ds.sum()
    out = []
    for name in LIMITS:
        k = lim == name
        if not k.any() and name in ("dt_max", "unknown"):
            continue
        row = {
            "case": case, "N": n, "setting": label(setting), "limit": name,
            "fraction of steps": float(k.mean()), "fraction of strain": float(ds[k].sum() / total),
            "median dt": float(np.median(dt[k])) if k.any() else float("nan"),
        }  # fmt: skip
        if name in BOUNDS:
            # without this bound: each step as long as the smallest other bound allows
            others = np.delete(bounds, BOUNDS.index(name), axis=1).min(axis=1)
            longer = np.where(lim == "doubling", dt, np.maximum(dt, others))
            row["steps / strain without it"] = float(np.sum(dt / longer) / total)
        else:
            row["steps / strain without it"] = float("nan")
        out.append(row)
    for r in out:
        r["steps / strain"] = len(rows) / total
        r["CPU s / strain"] = cpu / total
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--case", nargs="+", default=list(CASES), choices=list(CASES))
    ap.add_argument("--n", type=int, default=500)
    ap.add_argument("--settings", nargs="+", default=["ab2:4:0.25"], metavar="METHOD:S:GAP")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--transient", type=float, default=1.0)
    ap.add_argument("--strain", type=float, default=0.5)
    ap.add_argument("--quick", action="store_true", help="a smoke test: N = 100, strain 0.02 after 0.1")
    args = ap.parse_args(argv)
    if args.quick:
        args.n, args.transient, args.strain = 100, 0.1, 0.02
    print(machine_line())
    for case in args.case:
        phi, sigma = CASES[case]
        start, seed, burn = start_state(phi, sigma, args.n, args.seed, args.transient)
        log(f"{case} N {args.n}: start from seed {seed} after {args.transient:g} strain ({burn:.0f} CPU s)")
        rows = []
        for setting in parse_settings(args.settings):
            try:
                steps, cpu = record(start, sigma, setting, args.strain)
            except Jammed as err:
                log(f"{case} {label(setting)} jammed: {err}")
                continue
            log(f"{case} {label(setting)}: {len(steps)} steps, {cpu:.0f} CPU s")
            rows += table(case, args.n, setting, steps, cpu)
        if rows:
            write_table(
                OUT / f"step_limits_{case}_{args.n}.csv", rows,
                f"Which bound sets dt, {case} (phi {phi}, sigma {sigma}), N = {args.n}: strain "
                f"{args.strain:g} after {args.transient:g} of a default run from seed {seed}",
                cell=lambda v: f"{v:.4g}" if isinstance(v, float) else str(v), preface=machine_line(),
            )  # fmt: skip
            sys.stdout.flush()
    return 0


if __name__ == "__main__":
    t0 = time.process_time()
    code = main()
    log(f"CPU s {time.process_time() - t0:.0f}")
    sys.exit(code)
