"""Step error: the local accuracy of a time-step setting and its long-run bias.

    python benchmarks/step_error.py [--quick] [--only local bias] [--case flow jamming] [--n 500 2000]

The trajectories are chaotic, so the eta_r of one long window from one start mixes the step's
bias with the divergence of two trajectories. Three measurements keep them apart:

1. divergence: from a flowing state, the reference step is run twice, once with every position
   moved by 1e-8 a in a random direction. The relative difference of the windowed viscosity
   eta_r(W) = sigma t(W) / W of the two grows with W; the divergence strain W_div is where it first
   passes `DIVERGED` (1e-3, below the errors resolved here). Windows of local accuracy are shorter.
2. local: from `starts` flowing states (full dynamic state: positions, springs, neighbour list),
   every setting runs the same window W < W_div; its error is eta_r(W) against the reference
   step's, per start. The mean over starts is the step's bias per window; the spread (standard
   deviation over starts) and the standard error of the mean are given beside it, and the error
   of each start in a table of its own. A window in which a setting jams is counted and left
   out. `--window` sets the window and skips the divergence runs.
3. bias: long seeded runs from random starts with the workflow's jam test, every setting on the
   same seeds: how many jam and where, and over the seeds that flow in both, the paired
   difference of the production means of eta_r and of the rate's std/mean (the input of the
   PDFs) against the last setting, with the standard error between seeds, beside the
   statistical error of one run (block error of its eta_r).

A setting is (method, s, gap_fraction[, tau_fraction]) with disp_max = 5e-3 s (s = 1 the implicit
default); a method written "ab2+n" or "implicit+n" takes the normal springs implicit too;
`euler` is LF_DEM's explicit scheme with its disp_max 1e-3. The flowing states come from one
default run per case: `transient` strain, then one start every `spacing` (a seed whose run jams
is passed over). All timings are CPU seconds of this process (one thread); the machine's CPU
model and load are printed with the tables.
"""

from __future__ import annotations

import argparse
import io
import multiprocessing
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from _tables import machine_line
from _tables import write_table as write_table_to

from forcespace.rheology.averages import sample_weights
from forcespace.rheology.pdf import weighted_moments
from forcespace.simulate.params import IntegratorParameters, RunParameters
from forcespace.simulate.run import simulate
from forcespace.simulate.trajectory import Jammed, State, Trajectory, random_state

HERE = Path(__file__).resolve().parent
OUT = HERE / "out"

CASES = {"flow": (0.78, 2.0), "jamming": (0.80, 5.0)}
#: relative eta_r(W) difference that counts as diverged (well below the step errors measured)
DIVERGED = 1e-3
PERTURBATION = 1e-8

#: disp_max at s = 1 and the gap fraction (the implicit scheme's former defaults)
DISP_MAX, GAP_FRACTION = 5e-3, 0.25
G = GAP_FRACTION
MODES = {
    "full": dict(
        transient={500: 1.0, 2000: 0.5}, spacing={500: 0.1, 2000: 0.05}, starts=10,
        settings=[("implicit", x, G) for x in (4.0, 2.0, 1.0, 0.5)]
        + [("ab2", x, G) for x in (8.0, 4.0, 2.0, 1.0)] + [("ab2", 4.0, 2 * G)],
        reference=("ab2", 0.25, G / 4), euler=True, max_window={500: 0.1, 2000: 0.03},
        bias_seeds=4, bias_strain=2.0, bias_transient=0.5,
        bias_settings=[("ab2", 4.0, 2 * G), ("ab2", 4.0, G), ("implicit", 1.0, G), ("ab2", 1.0, G)],
    ),
    "quick": dict(
        transient={500: 0.2, 2000: 0.05}, spacing={500: 0.02, 2000: 0.01}, starts=3,
        settings=[("implicit", 1.0, G), ("ab2", 4.0, G), ("ab2", 1.0, G)], reference=("ab2", 0.25, G / 4),
        euler=False, max_window={500: 0.02, 2000: 0.005},
        bias_seeds=2, bias_strain=0.3, bias_transient=0.1, bias_settings=[("ab2", 4.0, G), ("ab2", 1.0, G)],
    ),
}  # fmt: skip


def integrator(setting) -> IntegratorParameters:
    """A setting (method, s, gap_fraction): disp_max 5e-3 s, or 'euler' (LF_DEM's scheme,
    disp_max 1e-3, gap_fraction 0.25)."""
    d = IntegratorParameters()
    if setting == "euler":
        return replace(d, method="euler", disp_max=1e-3, gap_fraction=GAP_FRACTION)
    method, s, gap, *tau = setting
    method, _, normal = method.partition("+")
    normal = {"": "explicit", "n": "implicit", "t": "trapezoidal"}[normal]
    return replace(
        d, method=method, disp_max=DISP_MAX * s, gap_fraction=gap, tau_fraction=(tau or [None])[0],
        normal_spring=normal,
    )  # fmt: skip


def label(setting) -> str:
    if setting == "euler":
        return "euler (LF_DEM) disp_max=0.001"
    method, s, gap, *tau = setting
    method, _, normal = method.partition("+")
    normal = {"": "", "n": " implicit normal springs", "t": " trapezoidal normal springs"}[normal]
    return (
        f"{method} disp_max={DISP_MAX * s:g} gap_fraction={gap:g}"
        + (f" tau_fraction={tau[0]:g}" if tau else "")
        + normal
    )


def flowing_states(phi, sigma, n, seed, transient, spacing, count):
    """`count` flowing states of one default run, `spacing` apart after `transient`, and that run.
    A seed whose run jams (the shear rate collapses) is passed over for the next one."""
    for s in range(seed, seed + 10):
        traj = Trajectory(random_state(n, phi, s), sigma, IntegratorParameters())
        try:
            states = [traj.run_to(transient + k * spacing).state_now() for k in range(count)]
        except Jammed as err:
            log(f"seed {s} jammed ({err}); next seed")
            continue
        log(f"flowing states from seed {s}: {count} from strain {transient:g}, {spacing:g} apart")
        return states, traj
    raise Jammed(f"phi {phi}, sigma {sigma}, N {n}: seeds {seed}-{seed + 9} all jammed")


def log(text):
    print(f"<!-- {time.strftime('%H:%M:%S')} {text} -->", file=sys.stderr, flush=True)


def divergence(start: State, sigma, integ, windows, seed=0):
    """Relative eta_r(W) difference of a run and its 1e-8-perturbed twin, for each window W."""
    a = Trajectory(start, sigma, integ).run_to(windows[-1])
    b = Trajectory(start.perturbed(PERTURBATION, seed), sigma, integ).run_to(windows[-1])
    ea = np.array([a.viscosity(w) for w in windows])
    eb = np.array([b.viscosity(w) for w in windows])
    return np.abs(eb - ea) / ea


def write_table(name, rows, title):
    if rows:
        write_table_to(OUT / f"step_error_{name}.csv", rows, title, cell=_cell, preface=machine_line())
        sys.stdout.flush()


def _cell(v) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def local_tables(case, n, mode, seed=1):
    phi, sigma = CASES[case]
    cfg = MODES[mode]
    starts, burn = flowing_states(phi, sigma, n, seed, cfg["transient"][n], cfg["spacing"][n], cfg["starts"])
    burn_rate = burn.cpu / burn.state["strain"]
    ref = integrator(cfg["reference"])
    longest = cfg["max_window"][n]
    if cfg.get("window"):  # given (from an earlier divergence table): no divergence runs
        window, w_div = cfg["window"], float("nan")
    else:  # divergence from the first and last start, on a log grid of windows
        windows = np.geomspace(longest / 32, 2 * longest, 11)
        log(f"{case} N {n}: divergence")
        d = np.max(
            [divergence(s, sigma, ref, windows, seed=k) for k, s in enumerate((starts[0], starts[-1]))],
            axis=0,
        )
        above = np.flatnonzero(d > DIVERGED)
        w_div = float(windows[above[0]]) if above.size else float("inf")
        div_rows = [
            {"case": case, "N": n, "W (strain)": float(w), "max |d eta_r| / eta_r": float(x)}
            for w, x in zip(windows, d, strict=True)
        ]
        write_table(
            f"divergence_{case}_{n}",
            div_rows,
            f"Divergence of a 1e-8 a perturbation, {case} (phi {phi}, sigma {sigma}), N = {n}, "
            "reference step",
        )
        window = min(longest, w_div / 2)
    settings = [cfg["reference"], *cfg["settings"]] + (["euler"] if cfg["euler"] else [])
    eta = {s: [] for s in settings}
    cost = {s: [0.0, 0] for s in settings}
    for k, start in enumerate(starts):
        log(
            f"{case} N {n}: start {k + 1} of {len(starts)}, window {window:.4g}; CPU s so far "
            f"{time.process_time():.0f}"
        )
        for s in settings:
            tr = Trajectory(start, sigma, integrator(s))
            try:
                eta[s].append(tr.run_to(window).viscosity(window))
            except Jammed:  # counted, and left out of the mean
                eta[s].append(np.nan)
            cost[s][0] += tr.cpu
            cost[s][1] += tr.steps
    e_ref = np.array(eta[cfg["reference"]])
    write_table(
        f"local_starts_{case}_{n}",
        [
            {"case": case, "N": n, "start": k + 1}
            | {label(s): float(100 * (eta[s][k] / e_ref[k] - 1)) for s in settings[1:]}
            for k in range(len(starts))
        ],
        f"Error % per start, {case} (phi {phi}, sigma {sigma}), N = {n}, window {window:.4g} strain",
    )
    rows = []
    for s in settings:
        err = 100 * (np.array(eta[s]) / e_ref - 1)
        jams = int(np.isnan(err).sum())
        err = err[np.isfinite(err)]
        k = len(err)
        rows.append({
            "case": case, "N": n, "setting": label(s), "CPU s / strain": cost[s][0] / (k * window),
            "steps / strain": cost[s][1] / (k * window),
            "mean error %": float(err.mean()), "spread %": float(err.std(ddof=1)) if k > 1 else float("nan"),
            "s.e. of mean %": float(err.std(ddof=1) / np.sqrt(k)) if k > 1 else float("nan"),
            "RMS error %": float(np.sqrt((err**2).mean())), "jammed windows": jams,
        })  # fmt: skip
    write_table(
        f"local_{case}_{n}",
        rows,
        f"Local accuracy, {case} (phi {phi}, sigma {sigma}), N = {n}: {len(starts)} starts, window "
        f"{window:.4g} strain (divergence strain {w_div:.4g}), reference {label(cfg['reference'])}; "
        f"the default run that made the starts cost {burn_rate:.1f} CPU s / strain",
    )
    return rows


def long_run(phi, sigma, n, seed, setting, strain, transient):
    """One seeded run from a random start with the workflow's jam test; its production eta_r with
    a block error, the rate's std/mean, and where it stopped."""
    p = RunParameters(
        phi=phi, sigma=sigma, n=n, strain=strain, transient_strain=transient, seed=seed,
        sample_interval=0.01, snapshot_interval=10 * strain, checkpoint_minutes=1e6,
        integrator=integrator(setting),
    )  # fmt: skip
    c0 = time.process_time()
    ds = simulate(p, progress=io.StringIO())
    out = dict(
        cpu=time.process_time() - c0, jammed=int(ds.attrs["jammed"]), end=float(ds.attrs["final_strain"])
    )
    s, t, g = ds["strain"].values, ds["time"].values, ds["shear_rate"].values
    k = s >= transient
    if out["jammed"] or k.sum() < 20:
        return out | dict(eta=np.nan, eta_err=np.nan, rel_std=np.nan)
    sk, tk, gk = s[k], t[k], g[k]
    eta = sigma * (tk[-1] - tk[0]) / (sk[-1] - sk[0])
    # block error of eta_r: 8 blocks of equal strain
    idx = np.searchsorted(sk, np.linspace(sk[0], sk[-1], 9)).clip(0, sk.size - 1)
    blocks = [sigma * (tk[b] - tk[a]) / (sk[b] - sk[a]) for a, b in zip(idx[:-1], idx[1:], strict=True)]
    # the rate's std/mean, time-weighted as the workflow's averages and PDFs weight it
    mean, std, _, _ = weighted_moments(gk, sample_weights(sk, tk, gk)[0])
    rel_std = std / mean
    return out | dict(eta=eta, eta_err=float(np.std(blocks, ddof=1) / np.sqrt(len(blocks))), rel_std=rel_std)


def _long_run(task):
    return long_run(*task)


def bias_table(case, n, mode, jobs=1):
    """Per setting over the same seeds: how many runs jam (the shear rate collapses) and where,
    and over the runs that flow, eta_r and the rate's std/mean; the bias against the last
    (smallest) setting is the mean over seeds that flow in both, with its standard error."""
    phi, sigma = CASES[case]
    cfg = MODES[mode]
    ref = cfg["bias_settings"][-1]
    length = cfg["bias_transient"] + cfg["bias_strain"]
    first = cfg.get("bias_first_seed", 1)
    seeds = range(first, first + cfg["bias_seeds"])
    tasks = [
        (phi, sigma, n, seed, s, length, cfg["bias_transient"])
        for seed in seeds
        for s in cfg["bias_settings"]
    ]
    res = {s: [] for s in cfg["bias_settings"]}
    # one process per run (each times its own CPU); results in seed order
    with multiprocessing.Pool(jobs) as pool:
        for task, out in zip(tasks, pool.imap(_long_run, tasks), strict=True):
            res[task[4]].append(out)
            log(f"bias {case} N {n} seed {task[3]} {label(task[4])}: {out}")
    rows = []
    for s in cfg["bias_settings"]:
        r = res[s]
        eta, eref = np.array([x["eta"] for x in r]), np.array([x["eta"] for x in res[ref]])
        std, sref = np.array([x["rel_std"] for x in r]), np.array([x["rel_std"] for x in res[ref]])
        both = np.isfinite(eta) & np.isfinite(eref)
        d_eta, d_std = 100 * (eta[both] / eref[both] - 1), std[both] - sref[both]
        k = int(both.sum())

        def se(x):
            return float(x.std(ddof=1) / np.sqrt(x.size)) if x.size > 1 else float("nan")

        jam_at = [f"{x['end']:.2f}" for x in r if x["jammed"]]
        rows.append({
            "case": case, "N": n, "setting": label(s),
            "CPU s / strain": float(np.sum([x["cpu"] for x in r]) / np.sum([x["end"] for x in r])),
            "jammed": f"{len(jam_at)} of {len(r)}" + (f" (at strain {', '.join(jam_at)})" if jam_at else ""),
            "eta_r of flowing runs": float(np.nanmean(eta)) if np.isfinite(eta).any() else float("nan"),
            "one run's eta_r error %": float(100 * np.nanmean([x["eta_err"] / x["eta"] for x in r]))
            if np.isfinite(eta).any() else float("nan"),
            "paired seeds": k, "eta_r bias %": float(d_eta.mean()) if k else float("nan"), "+-": se(d_eta),
            "std/mean": float(np.nanmean(std)) if np.isfinite(std).any() else float("nan"),
            "std/mean bias": float(d_std.mean()) if k else float("nan"), "+- ": se(d_std),
        })  # fmt: skip
    write_table(
        f"bias_{case}_{n}",
        rows,
        f"Long runs against {label(ref)}, {case} (phi {phi}, sigma {sigma}), N = {n}: seeds "
        f"{seeds[0]}-{seeds[-1]} (random starts), strain {cfg['bias_transient']:g} + {cfg['bias_strain']:g}, "
        "the workflow's jam test; errors between seeds",
    )
    return rows


def parse_settings(texts):
    """'METHOD:S:GAP[:TAU]' texts as settings (method, s, gap_fraction[, tau_fraction]); METHOD
    'ab2+n': ab2 with implicit normal springs."""
    fields = (t.split(":") for t in texts)
    return [(m, float(x), *(float(v) for v in rest)) for m, x, *rest in fields]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--only", nargs="+", default=["local", "bias"], choices=["local", "bias"])
    ap.add_argument("--case", nargs="+", default=list(CASES), choices=list(CASES))
    ap.add_argument("--n", nargs="+", type=int, default=None)
    ap.add_argument("--bias-seeds", type=int, default=None, help="seeds of the long runs (mode's default)")
    ap.add_argument("--bias-first-seed", type=int, default=1, help="first seed of the long runs")
    ap.add_argument("--bias-strain", type=float, default=None, help="production strain of the long runs")
    ap.add_argument(
        "--bias-settings", nargs="+", default=None, metavar="METHOD:S:GAP[:TAU]",
        help="long-run settings, the last the reference (mode's default)",
    )  # fmt: skip
    ap.add_argument(
        "--settings",
        nargs="+",
        default=None,
        metavar="METHOD:S:GAP[:TAU]",
        help="local settings (mode's default)",
    )
    ap.add_argument("--starts", type=int, default=None, help="flowing states of the local table (10)")
    ap.add_argument("--window", type=float, default=None, help="local window (strain): no divergence runs")
    ap.add_argument("--no-euler", action="store_true", help="no LF_DEM Euler step in the local table")
    ap.add_argument("--jobs", type=int, default=1, help="long runs at once (one process each)")
    args = ap.parse_args(argv)
    mode = "quick" if args.quick else "full"
    cfg = MODES[mode]
    if args.bias_seeds:
        cfg["bias_seeds"] = args.bias_seeds
    cfg["bias_first_seed"] = args.bias_first_seed
    if args.bias_strain:
        cfg["bias_strain"] = args.bias_strain
    if args.bias_settings:
        cfg["bias_settings"] = parse_settings(args.bias_settings)
    if args.settings:
        cfg["settings"] = parse_settings(args.settings)
    if args.no_euler:
        cfg["euler"] = False
    if args.starts:
        cfg["starts"] = args.starts
    cfg["window"] = args.window
    sizes = args.n or ([500] if args.quick else [500, 2000])
    print(machine_line())
    for case in args.case:
        for n in sizes:
            if "local" in args.only:
                local_tables(case, n, mode)
            if "bias" in args.only and (n == 500 or args.n):  # N = 2000 only when asked
                bias_table(case, n, mode, args.jobs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
