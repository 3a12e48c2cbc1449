"""Stress parts against LF_DEM at (phi, sigma) = (0.76, 10), N = 500.

A seed ensemble with LF_DEM's parameters (our defaults: tangential lubrication, delta = 1e-3, cutoff
0.5, lambda = 0.02, scaled repulsion, kn = 200 sigma, kt = kn / 2, mu = 1), strain 7, averaged over
strain 2-7 as the LF_DEM run it is compared with. Per run: eta_r with its block error
(forcespace.rheology.flowcurve, transient 2), our split of sigma_xy (time series: hydro, repulsive,
contact; strain averages, as LF_DEM's output rows are equally spaced in strain), LF_DEM's split
(forcespace.simulate.lfdem.stress.snapshot_lfdem_stress on every snapshot, every 0.1 strain: contact,
dashpot, hydro, repulsion), the contact number per particle 2 N_c / N and the largest overlap.
Errors per run by block averaging; the ensemble row is the mean over seeds with the standard error
of the seed-to-seed scatter. LF_DEM's numbers are printed beside them.

    .venv/bin/python benchmarks/lfdem_stress_parts.py --out /tmp/stress_parts --seeds 1 2 3 4
    .venv/bin/python benchmarks/lfdem_stress_parts.py --quick   # the LF_DEM sample's snapshots only

Runs that exist in OUT (seed{K}.nc, from `python -m forcespace simulate --phi 0.76 --sigma 10 --n
500 --strain 7 --transient-strain 2 --snapshot-interval 0.1 --seed K --out OUT/seedK.nc`) are
analysed, missing ones are run first (one at a time, about 80-100 CPU s each). --quick compares
the decomposition with LF_DEM's st_ file at the sample run's own snapshots (phi = 0.78, sigma = 2).
"""

from __future__ import annotations

import argparse
import io
import json
import math
from pathlib import Path

import numpy as np

from forcespace.rheology.averages import block_average
from forcespace.rheology.flowcurve import state_point_averages
from forcespace.simulate.dataset import read_sim, snapshot
from forcespace.simulate.lfdem.stress import LFDEM_PARTS, snapshot_lfdem_stress
from forcespace.simulate.params import ModelParameters, RunParameters, from_dict

ROOT = Path(__file__).resolve().parents[1]


#: LF_DEM 00fa7cc0 at (0.76, 10), N = 500, the sample's parameters.txt, strain 2-7
LFDEM = {
    "eta_r": (318.0, 4.0),
    "contact": 89.7,
    "hydro": 4.5,
    "repulsion": 5.5,
    "dashpot": 0.3,
    "contact_number": 2.06,
    "max_overlap": 0.0075,
}
OURS = ("hydro", "repulsive", "contact")


def run_seed(out: Path, seed: int) -> Path:
    from forcespace.simulate.run import simulate

    path = out / f"seed{seed}.nc"
    if not path.exists():
        p = RunParameters(
            phi=0.76, sigma=10.0, n=500, strain=7.0, transient_strain=2.0, snapshot_interval=0.1,
            seed=seed, max_wall_minutes=None,
        )  # fmt: skip
        simulate(p, out=path, checkpoint=out / f"ckpt{seed}.nc", resume=True, progress=io.StringIO())
    return path


def analyse(path: Path, transient: float = 2.0) -> dict:
    ds = read_sim(path)
    sigma = float(ds.attrs["sigma"])
    row = {"seed": int(ds.attrs["seed"])}
    avg = state_point_averages(ds, transient)
    g, g_err = avg["shear_rate"], avg["shear_rate_err"]  # eta_r = sigma / <gammadot>_time
    row["eta_r"] = (sigma / g, sigma / g * g_err / g)
    keep = ds["strain"].values > transient
    for part in OURS:
        a = block_average(ds[f"stress_xy_{part}"].values[keep] / sigma * 100)
        row[f"ours_{part}"] = (a.mean, a.err)
    a = block_average(ds["max_overlap"].values[keep])
    row["max_overlap"] = (a.mean, a.err, float(ds["max_overlap"].values[keep].max()))
    radius = ds["radius"].values
    model = from_dict(json.loads(ds.attrs["parameters"])).model  # the run's model, its kn from attrs
    parts = {p: [] for p in LFDEM_PARTS}
    z = []
    for k in range(ds.sizes["snapshot"]):
        s = snapshot(ds, k)
        if s.strain < transient - 1e-9:
            continue
        res = snapshot_lfdem_stress(s, radius, sigma, model, kn=float(ds.attrs["kn"]))
        for p in LFDEM_PARTS:
            parts[p].append(res["lfdem"][p][1] / sigma * 100)
        z.append(2 * int(np.sum(s.contact_state > 0)) / radius.size)
    for p in LFDEM_PARTS:
        a = block_average(np.array(parts[p]))
        row[f"lfdem_{p}"] = (a.mean, a.err)
    a = block_average(np.array(z))
    row["contact_number"] = (a.mean, a.err)
    row["snapshots"] = len(z)
    return row


def fmt(v, digits=3):
    m, e = v[0], v[1]
    return f"{m:.{digits}g} ± {e:.2g}" if math.isfinite(e) else f"{m:.{digits}g}"


def table(rows: list[dict]) -> str:
    cols = ["eta_r"] + [f"lfdem_{p}" for p in LFDEM_PARTS] + [f"ours_{p}" for p in OURS]
    cols += ["contact_number", "max_overlap"]
    head = (
        "| run | eta_r | contact % | dashpot % | hydro % | repulsion % | ours: hydro % | repulsive % "
        "| contact % | 2 N_c / N | largest overlap (a) |"
    )
    lines = [head, "|" + "---|" * (len(cols) + 1)]
    for r in rows:
        lines.append(f"| seed {r['seed']} | " + " | ".join(fmt(r[c]) for c in cols) + " |")
    if len(rows) > 1:
        ens = []
        for c in cols:
            vals = np.array([r[c][0] for r in rows])
            ens.append(fmt((vals.mean(), vals.std(ddof=1) / math.sqrt(len(vals)))))
        lines.append(f"| mean of {len(rows)} seeds | " + " | ".join(ens) + " |")
    lf = LFDEM
    lines.append(
        f"| LF_DEM (1 run) | {lf['eta_r'][0]:g} ± {lf['eta_r'][1]:g} | {lf['contact']} | {lf['dashpot']} | "
        f"{lf['hydro']} | {lf['repulsion']} | | | | {lf['contact_number']} | {lf['max_overlap']} |"
    )
    return "\n".join(lines)


def quick() -> str:
    from _sample import RUN_FILES

    from forcespace.simulate.lfdem.importer import import_lfdem

    ds = import_lfdem(RUN_FILES["data"], RUN_FILES["par"], RUN_FILES["int"], st=RUN_FILES["st"])
    strain = ds["strain"].values
    lines = [
        "| strain | part | ours (LF_DEM's split) | LF_DEM st_ | ours (our split) |",
        "|---|---|---|---|---|",
    ]
    names = {"contact": "contact", "hydro": "hydro", "repulsion": "repulsive"}
    for k in range(ds.sizes["snapshot"]):
        s = snapshot(ds, k)
        row = int(np.argmin(np.abs(strain - s.strain)))
        res = snapshot_lfdem_stress(s, ds["radius"].values, 2.0, ModelParameters(rotation_stresslet="YM"))
        for p in LFDEM_PARTS:
            ours = res["ours"][names[p]][1] if p in names else math.nan
            ref = ds[f"lfdem_stress_{p}"].values[row][1]
            lines.append(f"| {s.strain:.2f} | {p} | {res['lfdem'][p][1]:.4f} | {ref:.4f} | {ours:.4f} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "out" / "lfdem_stress_parts")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4])
    ap.add_argument("--quick", action="store_true", help="the LF_DEM sample's snapshots only")
    args = ap.parse_args(argv)
    if args.quick:
        print(quick())
        return 0
    args.out.mkdir(parents=True, exist_ok=True)
    rows = [analyse(run_seed(args.out, seed)) for seed in args.seeds]
    print(table(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
