"""Why phi = 0.80 jams here and flows in the paper: LF_DEM and our simulator side by side
(docs/jam_protocol.md).

    python benchmarks/jam_protocol.py run --variant V --n N --seed K --sigma S [--out DIR]
        [--lfdem PATH] [--disp-max D] [--strain 3] [--transient 1] [--max-cpu SECONDS] [--resume]
    python benchmarks/jam_protocol.py table [--out DIR] [--md FILE] [--png FILE]

Variants, all at phi = 0.80, mu = 1, from one start per (N, seed) so that they differ only in
the protocol:

- `lfdem`: LF_DEM (ryseto/LF_DEM, built outside the repository; benchmarks/README.md "LF_DEM
  beside us" says how) with the sample's parameters.txt ($FORCESPACE_LFDEM_SAMPLE, default
  shared/samples/lfdem beside the checkout) and its own stiffness rule, `auto_determine_knkt = true`,
  `overlap_target = 0.03` (the paper's 3 %), starting from kn = 200 sigma, kt = 0.5 kn; the rule's
  tangential part at LF_DEM's default `disp_tan_target` (0.05), and its default bounds on kn and kt
  (1000 to 1e6 F0/a). It adapts kn for the whole run, as LF_DEM does. The bounds stay: the rule's
  first step relaxes over the whole strain since 0 (about 0.2 = 10 memory strains), which
  overshoots far below zero, and only the lower bound catches it (opened to 1 F0/a, kn fell to 1
  at strain 0.2 and the packing was kicked to gammadot ~ 1 before the rule recovered).
  `--disp-max D` runs it at its own disp_max D instead of the sample's 1e-3 (its explicit step
  dt = disp_max / largest speed; docs/jam_protocol.md "LF_DEM's creep and its step").
- `ours-lfdem`: our simulator with LF_DEM's rule (`--contact-stiffness lfdem`,
  forcespace.simulate.stiffness), kt = 0.5 kn.
- `ours-tuned`: our simulator with ours (`--contact-stiffness tuned`, frozen after the transient).

Starts: our seeded random configuration (forcespace.simulate.initial.random_configuration, the
start `simulate --seed K` makes) written in LF_DEM's format (DIR/starts/) and read back by both
codes (ours through `import-lfdem --conf`). Every run: strain 3, transient 1 (production 2),
time-series samples every 0.01 strain (both codes), one thread, `nice -n 19` by the caller.

Jam: our simulator stops a run whose mean eta_r over its last 2000 steps (at least 100
1/gammadot0) exceeds 1e5 (`simulate.jam_viscosity`). LF_DEM has no such stop (a run can go
through a jam and flow again), so it runs on and the driver applies the same criterion after the
fact, on its time series (data rows every 0.01 strain plus progress lines every 10 1/gammadot0 of
simulated time from a time-based configuration clock): a window of 100 1/gammadot0 in which the
strain advanced less than 100 sigma / 1e5. The driver stops LF_DEM (SIGINT: it checkpoints and
exits) when the strain has advanced less than that over 1000 1/gammadot0 (ten jam windows, a
persistent jam), or at --max-cpu; LF_DEM's own guard stops it when |gammadot| < 1e-4 at 21 outputs
in a row. `--resume` continues a stopped LF_DEM run from its checkpoint (`resume_lfdem`, kn and kt
held where the rule left them), within --max-cpu over all its parts.

Each run's row is DIR/rows/V_N{N}_seed{K}_sigma{S}.json; `table` prints them (markdown) and draws
eta_r and the largest overlap against sigma (--png).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from _sample import SAMPLE

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
PHI, OVERLAP_TARGET, KN_PER_SIGMA = 0.80, 0.03, 200.0
#: our jam rule (simulate.jam_viscosity, jam_time), applied to both codes
JAM_VISCOSITY, JAM_TIME = 1e5, 100.0
#: the strain from which the table's second eta_r runs (past the rules' first adaptations at 0.2)
LATE_STRAIN = 0.3
#: LF_DEM is stopped after this many jam windows without the strain a flowing state makes in one
PERSISTENT_JAM_WINDOWS = 10
VARIANTS = ("lfdem", "ours-lfdem", "ours-tuned")
LABELS = {
    "lfdem": "LF_DEM, its rule (auto_determine_knkt)",
    "ours-lfdem": "ours, LF_DEM's rule",
    "ours-tuned": "ours, our rule (tuned)",
}
#: the name suffix of a run of ours without the jam stop (`--through`: it runs on through jams, as
#: LF_DEM does, to the strain or the step budget)
THROUGH, THROUGH_STEPS = "+through", 60_000
#: the name suffix of a run of ours with LF_DEM's time stepping (`--euler`: Euler, disp_max 1e-3)
EULER, EULER_ARGS = "+euler", ["--method", "euler", "--disp-max", "0.001"]
#: the name suffix of an LF_DEM run at its own disp_max (`--disp-max`; the sample's is 1e-3): its
#: explicit step, dt = disp_max / (largest non-affine or sliding speed), is the one it converges in
DISP_MAX = "+dm"
ONE_THREAD = {"OMP_NUM_THREADS": "1", "OMP_THREAD_LIMIT": "1", "OPENBLAS_NUM_THREADS": "1"}
LFDEM_LINE = re.compile(r"time:\s*([-+.\deE]+)\s*,\s*strain:\s*([-+.\deE]+)")
TICK = os.sysconf("SC_CLK_TCK")


def stem(n: int, seed: int) -> str:
    return f"D2N{n}VF{PHI:g}Bidi1.4_0.5Square_{seed}"


def case_name(
    variant: str, n: int, seed: int, sigma: float, through=False, kt_ratio=0.5, euler=False, disp_max=None
) -> str:
    kt = f"+kt{kt_ratio:g}" if kt_ratio != 0.5 else ""
    dm = f"{DISP_MAX}{disp_max:g}" if disp_max is not None else ""
    steps = f"{THROUGH if through else ''}{kt}{EULER if euler else ''}{dm}"
    return f"{variant}{steps}_N{n}_seed{seed}_sigma{sigma:g}"


# ---------------------------------------------------------------------------------------- starts
def prepare_start(out: Path, n: int, seed: int) -> tuple[Path, Path]:
    """(LF_DEM start, our configuration file) of (n, seed): our seeded random configuration in
    LF_DEM's format (small discs first, x-z plane), and that file imported back."""
    starts = out / "starts"
    starts.mkdir(parents=True, exist_ok=True)
    dat, conf = starts / f"{stem(n, seed)}.dat", starts / f"{stem(n, seed)}.nc"
    if not dat.exists():
        from forcespace.simulate.initial import random_configuration

        radius, box, pos = random_configuration(n, PHI, seed)
        order = np.argsort(radius, kind="stable")
        n1 = int(np.sum(radius == radius.min()))
        lx = float(box[0])
        vf1, vf2 = (
            float(np.sum(np.pi * radius[radius == r] ** 2)) / lx**2 for r in (radius.min(), radius.max())
        )
        lines = [
            "# np1 np2 vf lx ly lz vf1 vf2 disp",
            f"# {n1} {n - n1} {PHI:g} {lx!r} 0 {lx!r} {vf1:.6f} {vf2:.6f} 0",
        ]
        lines += [f"{float(pos[i, 0])!r} 0 {float(pos[i, 1])!r} {float(radius[i]):g}" for i in order]
        tmp = dat.with_suffix(".tmp")
        tmp.write_text("\n".join(lines) + "\n")
        tmp.rename(dat)
    if not conf.exists():
        cmd = [sys.executable, "-m", "forcespace", "import-lfdem", "--conf", str(dat), "--out", str(conf)]
        subprocess.run(cmd, check=True, env=dict(os.environ, PYTHONPATH=str(ROOT / "src")))
    return dat, conf


# ---------------------------------------------------------------------------------------- LF_DEM
def lfdem_parameters(strain: float, disp_max: float | None = None, stiffness=None) -> str:
    """The sample's parameters.txt run to `strain`, at disp_max and with LF_DEM's stiffness rule;
    `stiffness` = (kn, kt) in F0/a instead holds both fixed (a continuation, `resume_lfdem`)."""
    params = (SAMPLE / "parameters.txt").read_text()
    params = re.sub(r"time_end\s*=\s*[^;]+;", f"time_end = {strain:g}h;", params)
    if disp_max is not None:
        params, found = re.subn(r"disp_max\s*=\s*[^;]+;", f"disp_max = {disp_max:g};", params)
        params += "" if found else f"disp_max = {disp_max:g};\n"
    # a time-based configuration clock: progress lines (and snapshots) also while the strain stalls
    params = re.sub(r"time_interval_output_config\s*=\s*[^;]+;", "time_interval_output_config = 10r;", params)
    if stiffness is not None:
        kn, kt = stiffness
        params = re.sub(r"^kn\s*=\s*[^;\n]+;", f"kn = {kn!r}r;", params, count=1, flags=re.M)
        params = re.sub(r"^kt\s*=\s*[^;\n]+;", f"kt = {kt!r}r;", params, count=1, flags=re.M)
        return (
            params
            + "/* a continuation: kn, kt held where the rule left them */\nauto_determine_knkt = false;\n"
        )
    return params + (
        "/* LF_DEM's own stiffness rule at the paper's 3 % (benchmarks/jam_protocol.py) */\n"
        f"auto_determine_knkt = true;\noverlap_target = {OVERLAP_TARGET:g};\n"
    )


def cpu_seconds(pid: int) -> float:
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK


def run_lfdem(
    binary: Path, where: Path, dat: Path, sigma: float, strain: float, max_cpu: float, disp_max=None
) -> dict:
    """Run LF_DEM to `strain`, stopping it at a persistent jam or at max_cpu; (time, strain, CPU s)
    of every progress line go to progress.jsonl."""
    where.mkdir(parents=True, exist_ok=True)
    for old in where.glob("*_stress*"):
        old.unlink()
    (where / dat.name).write_text(dat.read_text())
    (where / "parameters.txt").write_text(lfdem_parameters(strain, disp_max))
    cmd = [str(binary), "-s", f"{sigma:g}r", dat.name, "parameters.txt"]
    return drive_lfdem(cmd, where, sigma, max_cpu, records=[], cpu_before=0.0)


def resume_lfdem(
    binary: Path, where: Path, sigma: float, strain: float, max_cpu: float, disp_max=None
) -> dict:
    """Continue a stopped LF_DEM run from its last checkpoint (chk_ and conf_ files, written at every
    output) to `strain`, within max_cpu CPU s over all its invocations.

    The checkpoint carries the clock, the positions and the contacts' springs, not the stiffness
    rule's running averages: restarted, the rule's first step would scale by the whole strain since 0
    and kick kn several-fold. So the continuation holds kn and kt at the run's last data row. The
    rule moves them by strain, so in a stall (what a continuation is for) this is the run LF_DEM
    would have made."""
    previous = json.loads((where / "run.json").read_text()) if (where / "run.json").exists() else None
    chk = sorted(where.glob("chk_*_stress*.dat"))
    if previous is None or len(chk) != 1:
        raise SystemExit(f"{where}: no stopped LF_DEM run to resume (run.json and one chk_*.dat needed)")
    name = chk[0].name[len("chk_") : -len(".dat")]
    ts = lfdem_series(where)
    kn, kt = float(ts["kn"][-1]), float(ts["kt"][-1])
    # copies: LF_DEM rewrites its chk_ and conf_ files at its first output
    start = where / "resume"
    start.mkdir(exist_ok=True)
    for f in (chk[0], where / f"conf_{name}.dat"):
        (start / f.name).write_bytes(f.read_bytes())
    (start / "parameters.txt").write_text(lfdem_parameters(strain, disp_max, stiffness=(kn, kt)))
    cmd = [str(binary), "-c", f"resume/chk_{name}.dat", "-s", f"{sigma:g}r", "-n",
           f"resume/conf_{name}.dat", "resume/parameters.txt"]  # fmt: skip
    records = progress_records(where)
    t, s = (records[-1][0], records[-1][1]) if records else (float("nan"), float("nan"))
    run = drive_lfdem(cmd, where, sigma, max_cpu, records, previous["cpu"], append=True)
    run["resumes"] = previous.get("resumes", []) + [dict(time=t, strain=s, kn=kn, kt=kt, cpu=previous["cpu"])]
    return run


def drive_lfdem(cmd, where: Path, sigma: float, max_cpu: float, records: list, cpu_before: float,
                append: bool = False) -> dict:  # fmt: skip
    """Run one LF_DEM invocation in `where`, appending its progress lines (time, strain, CPU s
    summed over the invocations) to progress.jsonl, and stop it (SIGINT: it checkpoints) at a
    persistent jam over all the records, or when the CPU summed over the invocations passes
    max_cpu."""
    env = dict(os.environ, **ONE_THREAD)
    stop = "strain"
    window = PERSISTENT_JAM_WINDOWS * JAM_TIME
    mode = "a" if append else "w"
    with open(where / "run.log", mode) as log, open(where / "progress.jsonl", mode) as prog:
        proc = subprocess.Popen(cmd, cwd=where, env=env, text=True, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)  # fmt: skip
        for line in proc.stdout:
            log.write(line)
            m = LFDEM_LINE.search(line)
            if not m:
                continue
            try:
                cpu = cpu_before + cpu_seconds(proc.pid)
            except OSError:
                continue
            rec = (float(m.group(1)), float(m.group(2)), cpu)
            records.append(rec)
            prog.write(json.dumps(rec) + "\n")
            prog.flush()
            t, s = rec[0], rec[1]
            past = [r for r in records if r[0] <= t - window]
            if stop == "strain" and past and s - past[-1][1] < window * sigma / JAM_VISCOSITY:
                stop = (
                    f"persistent jam (strain < {window * sigma / JAM_VISCOSITY:g} in {window:g} 1/gammadot0)"
                )
                proc.send_signal(signal.SIGINT)
            elif stop == "strain" and cpu > max_cpu:
                stop = f"CPU budget {max_cpu:g} s"
                proc.send_signal(signal.SIGINT)
        _, status, usage = os.wait4(proc.pid, 0)
    code = os.waitstatus_to_exitcode(status)
    if stop == "strain" and code != 0:
        tail = (where / "run.log").read_text()[-400:]
        stop = (
            "LF_DEM's rest guard (|gammadot| < 1e-4 at 21 outputs)"
            if "updateUnscaled" in tail
            else f"exit {code}"
        )
    return dict(stop=stop, exit=code, cpu=cpu_before + usage.ru_utime + usage.ru_stime)


def progress_records(where: Path) -> list[tuple]:
    """The driver's progress lines of an LF_DEM run: (time, strain, CPU s over all its parts)."""
    path = where / "progress.jsonl"
    return [tuple(json.loads(x)) for x in path.read_text().splitlines() if x] if path.exists() else []


def lfdem_series(where: Path) -> dict:
    """LF_DEM's data rows (time, strain, largest overlap = -min gap, kn, kt) merged with the
    progress lines' (time, strain)."""
    data = np.loadtxt(next(where.glob("data_*.dat")), ndmin=2)
    prog = progress_records(where)
    t = np.r_[data[:, 0], [p[0] for p in prog]]
    s = np.r_[data[:, 1], [p[1] for p in prog]]
    k = np.argsort(t, kind="stable")
    return dict(time=data[:, 0], strain=data[:, 1], overlap=np.maximum(0.0, -data[:, 15]),
                kn=data[:, 24], kt=data[:, 25], track_time=t[k], track_strain=s[k])  # fmt: skip


# ---------------------------------------------------------------------------------------- ours
def run_ours(variant: str, where: Path, conf: Path, sigma: float, n: int, strain: float, transient: float,
             through: bool = False, kt_ratio: float = 0.5, euler: bool = False):  # fmt: skip
    where.mkdir(parents=True, exist_ok=True)
    rule = {"ours-lfdem": "lfdem", "ours-tuned": "tuned"}[variant]
    cmd = [sys.executable, "-m", "forcespace", "simulate", "--phi", f"{PHI:g}", "--sigma", f"{sigma:g}",
           "--n", str(n), "--strain", f"{strain:g}", "--transient-strain", f"{transient:g}",
           "--initial", str(conf), "--contact-stiffness", rule, "--kn-per-sigma", f"{KN_PER_SIGMA:g}",
           "--overlap-target", f"{OVERLAP_TARGET:g}", "--kt-ratio", f"{kt_ratio:g}", "--mu", "1",
           "--max-overlap", "0.5", "--snapshot-interval", "0.5", "--sample-interval", "0.01",
           "--checkpoint", str(where / "checkpoint.nc"), "--checkpoint-minutes", "2", "--resume",
           "--out", str(where / "sim.nc")]  # fmt: skip
    if through:
        cmd += ["--jam-viscosity", "inf", "--max-steps", str(THROUGH_STEPS)]
    if euler:
        cmd += EULER_ARGS
    env = dict(os.environ, **ONE_THREAD, PYTHONPATH=str(ROOT / "src"))
    with open(where / "run.log", "a") as log:
        proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        _, status, usage = os.wait4(proc.pid, 0)
    cpu = usage.ru_utime + usage.ru_stime
    spent = where / "cpu.json"  # CPU s of every invocation (a killed run resumes from its checkpoint)
    history = json.loads(spent.read_text()) if spent.exists() else []
    spent.write_text(json.dumps(history + [cpu]))
    return dict(exit=os.waitstatus_to_exitcode(status), cpu=sum(history) + cpu)


def ours_series(where: Path) -> dict:
    """Our time series from sim.nc, or from the checkpoint of a run stopped before its end; the
    track ends at the run's final (or checkpointed) time and strain, past the last sample."""
    import xarray as xr

    done = (where / "sim.nc").exists()
    with xr.open_dataset(where / ("sim.nc" if done else "checkpoint.nc")) as ds:
        out = dict(time=ds["time"].values, strain=ds["strain"].values, overlap=ds["max_overlap"].values,
                   kn=ds["kn"].values, attrs=dict(ds.attrs))  # fmt: skip
    a = out["attrs"]
    end = (a["final_time"], a["final_strain"]) if done else (a["ckpt_time"], a["ckpt_strain"])
    if not done:
        a["stop_reason"] = f"stopped by the driver at step {int(a['ckpt_steps'])} (checkpoint)"
    out["kt"] = out["kn"] * float(
        json.loads(a["ckpt_params"])["model"]["kt_ratio"] if not done else a["kt"] / a["kn"]
    )
    out["track_time"], out["track_strain"] = np.r_[out["time"], end[0]], np.r_[out["strain"], end[1]]
    return out


# ---------------------------------------------------------------------------------------- statistics
def jam_windows(t, s, sigma: float) -> list[float]:
    """Strains at which our jam rule fires: windows of JAM_TIME in which the strain advanced less
    than JAM_TIME sigma / JAM_VISCOSITY; one entry per separate jam (the strain where it starts).
    Between two records the strain is interpolated linearly in time (a lower bound on a stall)."""
    t, s = np.asarray(t, float), np.asarray(s, float)
    if len(t) < 2 or t[-1] - t[0] < JAM_TIME:
        return []
    grid = np.arange(t[0], t[-1] + 1e-9, JAM_TIME / 20)
    sg = np.interp(grid, t, s)
    lag = 20
    stalled = (sg[lag:] - sg[:-lag]) < JAM_TIME * sigma / JAM_VISCOSITY
    jams, inside = [], False
    for k, flag in enumerate(stalled):
        if flag and not inside:
            jams.append(float(sg[k]))
        inside = bool(flag)
    return jams


def persistent_jam(t, s, sigma: float) -> bool:
    """Whether the track ends in a stall of at least PERSISTENT_JAM_WINDOWS jam windows (the
    criterion the driver stops LF_DEM by): less strain than JAM_TIME sigma / JAM_VISCOSITY per
    window over the last PERSISTENT_JAM_WINDOWS JAM_TIME."""
    t, s = np.asarray(t, float), np.asarray(s, float)
    span = PERSISTENT_JAM_WINDOWS * JAM_TIME
    if t[-1] - t[0] < span:
        return False
    return bool(s[-1] - np.interp(t[-1] - span, t, s) < span * sigma / JAM_VISCOSITY)


def production_viscosity(t, s, sigma: float, transient: float, block: float = 0.25):
    """eta_r = sigma <1/gammadot> over the production (strain >= transient): sigma (t1 - t0) /
    (s1 - s0), with the jackknife error over blocks of `block` strain. (nan, nan) without two
    blocks."""
    t, s = np.asarray(t, float), np.asarray(s, float)
    k = s >= transient - 1e-9
    t, s = t[k], s[k]
    if len(s) < 2 or s[-1] - s[0] < 2 * block - 1e-9:
        return float("nan"), float("nan")
    edges = np.arange(s[0], s[-1] + 1e-9, block)
    tb = np.interp(edges, s, t)
    dt, ds = np.diff(tb), np.diff(edges)
    eta = sigma * dt.sum() / ds.sum()
    m = len(dt)
    jack = np.array([sigma * (dt.sum() - dt[i]) / (ds.sum() - ds[i]) for i in range(m)])
    err = math.sqrt((m - 1) / m * np.sum((jack - jack.mean()) ** 2))
    return float(eta), float(err)


def summarise(variant: str, n: int, seed: int, sigma: float, strain: float, transient: float, where: Path,
              run: dict, through=False, kt_ratio=0.5, euler=False, disp_max=None) -> dict:  # fmt: skip
    ts = lfdem_series(where) if variant == "lfdem" else ours_series(where)
    reached = float(np.max(ts["track_strain"]))
    jams = jam_windows(ts["track_time"], ts["track_strain"], sigma)
    prod = ts["strain"] >= transient - 1e-9
    whole_max = float(np.max(ts["overlap"]))
    prod_max = float(np.max(ts["overlap"][prod])) if prod.any() else float("nan")
    eta, err = production_viscosity(ts["time"], ts["strain"], sigma, transient)
    # the way a run goes past the first adaptations: from strain 0.3 to the end of its track (a
    # jammed run's stall included), blocks of 0.05 strain
    eta_late, eta_late_err = production_viscosity(
        ts["track_time"], ts["track_strain"], sigma, LATE_STRAIN, 0.05
    )
    if variant == "lfdem":
        stop = run["stop"]
    else:
        stop = str(ts["attrs"].get("stop_reason", ""))
        if int(ts["attrs"].get("jammed", 0)):
            stop = "jammed (our rule)"
    if reached >= strain - 1e-6:
        outcome = "flowing" if not jams else f"flowing through {len(jams)} jam(s)"
    elif (
        stop.startswith("jammed")
        or "jam" in stop
        or persistent_jam(ts["track_time"], ts["track_strain"], sigma)
    ):
        outcome = "jammed"
    else:
        outcome = "not resolved"
    return dict(variant=variant, through=through, kt_ratio=kt_ratio, euler=euler, disp_max=disp_max, n=n,
                seed=seed, sigma=sigma,
                strain_target=strain,
                transient=transient, strain_reached=reached, outcome=outcome, stop=stop, jams_at_strain=jams,
                eta=eta, eta_err=err, eta_late=eta_late, eta_late_err=eta_late_err,
                largest_overlap=prod_max, largest_overlap_whole=whole_max,
                kn_end=float(ts["kn"][-1]), kt_over_kn_end=float(ts["kt"][-1] / ts["kn"][-1]),
                kn_over_sigma_end=float(ts["kn"][-1] / sigma), cpu=run["cpu"], resumes=run.get("resumes", []),
                load=os.getloadavg())  # fmt: skip


def cmd_run(args) -> int:
    out = args.out
    dat, conf = prepare_start(out, args.n, args.seed)
    if args.variant != "lfdem" and (args.disp_max is not None or args.resume):
        raise SystemExit("--disp-max and --resume are LF_DEM's; ours take --euler and resume by themselves")
    name = case_name(
        args.variant, args.n, args.seed, args.sigma, args.through, args.kt_ratio, args.euler, args.disp_max
    )
    where = out / "runs" / name
    if args.summarise_only:
        spent, prog = where / "cpu.json", progress_records(where)
        run = json.loads((where / "run.json").read_text()) if (where / "run.json").exists() else {}
        if spent.exists():
            run.setdefault("cpu", sum(json.loads(spent.read_text())))
        run.setdefault("cpu", prog[-1][2] if prog else float("nan"))
        run.setdefault("stop", "stopped from outside (no run.json)")
    elif args.variant == "lfdem":
        if not args.lfdem or not Path(args.lfdem).exists():
            print("no LF_DEM binary (--lfdem or $FORCESPACE_LFDEM): skipped")
            return 0
        go = resume_lfdem if args.resume else run_lfdem
        start = () if args.resume else (dat,)
        run = go(Path(args.lfdem), where, *start, args.sigma, args.strain, args.max_cpu, args.disp_max)
        (where / "run.json").write_text(json.dumps(run))
    else:
        run = run_ours(
            args.variant,
            where,
            conf,
            args.sigma,
            args.n,
            args.strain,
            args.transient,
            args.through,
            args.kt_ratio,
            args.euler,
        )
        if run["exit"] not in (0,):
            print(f"simulate exit {run['exit']}, see {where / 'run.log'}")
            if not (where / "sim.nc").exists() and not (where / "checkpoint.nc").exists():
                return 1
    row = summarise(args.variant, args.n, args.seed, args.sigma, args.strain, args.transient, where, run,
                    args.through, args.kt_ratio, args.euler, args.disp_max)  # fmt: skip
    (out / "rows").mkdir(parents=True, exist_ok=True)
    (out / "rows" / f"{name}.json").write_text(json.dumps(row, indent=1))
    print(table([row]))
    return 0


# ---------------------------------------------------------------------------------------- table
def fmt(x, spec=".3g"):
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def table(rows) -> str:
    lines = [
        "| N | seed | sigma/sigma0 | variant | strain reached | outcome | eta_r (production) "
        "| eta_r (strain 0.3 to end) "
        "| largest overlap / a (production; whole run) | kn/sigma at end (F0/(a sigma0)) | kt/kn | CPU s |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    order = {v: i for i, v in enumerate(VARIANTS)}
    for r in sorted(
        rows,
        key=lambda r: (
            r["n"],
            r["seed"],
            r["sigma"],
            order[r["variant"]],
            r.get("through", 0),
            r.get("kt_ratio", 0.5),
        ),
    ):
        label = table_label(r)
        eta = f"{fmt(r['eta'])} ± {fmt(r['eta_err'], '.2g')}" if math.isfinite(r["eta"]) else "-"
        e, de = r.get("eta_late", float("nan")), r.get("eta_late_err", float("nan"))
        late = f"{fmt(e)} ± {fmt(de, '.2g')}" if math.isfinite(e) else "-"
        lines.append(
            f"| {r['n']} | {r['seed']} | {r['sigma']:g} | {label} | {r['strain_reached']:.2f} "
            f"| {r['outcome']} | {eta} | {late} "
            f"| {fmt(r['largest_overlap'], '.4f')}; {fmt(r['largest_overlap_whole'], '.4f')} "
            f"| {fmt(r['kn_over_sigma_end'])} | {fmt(r['kt_over_kn_end'], '.2f')} | {r['cpu']:.0f} |"
        )
    return "\n".join(lines)


def figure(rows, path: Path, out: Path) -> None:
    """Strain against time from the same start at the two stresses of the paper's Fig. 3 (seed 1,
    N = 500; the slope of the jam threshold, gammadot = sigma / 1e5, drawn), and the largest
    overlap of every run against sigma."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    # past the persistent-jam stops of the runs at sigma = 20 (t = 1010-1130)
    SHOWN_TIME = 12 * JAM_TIME
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8), constrained_layout=True)
    styles = {"lfdem": ("k", "-"), "ours-lfdem": ("C1", "-"), "ours-tuned": ("C2", "-")}
    for ax, sigma in zip(axes[:2], (20.0, 100.0), strict=True):
        top = 0.3
        for r in rows:
            if r["sigma"] != sigma or r["n"] != 500 or r["seed"] != 1:
                continue
            name = case_name(r["variant"], 500, 1, sigma, r.get("through"), r.get("kt_ratio", 0.5),
                             r.get("euler"), r.get("disp_max"))  # fmt: skip
            where = out / "runs" / name
            ts = lfdem_series(where) if r["variant"] == "lfdem" else ours_series(where)
            color, ls = styles[r["variant"]]
            ls = ":" if r.get("euler") else "--" if r.get("kt_ratio", 0.5) != 0.5 else ls
            ls = "-." if r.get("disp_max") else ls
            label = table_label(r)
            t, g = ts["track_time"], ts["track_strain"]
            k = t > 0
            shown = t <= (SHOWN_TIME if sigma <= 20 else JAM_TIME)
            top = max(top, float(g[shown].max()) if shown.any() else 0.0)
            ax.plot(t[k], g[k], color=color, ls=ls, lw=1.6 if r["variant"] == "lfdem" else 1.0, label=label)
        # the jam stop's threshold as a slope: a run slower than this over 100 1/gammadot0 is jammed
        t0 = np.array([0.0, SHOWN_TIME if sigma <= 20 else JAM_TIME])
        ax.plot(
            t0, 0.05 + t0 * sigma / JAM_VISCOSITY, color="r", lw=1.5, label="gammadot = sigma / 1e5 (jam)"
        )
        ax.set_xlim(0, t0[-1])
        ax.set_ylim(0, 1.8 * top)  # the legend above the tracks
        ax.set_xlabel("time (1/gammadot0)")
        ax.set_ylabel("strain")
        ax.set_title(f"phi = {PHI:g}, sigma/sigma0 = {sigma:g}, N = 500, seed 1", fontsize=9)
        ax.legend(fontsize=5, loc="upper left")
    ax = axes[2]
    markers = {"lfdem": "s", "ours-lfdem": "o", "ours-tuned": "^"}
    for r in rows:
        if r["outcome"].startswith("running") and r["strain_reached"] < 0.25:
            continue  # just started: its overlaps are the start's
        color = styles[r["variant"]][0]
        ax.plot(r["sigma"] * (1 + 0.05 * VARIANTS.index(r["variant"])), r["largest_overlap_whole"],
                marker=markers[r["variant"]], color=color, ls="none",
                fillstyle="full" if r["n"] == 500 else "none")  # fmt: skip
    for v in VARIANTS:
        ax.plot([], [], marker=markers[v], color=styles[v][0], ls="none", label=LABELS[v])
    ax.plot([], [], marker="o", color="0.4", ls="none", label="N = 500 (filled), 2000 (open)")
    ax.axhline(OVERLAP_TARGET, color="0.5", lw=0.8, ls=":", label="the paper's 3 % (target)")
    ax.set_xscale("log")
    ax.set_xlabel("sigma / sigma0")
    ax.set_ylabel("largest overlap / a (whole run)")
    low, high = ax.get_ylim()
    ax.set_ylim(low, high + 0.3 * (high - low))  # the legend above the points
    ax.legend(fontsize=6, loc="upper right")
    fig.savefig(path, dpi=130)


def table_label(r) -> str:
    label = LABELS[r["variant"]] + (", no jam stop" if r.get("through") else "")
    label += f", kt = {r['kt_ratio']:g} kn" if r.get("kt_ratio", 0.5) != 0.5 else ""
    label += f", disp_max {r['disp_max']:g}" if r.get("disp_max") is not None else ""
    return label + (", LF_DEM's stepping" if r.get("euler") else "")


NAME = re.compile(
    r"^(lfdem|ours-lfdem|ours-tuned)(\+through)?(?:\+kt([\d.]+))?(\+euler)?(?:\+dm([\d.e+-]+))?"
    r"_N(\d+)_seed(\d+)_sigma([\d.]+)$"
)


def running_row(where: Path, strain=3.0, transient=1.0) -> dict | None:
    """The row of a run still going (no row file yet), from what it has written so far: outcome
    `running` unless it already meets the persistent-jam criterion."""
    m = NAME.match(where.name)
    if not m:
        return None
    variant, through, kt, euler, dm, n, seed, sigma = m.groups()
    if variant == "lfdem":
        prog = progress_records(where)
        run = dict(stop="running", cpu=prog[-1][2] if prog else 0.0)
    else:
        if not (where / "checkpoint.nc").exists():
            return None
        spent = where / "cpu.json"
        run = dict(stop="running", cpu=sum(json.loads(spent.read_text())) if spent.exists() else float("nan"))
    try:
        row = summarise(variant, int(n), int(seed), float(sigma), strain, transient, where, run,
                        bool(through), float(kt or 0.5), bool(euler), float(dm) if dm else None)  # fmt: skip
    except (OSError, ValueError, StopIteration):
        return None
    if row["outcome"] == "not resolved":
        jams = row["jams_at_strain"]
        through = (
            f", through {len(jams)} jam(s) at strain {', '.join(f'{g:.2f}' for g in jams)}" if jams else ""
        )
        row["outcome"] = f"running (at strain {row['strain_reached']:.2f}{through})"
    return row


def refresh(path: Path) -> None:
    """Recompute a stored row from its run's outputs (the statistics of this version of the
    driver); a row with a `note` keeps its outcome (set by hand, the note says why)."""
    r = json.loads(path.read_text())
    where = path.parent.parent / "runs" / path.stem
    new = summarise(r["variant"], r["n"], r["seed"], r["sigma"], r["strain_target"], r["transient"], where,
                    dict(stop=r["stop"], cpu=r["cpu"]), r.get("through", False), r.get("kt_ratio", 0.5),
                    r.get("euler", False), r.get("disp_max"))  # fmt: skip
    if "note" in r:
        new.update(outcome=r["outcome"], note=r["note"])
    new["load"] = r.get("load")
    path.write_text(json.dumps(new, indent=1))


def cmd_table(args) -> int:
    if args.refresh:
        for path in sorted((args.out / "rows").glob("*.json")):
            refresh(path)
    rows = [json.loads(p.read_text()) for p in sorted((args.out / "rows").glob("*.json"))]
    done = {p.stem for p in (args.out / "rows").glob("*.json")}
    for where in sorted((args.out / "runs").glob("*")):
        if where.name not in done and (row := running_row(where)) is not None:
            rows.append(row)
    text = table(rows)
    print(text)
    if args.md:
        Path(args.md).write_text(text + "\n")
    if args.png and rows:
        figure(rows, Path(args.png), args.out)
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="what", required=True)
    run = sub.add_parser("run", help="one case")
    run.add_argument("--variant", choices=VARIANTS, required=True)
    run.add_argument("--n", type=int, default=500)
    run.add_argument("--seed", type=int, default=1)
    run.add_argument("--sigma", type=float, required=True)
    run.add_argument("--strain", type=float, default=3.0)
    run.add_argument("--transient", type=float, default=1.0)
    run.add_argument("--summarise-only", action="store_true", help="the row of a run's outputs, no run")
    run.add_argument("--through", action="store_true", help="ours: no jam stop (runs on, as LF_DEM)")
    run.add_argument("--euler", action="store_true", help="ours: LF_DEM's stepping (Euler, disp_max 1e-3)")
    run.add_argument("--kt-ratio", type=float, default=0.5, help="ours: kt / kn (the paper's 0.5)")
    run.add_argument("--lfdem", default=os.environ.get("FORCESPACE_LFDEM"), help="LF_DEM binary")
    run.add_argument("--max-cpu", type=float, default=3000.0, help="LF_DEM's CPU budget (s)")
    run.add_argument("--disp-max", type=float, default=None, help="LF_DEM's disp_max (the sample's: 1e-3)")
    run.add_argument(
        "--resume", action="store_true", help="LF_DEM: continue a stopped run from its checkpoint"
    )
    tab = sub.add_parser("table", help="the table of the stored rows")
    tab.add_argument("--md", default=None)
    tab.add_argument("--png", default=None)
    tab.add_argument(
        "--refresh", action="store_true", help="recompute the stored rows from the runs' outputs"
    )
    for p in (run, tab):
        p.add_argument(
            "--out", type=Path, default=Path(os.environ.get("FORCESPACE_JAM_OUT", "/tmp/jam_protocol"))
        )
    args = ap.parse_args(argv)
    return cmd_run(args) if args.what == "run" else cmd_table(args)


if __name__ == "__main__":
    t0 = time.time()
    sys.exit(main())
