"""Contact model at phi = 0.80: which stiffness lets the paper's flowing branch flow.

For each contact stiffness (scaled with the stress, kn = kn_per_sigma sigma/sigma0, or fixed kn in
F0/a) and each imposed stress: one stress-controlled run (N = 500, seed 1, kt = 0.5 kn, mu = 1,
the overlap guard `max_overlap` raised so that soft contacts can show whether they flow), reported as
flowing, jammed (shear rate collapsed) or stopped on the overlap guard, with the largest and the mean
overlap, the frictional contact number Z_f = 2 N_contacts / N (snapshots after the transient), eta_r
with its block error (forcespace.rheology.flowcurve) and the CPU cost per strain.

Runs go one at a time in this process. A run that stops on the overlap guard raises before writing
its sim.nc; its time series up to the last checkpoint (every `--checkpoint-minutes`) are reported
instead. Each run's row is kept in OUT/rows.json, so an interrupted study continues where it stopped.

    .venv/bin/python benchmarks/contact_model.py [--quick] [--out /tmp/contact_study]
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
import time
from pathlib import Path

import numpy as np

from forcespace.rheology.flowcurve import state_point_averages
from forcespace.simulate.dataset import (
    read_sim,
    read_timeseries,
    snapshot,
)
from forcespace.simulate.params import (
    IntegratorParameters,
    ModelParameters,
    RunParameters,
    kn_of,
)
from forcespace.simulate.run import SimulationError, simulate

ROOT = Path(__file__).resolve().parents[1]


#: (label, contact_stiffness, value): kn_per_sigma for scaled, kn (F0/a) for fixed
SETTINGS = [
    ("scaled 200", "scaled", 200.0),
    ("scaled 50", "scaled", 50.0),
    ("scaled 20", "scaled", 20.0),
    ("fixed 1e3", "fixed", 1e3),
    ("fixed 1e4", "fixed", 1e4),
]
SIGMAS = [10.0, 20.0, 5.0, 2.0]  # the DST side first: there the models differ


def model_for(mode: str, value: float) -> ModelParameters:
    if mode == "scaled":
        return ModelParameters(contact_stiffness="scaled", kn_per_sigma=value, kt_ratio=0.5, mu=1.0)
    return ModelParameters(contact_stiffness="fixed", kn=value, kt_ratio=0.5, mu=1.0)


def frictional_contact_number(path, transient: float) -> tuple[float, float, int]:
    """Mean and standard error of Z_f = 2 (pairs in contact) / N over the snapshots after the transient."""
    ds = read_sim(path)
    n = int(ds.attrs["N"])
    z = []
    for k in range(ds.sizes["snapshot"]):
        s = snapshot(ds, k)
        if s.strain > transient:
            z.append(2.0 * np.count_nonzero(s.contact_state > 0) / n)
    if not z:
        return math.nan, math.nan, 0
    z = np.asarray(z)
    err = float(z.std(ddof=1) / math.sqrt(z.size)) if z.size > 1 else math.nan
    return float(z.mean()), err, int(z.size)


def summarise(path, sigma: float, transient: float) -> dict:
    ts = read_timeseries(path)
    strain = ts["strain"].values
    # a run that jams or stops before its transient ends is described by its second half
    transient = min(transient, 0.5 * float(strain[-1])) if strain.size else transient
    after = strain > transient
    row = {
        "window_start": transient,
        "final_strain": float(strain[-1]) if strain.size else 0.0,
        "max_overlap": float(ts["max_overlap"].values.max()) if strain.size else math.nan,
        "max_overlap_after": float(ts["max_overlap"].values[after].max()) if after.any() else math.nan,
        "mean_overlap": float(np.mean(ts["mean_overlap"].values[after])) if after.any() else math.nan,
        "frictional_fraction": math.nan,
    }
    avg = state_point_averages(ts, transient, min_blocks=2, path=path)
    gd, gd_err = avg["shear_rate"], avg["shear_rate_err"]
    row["eta_r"] = sigma / gd if gd and math.isfinite(gd) and gd > 0 else math.nan
    row["eta_r_err"] = sigma * gd_err / gd**2 if math.isfinite(row["eta_r"]) else math.nan
    row["n_blocks"] = int(avg["n_blocks"])
    row["frictional_fraction"] = float(avg["frictional_fraction"])
    row["z_f"], row["z_f_err"], row["n_snapshots"] = frictional_contact_number(path, transient)
    return row


def run_tag(label: str, sigma: float) -> str:
    return f"{label.replace(' ', '_')}_sigma{sigma:g}"


def resummarise(row: dict, out: Path, transient: float) -> dict:
    """The row's statistics again from its stored file (so a change of the summary needs no rerun)."""
    tag = run_tag(row["setting"], row["sigma"])
    source = {"sim.nc": out / f"{tag}.nc", "last checkpoint": out / f"{tag}.ckpt.nc"}.get(row.get("data"))
    if source is None or not source.exists():
        return row
    final = row.get("final_strain")
    row = row | summarise(source, row["sigma"], transient)
    if row["data"] == "sim.nc" and final is not None:
        row["final_strain"] = final
    return row


def run_one(out: Path, label, mode, value, sigma, args) -> dict:
    tag = run_tag(label, sigma)
    sim, ckpt, log = out / f"{tag}.nc", out / f"{tag}.ckpt.nc", out / f"{tag}.log"
    model = model_for(mode, value)
    params = RunParameters(
        phi=args.phi,
        sigma=sigma,
        n=args.n,
        strain=args.strain,
        transient_strain=args.transient,
        snapshot_interval=args.snapshot_interval,
        seed=1,
        checkpoint_minutes=args.checkpoint_minutes,
        model=model,
        max_wall_minutes=args.max_wall_minutes,
        integrator=IntegratorParameters(blowup_overlap=args.max_overlap, max_steps=args.max_steps),
    )
    cpu0 = time.process_time()
    stop, note, source = "", "", sim
    with open(log, "w", buffering=1) as progress:
        try:
            ds = simulate(
                params, out=sim, checkpoint=ckpt, progress=progress, history="benchmarks/contact_model.py"
            )
            reason = str(ds.attrs["stop_reason"])
            stop = {"strain": "flowing", "shear rate collapsed": "jammed"}.get(
                reason, f"not resolved ({reason})"
            )
            steps = int(ds.attrs["steps"])
        except SimulationError as err:
            m = re.search(r"strain ([0-9.eE+-]+): overlap ([0-9.eE+-]+) a", str(err))
            stop = f"overlap guard at strain {float(m.group(1)):.2f}" if m else f"error: {err}"
            note = str(err)
            source = ckpt if ckpt.exists() else None
            steps = -1
    cpu = time.process_time() - cpu0
    row = {
        "setting": label,
        "contact_stiffness": mode,
        "value": value,
        "sigma": sigma,
        "kn": kn_of(model, sigma),
        "state": stop,
        "note": note,
        "cpu_s": cpu,
        "steps": steps,
    }
    if source is not None and Path(source).exists():
        row |= summarise(source, sigma, args.transient)
        if source == sim:
            row["final_strain"] = float(ds.attrs["final_strain"])
        row["cpu_s_per_strain"] = cpu / row["final_strain"] if row["final_strain"] > 0 else math.nan
        row["data"] = "sim.nc" if source == sim else "last checkpoint"
    else:
        row["data"] = "none"
    return row


def fmt(x, spec=".3g"):
    return "" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def table(rows) -> str:
    head = (
        "| setting | sigma/sigma0 | kn (F0/a) | outcome | strain reached | largest overlap (a) "
        "| mean overlap (a) | Z_f | eta_r | block err | blocks | CPU s | CPU s / strain |"
    )
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        lines.append(
            f"| {r['setting']} | {r['sigma']:g} | {r['kn']:.4g} | {r['state']} "
            f"| {fmt(r.get('final_strain'), '.2f')} "
            f"| {fmt(r.get('max_overlap'), '.3f')} | {fmt(r.get('mean_overlap'), '.4f')} "
            f"| {fmt(r.get('z_f'), '.2f')} | {fmt(r.get('eta_r'), '.4g')} | {fmt(r.get('eta_r_err'), '.2g')} "
            f"| {r.get('n_blocks', '')} | {r['cpu_s']:.0f} | {fmt(r.get('cpu_s_per_strain'), '.1f')} |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="N = 150, one stress, two settings, strain 0.3")
    ap.add_argument(
        "--out", default=str(ROOT / "benchmarks/out/contact_model"), help="folder of runs and rows"
    )
    ap.add_argument("--phi", type=float, default=0.80)
    ap.add_argument("--n", type=int, default=500)
    ap.add_argument("--strain", type=float, default=3.0)
    ap.add_argument("--transient", type=float, default=1.0)
    ap.add_argument("--snapshot-interval", type=float, default=0.1)
    ap.add_argument("--max-overlap", type=float, default=0.5, help="overlap guard of the study (a)")
    ap.add_argument("--checkpoint-minutes", type=float, default=0.5)
    ap.add_argument("--max-wall-minutes", type=float, default=30.0, help="wall-time safety net per run")
    ap.add_argument(
        "--max-steps",
        type=int,
        default=40000,
        help="step budget per run: stiff contacts near jamming creep at eta_r below the jam threshold with "
        "tiny steps (a flowing run needs about 10000 steps per strain)",
    )
    ap.add_argument("--sigma", type=float, nargs="*", default=SIGMAS)
    ap.add_argument("--settings", nargs="*", default=[s[0] for s in SETTINGS], help="labels of SETTINGS")
    args = ap.parse_args(argv)
    settings = [s for s in SETTINGS if s[0] in args.settings]
    if args.quick:
        args.n, args.strain, args.transient, args.sigma = 150, 0.3, 0.1, [10.0]
        settings = [s for s in SETTINGS if s[0] in ("scaled 200", "scaled 20")]
        args.out = str(Path(args.out) / "quick")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows_path = out / "rows.json"
    rows = json.loads(rows_path.read_text()) if rows_path.exists() else []
    done = {(r["setting"], r["sigma"]) for r in rows}
    # the stiffest setting last: near jamming it creeps with tiny steps until its step budget
    todo = [(sigma, s) for s in settings for sigma in args.sigma]
    todo.sort(key=lambda x: (x[1][0] == "fixed 1e4", args.sigma.index(x[0]), settings.index(x[1])))
    for sigma, (label, mode, value) in todo:
        if (label, sigma) not in done:
            row = run_one(out, label, mode, value, sigma, args)
            rows.append(row)
            rows_path.write_text(json.dumps(rows, indent=1))
            print(table([row]).splitlines()[-1], flush=True)
    order = {s[0]: i for i, s in enumerate(SETTINGS)}
    rows.sort(key=lambda r: (order.get(r["setting"], 99), r["sigma"]))
    rows = [resummarise(r, out, args.transient) for r in rows]
    (out / "table.md").write_text(table(rows) + "\n")
    print(
        f"\nphi = {args.phi}, N = {args.n}, strain {args.strain} (transient {args.transient}), "
        f"overlap guard {args.max_overlap} a\n"
    )
    print(table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
