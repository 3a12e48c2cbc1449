"""The finite-size, seed and start study (docs/finite_size.md): phi 0.79 and 0.80
with the tuned contact rule at N = 500, 1000 and 2000.

    python sweeps/finite_size.py --root STUDY [--commit HEAD] [--groups N500 ...] [--jobs 2]
    python sweeps/finite_size.py --root STUDY --large-start random    # N = 1000 and 2000
    python sweeps/finite_size.py --root STUDY --table docs/finite_size_study.md

The workflow has one N, seed and start per config, so each group (N, seed, start) is a Snakemake run
of its own, in its own git worktree ROOT/GROUP of one commit, with the config layer
ROOT/GROUP/study.yaml, up to results/rheology/flowcurve.nc. Every run checkpoints
(simulate.checkpoint_minutes), so the same command after a stop resumes the study: finished runs are
kept and stopped ones continue from their checkpoints. `--jobs` groups run at once, one core each
(a step-up chain is serial anyway). `--table` reads what the groups have finished so far and writes
the table and the figure (PNG beside it); it runs nothing.

The grid, N = 500: phi 0.79 and 0.80 x sigma 2, 5, 10, 20, 50, 100, seeds 1-3,
strain 5, at 0.80 both starts; N = 1000: phi 0.80, the same stresses, seeds 1-2, strain 3; N = 2000:
phi 0.80 x sigma 5, 20, 100 (and 2, a step-up chain's base), seeds 1-2, strain 3; the large N with
the start that the N = 500 rows favour (`--large-start`, required for those groups). Transient
strain 1 (the tuned rule adapts kn in it), samples every 0.01 strain, snapshots every 0.5.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import xarray as xr
import yaml

from forcespace.cost import job_cpu
from forcespace.rheology.averages import sample_weights
from forcespace.rheology.dataset import build_flowcurve_dataset
from forcespace.rheology.pdf import weighted_moments

ROOT = Path(__file__).resolve().parent.parent
STRESSES = [2, 5, 10, 20, 50, 100]


def groups(large_start: str | None) -> dict[str, dict]:
    """Every group's config layer, by name."""
    out = {}
    for seed in (1, 2, 3):
        out[f"N500_seed{seed}_random"] = dict(n=500, seed=seed, start="random", phi=[0.79, 0.8], strain=5.0)
        out[f"N500_seed{seed}_step_up"] = dict(n=500, seed=seed, start="step_up", phi=[0.8], strain=5.0)
    if large_start:
        for seed in (1, 2):
            out[f"N1000_seed{seed}_{large_start}"] = dict(
                n=1000, seed=seed, start=large_start, phi=[0.8], strain=3.0
            )
            # a step-up chain needs its flowing base, sigma 2 (cheap beside the rest)
            sigma = [5, 20, 100] if large_start == "random" else [2, 5, 20, 100]
            out[f"N2000_seed{seed}_{large_start}"] = dict(
                n=2000, seed=seed, start=large_start, phi=[0.8], strain=3.0, sigma=sigma
            )
    return out


def layer(g: dict) -> dict:
    """The group's config layer over config.yaml."""
    sigma = g.get("sigma", STRESSES)
    return {
        "simulate": {
            "phi": g["phi"],
            "sigma": sigma,
            "n_particles": g["n"],
            "seed": g["seed"],
            "start": g["start"],
            "strain": g["strain"],
            "transient_strain": 1.0,
            "sample_interval": 0.01,
            "snapshot_interval": 0.5,
            "contact_stiffness": "tuned",
            "max_wall_minutes": 900,
            "checkpoint_minutes": 3,
        },
        "rheology": {"transient_strain": 1.0},
        # the MD stage is not run; its potentials must lie on the grid (the group's own stresses)
        "md": {"potentials": [{"phi": 0.8, "sigma": min(sigma)}]},
    }


def run_group(root: Path, commit: str, name: str, g: dict, dry_run: bool = False) -> int:
    tree = root / name
    if not tree.exists():
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), commit], check=True)
        (tree / ".venv").symlink_to(ROOT / ".venv")
    (tree / "study.yaml").write_text(yaml.safe_dump(layer(g), sort_keys=False))
    cmd = [
        str(ROOT / ".venv" / "bin" / "snakemake"), "--cores", "1", "--configfile", "study.yaml",
        "--rerun-incomplete", "--keep-going", "results/rheology/flowcurve.nc",
    ] + (["-n"] if dry_run else [])  # fmt: skip
    # the worktree's own package: the shared .venv's editable install points at the checkout
    env = dict(os.environ, PYTHONPATH=str(tree / "src"))
    with open(tree / "study.log", "a") as log:
        print(f"{name}: {' '.join(cmd)} (in {tree}, PYTHONPATH {tree / 'src'})", flush=True)
        return subprocess.run(cmd, cwd=tree, env=env, stdout=log, stderr=subprocess.STDOUT).returncode


def rate_spread(sim: Path, transient: float) -> float:
    """std/mean of the shear rate over the production samples, time-weighted as the workflow's
    averages and PDFs weight it (forcespace.rheology.averages.sample_weights)."""
    with xr.open_dataset(sim) as ds:
        s, t, g = ds["strain"].values, ds["time"].values, ds["shear_rate"].values
    k = s >= transient
    if k.sum() < 3:
        return float("nan")
    mean, std, _, _ = weighted_moments(g[k], sample_weights(s[k], t[k], g[k])[0])
    return std / mean


def rows(root: Path) -> list[dict]:
    """One row per finished run of every group."""
    out = []
    for tree in sorted(p for p in root.iterdir() if (p / "study.yaml").exists()):
        cfg = yaml.safe_load((tree / "study.yaml").read_text())["simulate"]
        for sim in sorted((tree / "results" / "sim").glob("*.nc")):
            with xr.open_dataset(sim) as ds:
                a = ds.attrs
                row = dict(
                    group=tree.name, N=int(a["N"]), phi=round(float(a["phi"]), 6),
                    sigma=round(float(a["sigma"]), 6),
                    seed=int(a["seed"]), start=cfg["start"], jammed=int(a["jammed"]),
                    truncated=int(a["truncated"]), end=float(a["final_strain"]), kn=float(a["kn"]),
                    largest_overlap=float(a.get("production_max_overlap", np.nan))
                    / float(a.get("model_overlap_target", np.nan)),
                    cpu=job_cpu(tree / "results" / "benchmarks" / "simulate" / sim.with_suffix(".tsv").name),
                )  # fmt: skip
            row["rate_std_mean"] = rate_spread(sim, cfg["transient_strain"]) if not row["jammed"] else np.nan
            if not row["jammed"]:  # the flowcurve stage's own average, run by run, as runs finish
                fc = build_flowcurve_dataset([sim], cfg["transient_strain"])
                row["eta_r"], row["eta_r_err"] = float(fc["viscosity"][0]), float(fc["viscosity_err"][0])
            out.append(row)
    return out


def wilson(k: int, n: int, z: float = 1.0) -> tuple[float, float, float]:
    """k of n seeds jammed: the fraction and its Wilson score interval (z = 1: 68 %), which stays
    inside [0, 1] and is not empty at k = 0 or n."""
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return p, centre - half, centre + half


def mean_eta(flow: list[dict]) -> tuple[float, float]:
    """Mean eta_r of the flowing runs and its standard error: between seeds where two or more
    flow, else the one run's block error."""
    eta = np.array([r["eta_r"] for r in flow])
    if eta.size == 0:
        return np.nan, np.nan
    if eta.size == 1:
        return float(eta[0]), float(flow[0]["eta_r_err"])
    return float(eta.mean()), float(eta.std(ddof=1) / np.sqrt(eta.size))


def table(root: Path, out: Path) -> None:
    """Per (N, phi, sigma, start): seeds jammed / run, strain to jam, eta_r of the flowing runs with
    the rate's std/mean, the production kn and largest overlap; a markdown file and a PNG."""
    import matplotlib.pyplot as plt

    runs = rows(root)
    keys = sorted({(r["N"], r["phi"], r["sigma"], r["start"]) for r in runs})
    lines = [
        "| N | phi | sigma/sigma0 | start | jammed / run | strain to jam | eta_r of flowing runs "
        "| rate std/mean | kn (F0/a) | largest overlap / target |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    summary = []
    for n, phi, sigma, start in keys:
        rs = [r for r in runs if (r["N"], r["phi"], r["sigma"], r["start"]) == (n, phi, sigma, start)]
        jam = [r for r in rs if r["jammed"]]
        flow = [r for r in rs if not r["jammed"] and np.isfinite(r.get("eta_r", np.nan))]
        eta = ", ".join(f"{r['eta_r']:.0f} ± {r['eta_r_err']:.0f}" for r in flow) or "-"
        to_jam = ", ".join(f"{r['end']:.2f}" for r in jam) or "-"
        flows_to = [f"> {r['end']:.2f}" for r in rs if not r["jammed"]]

        def joined(fmt, values):
            return ", ".join(fmt.format(v) for v in values) or "-"

        ended = (to_jam if jam else "") + (f" ({', '.join(flows_to)})" if flows_to else "")
        lines.append(
            f"| {n} | {phi:g} | {sigma:g} | {start} | {len(jam)} / {len(rs)} | {ended} | {eta} "
            f"| {joined('{:.2f}', [r['rate_std_mean'] for r in rs if not r['jammed']])} "
            f"| {joined('{:.0f}', [r['kn'] for r in rs])} "
            f"| {joined('{:.2f}', [r['largest_overlap'] for r in rs])} |"
        )
        summary.append((n, phi, sigma, start, len(jam), len(rs), flow))
    lines += [
        "",
        "Cost (CPU seconds of the simulate jobs, snakemake's benchmark files; a job resumed from a",
        "checkpoint counts its last part only; the machine was shared, load 3-13):",
        "",
        "| N | start | runs | strain run | CPU s | CPU s per strain |",
        "|---|---|---|---|---|---|",
    ]
    for n, start in sorted({(r["N"], r["start"]) for r in runs}):
        rs = [r for r in runs if (r["N"], r["start"]) == (n, start) and np.isfinite(r["cpu"])]
        strain, cpu = sum(r["end"] for r in rs), sum(r["cpu"] for r in rs)
        per = cpu / max(strain, 1e-9)
        lines.append(f"| {n} | {start} | {len(rs)} | {strain:.1f} | {cpu:.0f} | {per:.0f} |")
    out.write_text("\n".join(lines) + "\n")
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.6))
    for n, phi, start in sorted({(s[0], s[1], s[3]) for s in summary}):
        pts = [s for s in summary if (s[0], s[1], s[3]) == (n, phi, start)]
        sig = [s[2] for s in pts]
        label = f"N = {n}, phi {phi:g}, {start}"
        frac = np.array([wilson(s[4], s[5]) for s in pts])  # (fraction, low, high)
        ax1.errorbar(sig, frac[:, 0], yerr=[frac[:, 0] - frac[:, 1], frac[:, 2] - frac[:, 0]], fmt="o-",
                     capsize=2, label=label)  # fmt: skip
        eta = np.array([mean_eta(s[6]) for s in pts])
        ax2.errorbar(sig, eta[:, 0], yerr=eta[:, 1], fmt="o-", capsize=2, label=label)
    ax1.set(xscale="log", xlabel="sigma/sigma0", ylabel="fraction of seeds jammed (68 % Wilson)",
            ylim=(-0.05, 1.05))  # fmt: skip
    ax2.set(xscale="log", xlabel="sigma/sigma0", ylabel="eta_r of flowing runs (mean over seeds)")
    if any(s[6] for s in summary):
        ax2.set_yscale("log")
    ax1.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out.with_suffix(".png"), dpi=120)
    print(f"wrote {out} and {out.with_suffix('.png')} ({len(runs)} runs)")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--root", type=Path, required=True, help="folder of the groups' worktrees (outside the checkout)"
    )
    ap.add_argument("--commit", default="HEAD", help="the commit every group runs (a new group only)")
    ap.add_argument("--groups", nargs="+", default=None, help="group names or prefixes (default: all)")
    ap.add_argument("--large-start", choices=["random", "step_up"], default=None)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--dry-run", action="store_true", help="snakemake -n in every group")
    ap.add_argument("--table", type=Path, default=None, help="write the table of the finished runs and stop")
    args = ap.parse_args(argv)
    if args.table:
        table(args.root, args.table)
        return 0
    if args.root.resolve().is_relative_to(ROOT):
        ap.error(f"--root {args.root} lies inside the checkout {ROOT}")
    args.root.mkdir(parents=True, exist_ok=True)
    commit = subprocess.run(
        ["git", "-C", str(ROOT), "rev-parse", args.commit], check=True, capture_output=True, text=True
    ).stdout.strip()
    todo = {
        k: g
        for k, g in groups(args.large_start).items()
        if not args.groups or k.startswith(tuple(args.groups))
    }
    with ThreadPoolExecutor(args.jobs) as pool:
        codes = dict(
            zip(
                todo,
                pool.map(lambda k: run_group(args.root, commit, k, todo[k], args.dry_run), todo),
                strict=True,
            )
        )
    for k, c in codes.items():
        print(f"{k}: snakemake exit {c}")
    return int(any(codes.values()))


if __name__ == "__main__":
    sys.exit(main())
