"""The study's MD: today's fixed grid against T_cl by bisection (md.t_placement bisect), side by side.

    python benchmarks/md_cost.py fixed  --work DIR    # the fixed grid (sweeps/paper.yaml's md section)
    python benchmarks/md_cost.py bisect --work DIR    # the new scheme, same grid and N = 4000, 8000
    python benchmarks/md_cost.py bisect-cutoff4 --work DIR   # the cutoff check: phi 0.76, rho 0.1 at 4 h*
    python benchmarks/md_cost.py bisect-tail0.01 --work DIR  # ... and at the former auto tail 0.01
    python benchmarks/md_cost.py table  --work DIR    # the tables (benchmarks/README.md "MD cost")

The first cut's grid: densities 0.1 and 0.2 (N = 1000, 2000 in the 100 x 100 box), seeds 1 and 3,
the potentials of phi_cst = 0.76 and phi_dst = 0.80 at sigma 2 -- the default run's
(results/potential/*.nc, N = 500: the paper-size potentials are lost). The fixed grid is the
protocol of sweeps/paper.yaml (9 temperatures, anneal 0.002 eps_well/tau from t_start 2, 1e5
production steps, frames every 5000, cutoff 4 h*), one md-run per point, without its slow-anneal
reruns. The new scheme is md-bisect with the same anneal rate, coarse temperatures 0.2 0.4 0.8 1.5,
ladder 0.025, resolution 0.05, productions of 25000-100000 steps (frames every 2500, the settle test
every 12500) and the auto cutoff (md.cutoff_tail's default). CPU seconds are those of every lmp
process (getrusage of the children) plus the Python of the runs' conversion, the settle tests and
md-state's analysis; runs two at a time at nice 10 on the shared machine. T_cl per (potential,
density, seed) is claim (g)'s (forcespace.claims.claim_md.clustering_temperatures on state.nc), its
error the standard error between the seeds.
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
POTENTIALS = {"phi0.76_sigma2": "results/potential/phi0.76_sigma2.nc",
              "phi0.8_sigma2": "results/potential/phi0.8_sigma2.nc"}  # fmt: skip
FIXED_T = [0.2, 0.25, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.5]
N_CUT, SEEDS = [1000, 2000], [1, 3]
COARSE = [0.2, 0.4, 0.8, 1.5]
BISECT_CFG = {"ladder_step": 0.025, "resolution": 0.05, "block_steps": 12500, "min_steps": 25000,
              "max_steps": 100000, "settle_n_sigmas": 2.0}  # fmt: skip
#: the bisection at other cutoffs, phi 0.76, rho 0.1 (md.cutoff 4.0, md.cutoff_tail 0.01)
CUTOFF_CHECK = ("bisect-cutoff4", "bisect-tail0.01")
#: the paper's grid: six densities, three seeds, two potentials
PAPER_N, PAPER_SEEDS = [1000, 2000, 3000, 4000, 6000, 8000], 3


def _cpu():
    s, c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return s.ru_utime + s.ru_stime, c.ru_utime + c.ru_stime


def _fixed_one(job):
    from forcespace.md.runner import run_md

    work, key, seed, n, t = job
    d = work / "fixed" / key
    out = d / f"seed{seed}" / f"rho{n / 1e4:g}_T{t:g}.nc"
    if out.exists():
        return None
    (s0, c0), w0 = _cpu(), time.time()
    run_md(d / "in.lmp", out, d / f"seed{seed}" / f"rho{n / 1e4:g}_T{t:g}.lammps.log", n, f"{t:g}", seed=seed)
    s1, c1 = _cpu()
    rec = {"potential": key, "seed": seed, "n": n, "T": t, "lmp_cpu_s": c1 - c0, "python_cpu_s": s1 - s0,
           "wall_s": time.time() - w0}  # fmt: skip
    with open(work / "fixed" / "fixed_runs.jsonl", "a") as f:
        f.write(json.dumps(rec) + "\n")
    return rec


def _bisect_one(job):
    from forcespace.md.adaptive import run_bisect

    work, key, seed, n, check, scheme = job
    d = work / scheme / key / f"seed{seed}" / (f"rho{n / 1e4:g}" + ("_check" if check else ""))
    if (d / "boundary.nc").exists():
        return None
    (s0, _), w0 = _cpu(), time.time()
    base = work / scheme / key
    run_bisect(base / "in.lmp", base / "pair.table", d, n, seed, COARSE, {}, BISECT_CFG, 2.0,
               anneal_check_factor=0.5 if check else None)  # fmt: skip
    rec = {"potential": key, "seed": seed, "n": n, "anneal_check": check, "python_cpu_s": _cpu()[0] - s0,
           "wall_s": time.time() - w0}  # fmt: skip
    with open(work / scheme / "bisect_jobs.jsonl", "a") as f:
        f.write(json.dumps(rec) + "\n")
    return rec


def run(scheme: str, work: Path, main: Path) -> None:
    from forcespace.md.inputs import MDParameters, build_inputs

    if scheme == "fixed":
        p = MDParameters(anneal_rate=0.002, production_steps=100000, dump_interval=5000)
        jobs = [(work, k, s, n, t) for s in SEEDS for k in POTENTIALS for n in N_CUT for t in FIXED_T]
        # density 0.1 (both seeds) first; then at 0.2 the temperatures around T_cl for both seeds
        # (what a cut run can compare), the rest last
        near = [0.5, 0.6, 0.8, 0.2]
        jobs.sort(key=lambda j: (j[3], j[3] > 1000 and j[4] not in near, SEEDS.index(j[2]),
                                 near.index(j[4]) if j[3] > 1000 and j[4] in near else j[4]))  # fmt: skip
        one = _fixed_one
    else:
        # the cutoff check: the grid's 4 h* and the former auto tail 0.01 (2.2 h*) against today's
        cutoff = {"bisect-cutoff4": {"cutoff": 4.0}, "bisect-tail0.01": {"cutoff_tail": 0.01}}.get(scheme, {})
        p = MDParameters(anneal_rate=0.002, production_steps=100000, dump_interval=2500,
                         **{"cutoff": "auto", **cutoff})  # fmt: skip
        if scheme == "bisect":
            jobs = [(work, k, s, n, False, scheme) for n in N_CUT for s in SEEDS for k in POTENTIALS]
        elif scheme in CUTOFF_CHECK:  # does the cutoff or the scheme move T_cl at phi 0.76?
            jobs = [(work, "phi0.76_sigma2", s, 1000, False, scheme) for s in SEEDS]
        else:  # the densities the first cut did not run, one job each, apart from the cut's pool
            scheme = "bisect"
            jobs = [(work, "phi0.8_sigma2", 1, n, False, scheme) for n in (8000, 4000)]
        one = _bisect_one
    for key, pot in POTENTIALS.items():
        if not (work / scheme / key / "in.lmp").exists():
            build_inputs(main / pot, work / scheme / key, p)
    with Pool(2) as pool:
        for rec in pool.imap(one, jobs):
            print(rec, flush=True)


NVE_INPUT = """units lj
dimension 2
atom_style atomic
region box block 0 {box} 0 {box} -0.5 0.5
create_box 1 box
mass 1 1.0
pair_style table linear {table_points}
pair_coeff 1 1 {table} {table_keyword} {cutoff:.10g}
neighbor {skin} bin
neigh_modify every 1 delay 0 check yes
create_atoms 1 random {n} 7 NULL overlap {overlap} maxtry 1000
fix flat all enforce2d
minimize 1e-6 1e-8 1000 10000
reset_timestep 0
velocity all create {t0} 8 dist gaussian mom yes rot no
fix nve all nve
timestep {dt}
thermo_style custom step time temp pe ke etotal
thermo_modify norm yes
thermo {every}
run {steps}
"""


def timestep_check(work: Path, main: Path) -> str:
    """NVE energy conservation with each potential's auto cutoff (300 particles at the density 0.2 of
    the cut, 10 tau from kT = 2 eps_well, the hottest a run gets): max |E(t) - E(0)| per particle and
    the drift over the run, in eps_well, at three time steps, against the 1e-3 bound of
    tests/test_md_lammps.py."""
    from forcespace.md.inputs import MDParameters, build_inputs, read_input_parameters
    from forcespace.md.runner import run_lammps

    rows = []
    for key, pot in POTENTIALS.items():
        d = work / "nve" / key
        build_inputs(main / pot, d, MDParameters(cutoff="auto", box=(38.73, 38.73)))
        meta = read_input_parameters(d / "in.lmp")
        eps, tau = meta["eps_well"], meta["tau"]
        for dt in (0.0025, 0.005, 0.01):
            steps = round(10 / dt)
            table = {k: meta[k] for k in ("table_points", "table_keyword", "cutoff", "skin", "overlap")}
            text = NVE_INPUT.format(box=38.73, table=d / "pair.table", n=300, t0=2 * eps, dt=dt * tau,
                                    every=steps // 200, steps=steps, **table)  # fmt: skip
            (d / f"in.nve{dt}").write_text(text)
            log = run_lammps(d / f"in.nve{dt}", d / f"nve{dt}.log", cwd=d)
            lines = log.read_text().splitlines()
            start = [k for k, line in enumerate(lines) if line.split()[:1] == ["Step"]][-1]
            rows_ = []
            for line in lines[start + 1 :]:
                if line.startswith("Loop time"):
                    break
                rows_.append([float(v) for v in line.split()])
            data = np.array(rows_)
            t, e = data[:, 1] / tau, data[:, 5] / eps
            drift = np.polyfit(t, e, 1)[0] * t[-1]
            rows.append(
                f"| {key} | {meta['cutoff']:.3f} | {dt:g} | {np.abs(e - e[0]).max():.2e} | {drift:.1e} |"
            )
    head = "| potential | cutoff (h*) | dt (tau) | max abs(E - E0) (eps_well) | drift over 10 tau |"
    return "\n".join(
        ["### Time step: NVE energy with the auto cutoff", "", head, "|---|---|---|---|---|", *rows]
    )


# ------------------------------------------------------------------ the tables


def _records(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()] if path.exists() else []


def _state(paths, boundaries=()) -> tuple:
    """state.nc dataset of runs (or boundary files) and the CPU seconds of md-state's analysis;
    kept in a cache beside the runs (keyed by the files), so a second table analyses only new runs."""
    import hashlib

    import xarray as xr

    from forcespace.md.state import DEFAULTS, classify_runs

    files = sorted(str(x) for x in [*paths, *boundaries])
    cache = Path(files[0]).parent / f".state_{hashlib.sha1(' '.join(files).encode()).hexdigest()[:12]}.nc"
    if cache.exists():
        ds = xr.load_dataset(cache)
        return ds, float(ds.attrs["analysis_cpu_s"])
    t0 = time.process_time()
    settings = dict(DEFAULTS)
    runs, slow = list(paths), []
    if boundaries:
        from forcespace.md.dataset import bisect_runs

        for b in boundaries:
            r, _ = bisect_runs(b)
            runs += r
    ds = classify_runs(runs, slow, settings, {}, "md_cost", log=lambda *_: None, boundaries=boundaries)
    seconds = time.process_time() - t0
    ds = ds.assign_attrs(classifier_s_q_threshold=settings["s_q_threshold"], analysis_cpu_s=seconds)
    ds.to_netcdf(cache)
    return ds, seconds


def _loop_cpu(log: Path) -> float:
    """CPU seconds of a LAMMPS log's runs: each loop's wall time times its '% CPU use'."""
    lines = log.read_text(errors="replace").splitlines()
    total = 0.0
    for k, line in enumerate(lines[:-1]):
        if line.startswith("Loop time of ") and "CPU use" in lines[k + 1]:
            total += float(line.split()[3]) * float(lines[k + 1].split("%")[0]) / 100
    return total


def _steps(t: float) -> float:
    """Steps of a fixed-grid run at T: its anneal from t_start 2 at 0.002 eps_well/tau (time step
    0.005 tau) and 1e5 production steps."""
    return (2.0 - t) / (0.002 * 0.005) + 100000


def _cutoff_check(work: Path, states: dict) -> list[str]:
    """T_cl per seed at phi 0.76, rho 0.1 of the fixed grid (4 h*) and of the bisection at today's
    auto cutoff, at 4 h* and at the former tail 0.01; the differences seed by seed (paired: the
    same seed's anneal), their mean and its standard error between the seeds."""
    import xarray as xr

    from forcespace.claims.claim_md import clustering_temperatures
    from forcespace.claims.statistics import replica_mean

    key, n, rho = "phi0.76_sigma2", 1000, 0.1
    tcl, cutoff = {}, {}
    for name, folder in (("fixed", "fixed"), ("bisect", "bisect"), *((c, c) for c in CUTOFF_CHECK)):
        for seed in SEEDS:
            if name == "fixed":
                ds = states.get(("fixed", key, n, seed))
                c = 4.0
            else:
                boundary = work / folder / key / f"seed{seed}" / f"rho{rho:g}" / "boundary.nc"
                if not boundary.exists():
                    continue
                ds, _ = _state([], [boundary])
                with xr.open_dataset(boundary) as b:
                    c = float(b.attrs["lammps_cutoff"])
            if ds is not None:
                tcl[name, seed] = clustering_temperatures(ds)[round(rho, 9)]
                cutoff[name] = c
    names = [x for x in ("fixed", "bisect", *CUTOFF_CHECK) if x in cutoff]
    if not names:
        return []
    head = "| scheme | cutoff (h*) | " + " | ".join(f"T_cl seed {s}" for s in SEEDS) + " | T_cl |"
    out = ["", f"### The cutoff at {key}, rho {rho:g}: T_cl per seed", "", head,
           "|---|---|" + "---|" * (len(SEEDS) + 1)]  # fmt: skip
    for name in names:
        ts = [tcl.get((name, s), float("nan")) for s in SEEDS]
        m, e, _ = replica_mean(ts)
        out.append(
            f"| {name} | {cutoff[name]:.3f} | "
            + " | ".join(f"{t:.3f}" for t in ts)
            + f" | {m:.3f} ± {e:.3f} |"
        )
    out += ["", "| difference (seed by seed) | " + " | ".join(f"seed {s}" for s in SEEDS) + " | mean |",
            "|---|" + "---|" * (len(SEEDS) + 1)]  # fmt: skip
    for a, b, what in (("bisect-cutoff4", "fixed", "the scheme at 4 h*"),
                       ("bisect-cutoff4", "bisect", "4 h* against today's auto cutoff"),
                       ("bisect-cutoff4", "bisect-tail0.01", "4 h* against the auto cutoff at tail 0.01"),
                       ("bisect", "fixed", "today's bisection against the grid")):  # fmt: skip
        if a in cutoff and b in cutoff:
            d = [tcl.get((a, s), float("nan")) - tcl.get((b, s), float("nan")) for s in SEEDS]
            m, e, _ = replica_mean(d)
            out.append(
                f"| {what} ({a} - {b}) | " + " | ".join(f"{x:+.3f}" for x in d) + f" | {m:+.3f} ± {e:.3f} |"
            )
    return [*out, ""]


def table(work: Path) -> str:
    import xarray as xr

    from forcespace.claims.claim_md import clustering_temperatures
    from forcespace.claims.statistics import replica_mean

    fixed = _records(work / "fixed" / "fixed_runs.jsonl")
    jobs = [j for j in _records(work / "bisect" / "bisect_jobs.jsonl") if not j["anneal_check"]]
    rows, labels, tcl, cut = [], [], {}, {}
    states = {}
    for key in POTENTIALS:
        for n in N_CUT:
            rho = n / 1e4
            f_cpu, b_cpu, f_t, b_t, f_runs, b_runs = 0.0, 0.0, [], [], 0, 0
            complete = {"fixed": 0, "bisect": 0}
            for seed in SEEDS:
                recs = [r for r in fixed if (r["potential"], r["seed"], r["n"]) == (key, seed, n)]
                if len(recs) >= 4:
                    paths = [
                        work / "fixed" / key / f"seed{seed}" / f"rho{rho:g}_T{r['T']:g}.nc" for r in recs
                    ]
                    ds, analysis = _state(paths)
                    states["fixed", key, n, seed] = ds
                    # a cut grid: the temperatures not run cost their steps at the CPU per step of
                    # this (potential, N)'s measured runs, and their analysis the measured mean
                    measured = [r for r in fixed if (r["potential"], r["n"]) == (key, n)]
                    per_step = np.mean([r["lmp_cpu_s"] / _steps(r["T"]) for r in measured])
                    missing = [t for t in FIXED_T if t not in {r["T"] for r in recs}]
                    f_cpu += sum(r["lmp_cpu_s"] + r["python_cpu_s"] for r in recs) + analysis
                    f_cpu += sum(per_step * _steps(t) + analysis / len(recs) for t in missing)
                    f_t.append(clustering_temperatures(ds)[round(rho, 9)])
                    f_runs += len(recs)
                    cut[key, n] = len(missing)
                    complete["fixed"] += 1
                job = [j for j in jobs if (j["potential"], j["seed"], j["n"]) == (key, seed, n)]
                boundary = work / "bisect" / key / f"seed{seed}" / f"rho{rho:g}" / "boundary.nc"
                if job and boundary.exists():
                    ds, analysis = _state([], [boundary])
                    states["bisect", key, n, seed] = ds
                    with xr.open_dataset(boundary) as b:
                        lmp = float(b.attrs["cpu_seconds_total"])
                        b_runs += b.sizes["temperature"]
                    b_cpu += lmp + job[0]["python_cpu_s"] + analysis
                    b_t.append(clustering_temperatures(ds)[round(rho, 9)])
                    complete["bisect"] += 1
                if ("fixed", key, n, seed) in states and ("bisect", key, n, seed) in states:
                    a, b = states["fixed", key, n, seed], states["bisect", key, n, seed]
                    for t in b["temperature"].values:
                        if t in a["temperature"].values:
                            la = int(a["label"].sel(temperature=t).values[0])
                            lb = int(b["label"].sel(temperature=t).values[0])
                            if lb >= 0:
                                labels.append((key, rho, seed, float(t), la, lb))
            fm, fe, _ = replica_mean(f_t)
            bm, be, _ = replica_mean(b_t)
            tcl[key, rho] = (fm, fe, bm, be)
            agree = "" if not (np.isfinite(fe) and np.isfinite(be)) else (
                "yes" if abs(fm - bm) <= 2 * np.hypot(fe, be) else "no")  # fmt: skip
            # per seed: the two schemes may have run different numbers of seeds
            runs_of = ((b_cpu, complete["bisect"]), (f_cpu, complete["fixed"]))
            per_seed = [c / k if k else float("nan") for c, k in runs_of]
            ratio = per_seed[0] / per_seed[1]
            f_each, b_each = (" ".join(f"{t:.3f}" for t in ts) for ts in (f_t, b_t))
            cells = [key, f"{rho:g}", complete["fixed"], f_runs, f"{f_cpu:.0f}", f_each,
                     f"{fm:.3f} ± {fe:.3f}", complete["bisect"], b_runs, f"{b_cpu:.0f}", b_each,
                     f"{bm:.3f} ± {be:.3f}", f"{ratio:.2f}", agree]  # fmt: skip
            rows.append("| " + " | ".join(map(str, cells)) + " |")
    head = ["potential", "rho", "fixed seeds", "runs", "CPU s", "T_cl per seed", "T_cl", "bisect seeds",
            "runs", "CPU s", "T_cl per seed", "T_cl", "CPU ratio per seed", "agree (2 sigma)"]  # fmt: skip
    out = ["### Fixed grid against bisection (first cut's grid)", "", "| " + " | ".join(head) + " |",
           "|" + "---|" * len(head), *rows, ""]  # fmt: skip
    if any(cut.values()):
        notes = [f"{k} N = {n}: {m} of 9 temperatures per seed not run" for (k, n), m in cut.items() if m]
        out += ["Fixed-grid CPU s include " + ", ".join(notes) + ", at the measured CPU per step of that "
                "potential and N.", ""]  # fmt: skip
    out += _cutoff_check(work, states)
    agree = sum(la == lb for *_, la, lb in labels)
    out += [f"### Labels point by point ({agree} of {len(labels)} agree)", "",
            "| potential | rho | seed | T | fixed | bisect |", "|---|---|---|---|---|---|"]  # fmt: skip
    from forcespace.md.dataset import LABELS

    out += [f"| {k} | {r:g} | {s} | {t:g} | {LABELS[a]} | {LABELS[b]} |" for k, r, s, t, a, b in labels]
    # cost per job and per run of the new scheme at every N, measured: LAMMPS (every process) and
    # Python (the job's settle tests and conversions, and md-state's analysis)
    per_n, ratio = {}, []
    for j in jobs:
        rho = j["n"] / 1e4
        boundary = work / "bisect" / j["potential"] / f"seed{j['seed']}" / f"rho{rho:g}" / "boundary.nc"
        with xr.open_dataset(boundary) as b:
            lmp = float(b.attrs["cpu_seconds_total"])
            runs, settled = b.sizes["temperature"], int(b["settled"].sum())
        ds, analysis = _state([], [boundary])
        ratio.append((j["python_cpu_s"] + analysis) / analysis)
        per_n.setdefault(j["n"], []).append((lmp, j["python_cpu_s"] + analysis, runs, settled, "whole", 0.0))
    for n, key in ((4000, "phi0.8_sigma2"), (8000, "phi0.8_sigma2")):
        folder = work / "bisect" / key / "seed1" / f"rho{n / 1e4:g}"
        if n in per_n or not (folder / "work" / "anneal_main.log").exists():
            continue
        # a job still running: its anneal (LAMMPS's loop time x its CPU share) and finished runs
        anneal = _loop_cpu(folder / "work" / "anneal_main.log")
        lmp, runs, analysis = anneal, 0, 0.0
        for run in sorted(folder.glob("T*.nc")):
            with xr.open_dataset(run) as r:
                lmp += float(r.attrs["cpu_seconds"])
            t0 = time.process_time()
            from forcespace.md.state import analyse_run

            analyse_run(run)
            analysis += time.process_time() - t0
            runs += 1
        if runs:
            python = analysis * float(np.mean(ratio)) if ratio else float("nan")
            per_n[n] = [(lmp, python, runs, runs, f"{runs} runs done", anneal)]
    head = "| N | rho | jobs | LAMMPS CPU s | Python CPU s | runs | CPU s per run | settled |"
    out += ["", "### Cost of the new scheme per job (one potential, density and seed), measured", "", head,
            "|---|---|---|---|---|---|---|---|"]  # fmt: skip
    measured = {}
    mean_runs = np.mean([x[2] for n in N_CUT for x in per_n.get(n, [])] or [np.nan])
    for n in sorted(per_n):
        lmp = np.array([x[0] for x in per_n[n]])
        py = np.array([x[1] for x in per_n[n]])
        runs = np.array([x[2] for x in per_n[n]])
        per_run = (lmp + py) / runs
        whole = all(x[4] == "whole" for x in per_n[n])
        if whole:
            measured[n], note = float(np.mean(lmp + py)), ""
        else:  # the anneal, and the cut's mean number of runs at this N's measured cost per production
            anneal = per_n[n][0][5]
            per_run = (lmp - anneal + py) / runs
            measured[n] = float(anneal + per_run.mean() * mean_runs)
            note = f" ({per_n[n][0][4]}; per run without the anneal; a job: {mean_runs:.1f} runs)"
        cells = [n, f"{n / 1e4:g}", len(lmp), f"{lmp.mean():.0f}", f"{py.mean():.0f}", f"{runs.mean():.1f}",
                 f"{per_run.mean():.1f}", f"{sum(x[3] for x in per_n[n])} of {runs.sum()}{note}"]  # fmt: skip
        out.append("| " + " | ".join(map(str, cells)) + " |")
    ns = np.array(sorted(measured))
    if len(ns) < 2 or ns.min() > min(PAPER_N) or ns.max() < max(PAPER_N):
        have = ", ".join(map(str, ns))
        out += ["", f"Paper's grid: not priced (measured N {have}; its N {min(PAPER_N)}-{max(PAPER_N)} "
                "need both ends measured, nothing is extrapolated)."]  # fmt: skip
    else:
        logc = np.log([measured[n] for n in ns])
        total, parts = 0.0, []
        for n in PAPER_N:
            c = measured.get(n, float(np.exp(np.interp(np.log(n), np.log(ns), logc))))
            parts.append(f"{n}: {c:.0f}{'' if n in measured else ' (between measured N)'}")
            total += c * PAPER_SEEDS * len(POTENTIALS)
        grid = f"N {', '.join(map(str, PAPER_N))} x {PAPER_SEEDS} seeds x 2 potentials"
        out += ["", f"Paper's grid ({grid}), CPU s per job {'; '.join(parts)}: "
                f"**{total / 3600:.2f} CPU-hours** (slow-anneal reruns apart)."]  # fmt: skip
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "what", nargs="?", choices=("fixed", "bisect", "bisect-large", *CUTOFF_CHECK, "table", "timestep")
    )
    ap.add_argument("--quick", action="store_true", help="(run_all.py) no quick mode: say so and exit")
    ap.add_argument("--work", type=Path, default=HERE / "out" / "md_cost", help="run folder")
    ap.add_argument("--main", type=Path, default=HERE.parent, help="checkout whose results/potential is used")
    args = ap.parse_args(argv)
    if args.quick or args.what is None:
        print("md_cost.py: no quick mode; its runs take about 1.5 CPU-hours (benchmarks/README.md)")
        return 0
    if args.what == "table":
        print(table(args.work))
    elif args.what == "timestep":
        print(timestep_check(args.work, args.main))
    else:
        run(args.what, args.work, args.main)
    return 0


if __name__ == "__main__":
    sys.exit(main())
