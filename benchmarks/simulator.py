"""Simulator benchmark: cost and accuracy of `forcespace.simulate` at
phi = 0.78, sigma/sigma0 = 2, one core.

    python benchmarks/simulator.py [--quick]

Tables (printed as markdown, written as CSV to benchmarks/out/simulator_*.csv):

1. phases: N = 500 and 2000: wall time per unit strain, steps per unit strain, and the time per
   step split into the simulator's own timers (neighbour search, assembly, factorisation, solves,
   stress, contacts, output; `forcespace.simulate.integrator.PHASES`).
2. timestep: speed against error for settings of the time-step control (disp_max and gap_fraction
   scaled together by s, plus LF_DEM's Euler scheme with disp_max = 1e-3): eta_r over a fixed strain
   window, and its error against a reference run with a 4x smaller step than the smallest setting
   (s_ref = s_min / 4), all from the same initial state.
3. solver: CHOLMOD against SuperLU at the default step, N = 500 and 2000 (same trajectory to
   round-off expected), with the factorisations per step (Coulomb re-solves reuse the step's factor).
4. cutoff: lubrication cutoff (reduced gap) against the largest one as reference.
5. scaling: cost per step from N = 500 to 8000 with the fitted exponent (least squares in log-log,
   standard error from the fit's covariance).

N = 500 starts from the last snapshot of the LF_DEM sample run (the same state point, imported
with `forcespace.simulate.lfdem.importer`); other N from seeded random configurations, sheared first. A
restart has no tangential springs (LF_DEM files carry none), so every window starts `window_start` after the
restart, when contacts have re-formed. eta_r over a window is sigma * (t1 - t0) / (strain1 - strain0)
(the time average); its statistical error is from 5 blocks of equal strain. The error against the
reference is deterministic (same initial state, same model): it is the discretisation error plus
its chaotic amplification over the window.
"""

from __future__ import annotations

import argparse
import io
import os
import platform
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from _sample import SAMPLE
from _tables import write_table as write_table_to

from forcespace.simulate import solver
from forcespace.simulate.dataset import snapshot
from forcespace.simulate.initial import random_configuration
from forcespace.simulate.integrator import PHASES, Timers
from forcespace.simulate.lfdem.importer import import_lfdem
from forcespace.simulate.params import IntegratorParameters, ModelParameters, RunParameters
from forcespace.simulate.run import simulate
from forcespace.simulate.solver import cholmod_available

HERE = Path(__file__).resolve().parent
OUT = HERE / "out"
TAG = "D2N500VF0.78Bidi1.4_0.5Square_1_dst2dsnap_stress2r_shear.dat.gz"
PHI, SIGMA = 0.78, 2.0

#: sizes of the two modes: strains are in units of strain
MODES = {
    "full": dict(
        window_start=0.05, window=0.25, phase_strain=0.3, transient_2000=0.2, phase_strain_2000=0.2,
        scales=(2.0, 1.0, 0.5, 0.25), cutoffs=(0.125, 0.25, 0.5, 1.0), lfdem_snapshots=(-1, -2, -3),
        scaling_n=(500, 1000, 2000, 4000, 8000), scaling_steps=40,
    ),
    "quick": dict(
        window_start=0.01, window=0.03, phase_strain=0.03, transient_2000=0.0, phase_strain_2000=0.01,
        scales=(2.0, 1.0, 0.5, 0.25), cutoffs=(0.25, 0.5, 1.0), lfdem_snapshots=(-1,),
        scaling_n=(500, 1000, 2000, 4000), scaling_steps=12,
    ),
}  # fmt: skip


# --------------------------------------------------------------------------- runs

#: each timed run is repeated this often and the least CPU (and wall) time kept (--repeat): the
#: trajectory is deterministic, the machine's other load is not
REPEAT = 1
FACTORIZATIONS = [0]


def _counting(factorize):
    def counted(self, *args, **kw):
        FACTORIZATIONS[0] += 1
        return factorize(self, *args, **kw)

    return counted


# numeric factorisations counted the same way for every version of the solver
solver.Solver.factorize = _counting(solver.Solver.factorize)


def lfdem_initial(k=-1):
    """(radius, box, positions, shift) of snapshot k of the LF_DEM sample."""
    files = [SAMPLE / f"{kind}_{TAG}" for kind in ("data", "par", "int")]
    ds = import_lfdem(*files)
    s = snapshot(ds, k)
    return ds["radius"].values, np.asarray(s.box, float), np.asarray(s.position, float), s.lees_edwards_shift


def random_initial(n, seed=1):
    radius, box, pos = random_configuration(n, PHI, seed)
    return radius, box, pos, 0.0


def run(initial, strain, model=None, integrator=None, sample=0.002, snapshots=False, steps=None):
    """One simulate() call; returns the dataset, its timers and the wall time (the process CPU time,
    less sensitive to other load on the machine, is stored in `timers.cpu`)."""
    params = RunParameters(
        phi=PHI, sigma=SIGMA, n=len(initial[0]), strain=strain, seed=1, checkpoint_minutes=1e6,
        transient_strain=0.0 if snapshots else 2 * strain, sample_interval=sample,
        snapshot_interval=0.25 if snapshots else 10 * strain,
        model=model or ModelParameters(), integrator=integrator or IntegratorParameters(),
    )  # fmt: skip
    best = None
    for _ in range(REPEAT if steps is None or steps > 2 else 1):
        timers = Timers()
        FACTORIZATIONS[0] = 0
        t0, c0 = time.perf_counter(), time.process_time()
        ds = simulate(params, initial=initial, timers=timers, progress=io.StringIO(), stop_after_steps=steps)
        timers.cpu = time.process_time() - c0
        timers.factorizations = FACTORIZATIONS[0]
        wall = time.perf_counter() - t0
        if best is None or timers.cpu < best[1].cpu:
            best = (ds, timers, wall if best is None else min(wall, best[2]))
    return best


def window_viscosity(ds, start, sigma=SIGMA, blocks=5):
    """Time-averaged eta_r = sigma dt/dstrain over samples from `start` on, with a block error."""
    strain, t = ds["strain"].values, ds["time"].values
    k = np.flatnonzero(strain >= start - 1e-12)
    if k.size < blocks + 1:
        return float("nan"), float("nan")
    s, tt = strain[k], t[k]
    eta = sigma * (tt[-1] - tt[0]) / (s[-1] - s[0])
    edges = np.linspace(s[0], s[-1], blocks + 1)
    idx = np.searchsorted(s, edges).clip(0, s.size - 1)
    pairs = zip(idx[:-1], idx[1:], strict=True)
    eb = [sigma * (tt[b] - tt[a]) / (s[b] - s[a]) for a, b in pairs if s[b] > s[a]]
    err = float(np.std(eb, ddof=1) / np.sqrt(len(eb))) if len(eb) > 1 else float("nan")
    return float(eta), err


def last_state(ds):
    s = snapshot(ds, -1)
    return ds["radius"].values, np.asarray(s.box, float), np.asarray(s.position, float), s.lees_edwards_shift


def scaled_integrator(scale, **kw):
    d = IntegratorParameters(**kw)
    return replace(d, disp_max=d.disp_max * scale, gap_fraction=d.gap_fraction * scale)


# --------------------------------------------------------------------------- tables


def phase_row(label, n, ds, timers, wall):
    strain = float(ds.attrs.get("final_strain", ds["strain"].values[-1]))
    steps = max(timers.steps, 1)
    row = {
        "case": label, "N": n, "strain": round(strain, 5), "steps": timers.steps, "wall_s": round(wall, 3),
        "wall_per_strain_s": round(wall / strain, 3), "steps_per_strain": round(timers.steps / strain, 1),
        "ms_per_step": round(1e3 * wall / steps, 3), "cpu_ms_per_step": round(1e3 * timers.cpu / steps, 3),
        "evaluations_per_step": round(timers.evaluations / steps, 3),
        "factorizations_per_step": round(timers.factorizations / steps, 3),
        "cpu_per_strain_s": round(timers.cpu / strain, 3),
        "rebuilds": timers.rebuilds, "solver": ds.attrs.get("solver", ""),
    }  # fmt: skip
    for ph in PHASES:
        row[f"{ph}_ms_per_step"] = round(1e3 * timers[ph] / steps, 4)
    row["other_ms_per_step"] = round(1e3 * (wall - sum(timers[ph] for ph in PHASES)) / steps, 4)
    return row


def accuracy_row(label, setting, result, start, ref_eta):
    ds, timers, wall = result
    strain = float(ds.attrs.get("final_strain", ds["strain"].values[-1]))
    eta, err = window_viscosity(ds, start)
    return {
        "case": label, "setting": setting, "steps_per_strain": round(timers.steps / strain, 1),
        "wall_per_strain_s": round(wall / strain, 3), "cpu_per_strain_s": round(timers.cpu / strain, 3),
        "ms_per_step": round(1e3 * wall / max(timers.steps, 1), 3),
        "eta_r": round(eta, 4), "eta_r_block_err": round(err, 4),
        "rel_error": None if ref_eta is None else float(f"{(eta - ref_eta) / ref_eta:.3e}"),
    }  # fmt: skip


def summarise(rows):
    """Per scheme and setting: RMS and largest |error| over the starting states, mean costs."""
    groups = {}
    for r in rows:
        if r["rel_error"] is not None:
            groups.setdefault((r["case"].split(",")[0], r["setting"]), []).append(r)
    out = []
    for (scheme, setting), rs in groups.items():
        err = np.array([r["rel_error"] for r in rs])
        out.append({
            "scheme": scheme, "setting": setting, "starts": len(rs),
            "steps_per_strain": round(np.mean([r["steps_per_strain"] for r in rs]), 1),
            "cpu_per_strain_s": round(np.mean([r["cpu_per_strain_s"] for r in rs]), 3),
            "wall_per_strain_s": round(np.mean([r["wall_per_strain_s"] for r in rs]), 3),
            "rms_rel_error": float(f"{np.sqrt(np.mean(err**2)):.3e}"),
            "max_abs_rel_error": float(f"{np.max(np.abs(err)):.3e}"),
        })  # fmt: skip
    return out


def write_table(name, rows, title):
    path = OUT / f"simulator_{name}.csv"
    write_table_to(path, rows, title, cell=lambda v: "" if v is None else str(v))
    print(f"\n({path.relative_to(HERE.parent)})", flush=True)


def fit_exponent(n, cost):
    """Least-squares slope of log cost against log N and its standard error."""
    x, y = np.log(np.asarray(n, float)), np.log(np.asarray(cost, float))
    if x.size < 3:
        p = np.polyfit(x, y, 1)
        return float(p[0]), float("nan")
    p, cov = np.polyfit(x, y, 1, cov=True)
    return float(p[0]), float(np.sqrt(cov[0, 0]))


# --------------------------------------------------------------------------- main


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small version, under about 2 minutes")
    parser.add_argument("--only", nargs="+", choices=("phases", "timestep", "solver", "cutoff", "scaling"))
    parser.add_argument("--repeat", type=int, default=1, help="runs per timing, least CPU kept")
    args = parser.parse_args(argv)
    global REPEAT
    REPEAT = max(1, args.repeat)
    cfg = MODES["quick" if args.quick else "full"]
    todo = set(args.only or ("phases", "timestep", "solver", "cutoff", "scaling"))
    print(f"# simulator benchmark ({'quick' if args.quick else 'full'}), phi = {PHI}, sigma/sigma0 = {SIGMA}")
    cpu = platform.processor() or platform.machine()
    if Path("/proc/cpuinfo").exists():
        lines = Path("/proc/cpuinfo").read_text().splitlines()
        names = [line.split(":", 1)[1].strip() for line in lines if line.startswith("model name")]
        cpu = names[0] if names else cpu
    print(f"machine: {cpu}, {os.cpu_count()} cores, load average {os.getloadavg()}")
    blas = solver.cholmod_blas()
    print(f"CHOLMOD available: {cholmod_available()} (BLAS {blas or 'unknown'})")
    print(f"defaults: {IntegratorParameters()}")
    t_all = time.perf_counter()
    init500 = lfdem_initial(-1)
    run(init500, 1e-4, steps=2)  # compile (numba cache) outside every timing
    start, window = cfg["window_start"], cfg["window"]
    strain = start + window

    init2000 = None
    if todo & {"phases", "solver"}:
        init2000 = random_initial(2000)
        if cfg["transient_2000"] > 0:
            ds0, _, _ = run(init2000, cfg["transient_2000"], sample=0.01, snapshots=True)
            init2000 = last_state(ds0)

    if "phases" in todo:
        rows = []
        ds, tm, wall = run(init500, cfg["phase_strain"], sample=0.01, snapshots=True)
        rows.append(phase_row("N=500 from LF_DEM snapshot", 500, ds, tm, wall))
        ds, tm, wall = run(init2000, cfg["phase_strain_2000"], sample=0.01, snapshots=True)
        label = f"N=2000 random start + {cfg['transient_2000']} strain"
        rows.append(phase_row(label, 2000, ds, tm, wall))
        write_table("phases", rows, "Cost per unit strain and per step (ms) by phase")

    if "timestep" in todo:
        default = IntegratorParameters()
        scales = sorted(cfg["scales"], reverse=True)
        s_ref = min(scales) / 4
        rows = []
        for k in cfg["lfdem_snapshots"]:
            init = lfdem_initial(k)
            where = f"{default.method}, LF_DEM snapshot {k}"
            ref = run(init, strain, integrator=scaled_integrator(s_ref))
            ref_eta, _ = window_viscosity(ref[0], start)
            rows.append(accuracy_row(f"{where} (reference)", f"s={s_ref:g}", ref, start, None))
            for s in scales:
                res = run(init, strain, integrator=scaled_integrator(s))
                rows.append(accuracy_row(where, f"s={s:g}", res, start, ref_eta))
            for method in ("implicit", "heun"):  # the other schemes at the default step
                if method != default.method:
                    res = run(init, strain, integrator=IntegratorParameters(method=method))
                    label = where.replace(default.method, method)
                    rows.append(accuracy_row(label, "s=1", res, start, ref_eta))
            for disp in (1e-3, 2.5e-4):  # LF_DEM's scheme: Euler, displacement bound only
                euler = IntegratorParameters(method="euler", disp_max=disp, gap_fraction=1e6)
                res = run(init, strain, integrator=euler)
                label = where.replace(default.method, "euler (LF_DEM)")
                rows.append(accuracy_row(label, f"disp_max={disp:g}", res, start, ref_eta))
        title = (
            f"Speed against error, N = 500: eta_r over strain [{start}, {strain}] after the restart; "
            f"s scales disp_max = {default.disp_max:g} and gap_fraction = {default.gap_fraction:g}"
        )
        write_table("timestep", rows, title)
        write_table("timestep_summary", summarise(rows), "Speed against error over the starting snapshots")

    if "solver" in todo:
        rows = []
        names = ["cholmod", "superlu"] if cholmod_available() else ["superlu"]
        cases = ((500, init500, strain), (2000, init2000, start + cfg["phase_strain_2000"]))
        for n, init, length in cases:
            ref_eta = None
            for name in names:
                ds, tm, wall = res = run(init, length, integrator=IntegratorParameters(solver=name))
                row = {"N": n, **accuracy_row(name, "default step", res, start, None)}
                eta = window_viscosity(ds, start)[0]  # unrounded: backends agree to ~1e-7
                ref_eta = eta if ref_eta is None else ref_eta
                row["rel_error"] = float(f"{(eta - ref_eta) / ref_eta:.3e}")
                row["evaluations_per_step"] = round(tm.evaluations / tm.steps, 3)
                row["factorizations_per_step"] = round(tm.factorizations / tm.steps, 3)
                row["factorization_ms_per_step"] = round(1e3 * tm["factorization"] / tm.steps, 4)
                row["solve_ms_per_step"] = round(1e3 * tm["solve"] / tm.steps, 4)
                rows.append(row)
        write_table("solver", rows, "Solver backend, N = 500 and 2000 (error relative to the first backend)")

    if "cutoff" in todo:
        cutoffs = sorted(cfg["cutoffs"], reverse=True)
        rows, ref_eta = [], None
        for cut in cutoffs:
            ds, tm, wall = res = run(init500, strain, model=ModelParameters(lub_max_gap=cut))
            row = accuracy_row("lub_max_gap", f"{cut:g}", res, start, ref_eta)
            if ref_eta is None:
                ref_eta = window_viscosity(ds, start)[0]
                row["rel_error"] = 0.0
            rows.append(row)
        write_table("cutoff", rows, f"Lubrication cutoff, N = 500 (reference: cutoff {cutoffs[0]:g})")

    if "scaling" in todo:
        rows = []
        for n in cfg["scaling_n"]:
            t0 = time.perf_counter()
            init = random_initial(n)
            t_init = time.perf_counter() - t0
            run(init, 1.0, steps=2)  # first list and pattern outside the timing
            ds, tm, wall = run(init, 1.0, steps=cfg["scaling_steps"])
            row = phase_row(f"random start, {tm.steps} steps", n, ds, tm, wall)
            row["initial_configuration_s"] = round(t_init, 2)
            rows.append(row)
        sizes = [r["N"] for r in rows]
        slope, err = fit_exponent(sizes, [r["ms_per_step"] for r in rows])
        slope_cpu, err_cpu = fit_exponent(sizes, [r["cpu_ms_per_step"] for r in rows])
        for r in rows:
            r["fitted_exponent_wall"] = f"{slope:.3f} +- {err:.3f}"
            r["fitted_exponent_cpu"] = f"{slope_cpu:.3f} +- {err_cpu:.3f}"
        title = (
            f"Cost per step against N: CPU ms/step ~ N^{slope_cpu:.2f} (+- {err_cpu:.2f}), "
            f"wall ms/step ~ N^{slope:.2f} (+- {err:.2f})"
        )
        write_table("scaling", rows, title)

    print(f"\ntotal benchmark wall time {time.perf_counter() - t_all:.1f} s, load {os.getloadavg()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
