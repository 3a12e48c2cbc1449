"""The time step near jamming, judged by its long-run bias: paired runs at the default step and a
smaller one, seed by seed (benchmarks/README.md "Long-run step bias near jamming").

    python benchmarks/step_bias.py run --phi 0.8 --sigma 5 --seed K --tau-fraction F [--rows DIR]
    python benchmarks/step_bias.py queue [--states 0.79:10 0.8:5] [--seeds 1-8] [--rows DIR]
    python benchmarks/step_bias.py table [--rows DIR] [--md FILE]

A local step error (benchmarks/README.md "Step error": -1.3 +- 0.7 % at the default step) says
nothing of what a long run near jamming does with it: a step that lets contacts overshoot can move
the run along another branch of its intermittent jams. So each pair is two runs of one seeded
random start that differ only in `--tau-fraction` (the explicit normal springs' bound,
dt <= tau_fraction tau_n; the ab2 default is 0.5), and the bias is the mean over seeds of the
paired ratio eta_r(default) / eta_r(small) - 1, with the standard error of that mean over seeds.

Protocol: the study's (sweeps/paper.yaml) N = 2000, mu = 1, kt = 0.5 kn, with kn fixed at the
study's own tuned kn of the state (the seed-1 store's segment 0, `kn` / sigma as --kn-per-sigma),
so that the two steps share one stiffness, and every later pair at the state the kn of its first
rows (a retuned study must not give the seeds different stiffnesses); strain 4, transient 1,
eta_r = sigma / <gammadot>_t over strain 1-4 with its error from blocks of 0.5 strain (6 blocks).
Random starts (the issue's trial), not step-up: the pairing needs one start per seed that both
steps share.

Each run's row is DIR/rows/phi{phi}_sigma{sigma}_seed{K}_tau{F}.json (default DIR
studies/step_bias, committed: a row is all that is kept of a run); `queue` runs the missing rows
pair by pair, so that a stop leaves whole pairs; `table` prints the runs and the paired bias.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import xarray as xr

from forcespace.store.packing import packed_files, unpacked

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
ROWS = ROOT / "studies" / "step_bias" / "rows"
STORE = ROOT / "studies" / "paper" / "seed1" / "files" / "sim" / "seg0"
N, STRAIN, TRANSIENT, BLOCK = 2000, 4.0, 1.0, 0.5
DEFAULT, SMALL = 0.5, 0.25  # ab2's tau_fraction and the smaller step of the issue's trial


def study_kn_per_sigma(phi: float, sigma: float) -> float:
    """The study's tuned kn / sigma at (phi, sigma): its seed-1 segment 0 in the store."""
    target = STORE / f"phi{phi:g}_sigma{sigma:g}.nc"
    if not packed_files(target)[0].is_file():
        raise SystemExit(f"{target}: no stored run of the study at phi {phi:g}, sigma {sigma:g}")
    ds, _ = unpacked(target)
    return float(ds.attrs["kn"]) / sigma


def state_kn_per_sigma(rows: Path, phi: float, sigma: float) -> float:
    """kn / sigma of the state's rows so far (one for all of them), else the study's."""
    held = {r["kn_per_sigma"] for r in read_rows(rows) if (r["phi"], r["sigma"]) == (phi, sigma)}
    if len(held) > 1:
        raise SystemExit(
            f"{rows}: the rows at phi {phi:g}, sigma {sigma:g} differ in kn_per_sigma: {sorted(held)}"
        )
    return held.pop() if held else study_kn_per_sigma(phi, sigma)


def row_path(rows: Path, phi, sigma, seed, fraction) -> Path:
    return rows / f"phi{phi:g}_sigma{sigma:g}_seed{seed}_tau{fraction:g}.json"


def block_viscosity(path: Path, sigma: float) -> dict:
    """eta_r = sigma / <gammadot>_t over strain TRANSIENT-STRAIN, and its standard error from blocks of
    BLOCK strain (each block's sigma * time / strain, the same time average)."""
    with xr.open_dataset(path) as ds:
        strain, t = ds["strain"].values, ds["time"].values
        attrs = dict(ds.attrs)
    keep = strain >= TRANSIENT - 1e-9
    strain, t = strain[keep], t[keep]
    summary = dict(
        jammed=int(attrs["jammed"]), final_strain=float(attrs["final_strain"]), steps=int(attrs["steps"]),
        production_max_overlap=float(attrs.get("production_max_overlap", math.nan)),
    )  # fmt: skip
    if len(strain) < 2:  # jammed in the transient: no production
        return dict(eta_r=math.nan, eta_r_err=math.nan, n_blocks=0) | summary
    edges = np.arange(TRANSIENT, strain[-1] + 1e-9, BLOCK)
    blocks = []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        i, j = np.searchsorted(strain, a - 1e-9), np.searchsorted(strain, b - 1e-9)
        j = min(j, len(strain) - 1)
        if strain[j] - strain[i] > 0.5 * BLOCK:
            blocks.append(sigma * (t[j] - t[i]) / (strain[j] - strain[i]))
    eta = sigma * (t[-1] - t[0]) / (strain[-1] - strain[0]) if strain[-1] > strain[0] else math.nan
    err = float(np.std(blocks, ddof=1) / math.sqrt(len(blocks))) if len(blocks) > 1 else math.nan
    return dict(eta_r=float(eta), eta_r_err=err, n_blocks=len(blocks)) | summary


def run(phi: float, sigma: float, seed: int, fraction: float, rows: Path, work: Path, n: int = N) -> dict:
    """One run of the pair, its row written to `rows` (nothing when the simulation fails)."""
    out = row_path(rows, phi, sigma, seed, fraction)
    if out.exists():
        return json.loads(out.read_text())
    work.mkdir(parents=True, exist_ok=True)
    sim = work / out.with_suffix(".nc").name
    knps = state_kn_per_sigma(rows, phi, sigma)
    cmd = [
        sys.executable, "-m", "forcespace", "simulate", "--phi", f"{phi:g}", "--sigma", f"{sigma:g}",
        "--n", str(n), "--strain", str(STRAIN), "--transient-strain", str(TRANSIENT),
        "--sample-interval", "0.01", "--snapshot-interval", str(2 * STRAIN), "--seed", str(seed),
        "--contact-stiffness", "scaled", "--kn-per-sigma", repr(knps), "--kt-ratio", "0.5",
        "--mu", "1.0", "--tau-fraction", f"{fraction:g}", "--out", str(sim),
    ]  # fmt: skip
    t0, c0 = time.time(), os.times()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    c1 = os.times()
    row = dict(phi=phi, sigma=sigma, n=n, seed=seed, tau_fraction=fraction, kn_per_sigma=knps)
    row |= block_viscosity(sim, sigma)
    row |= dict(cpu_s=round(c1.children_user + c1.children_system - c0.children_user - c0.children_system, 1))
    # the command as run, the output named without this machine's folders
    argv = [*cmd[1:-1], sim.name]
    row |= dict(wall_s=round(time.time() - t0, 1), load=os.getloadavg()[0], command=["python", *argv])
    rows.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".tmp")
    tmp.write_text(json.dumps(row, indent=1) + "\n")
    tmp.replace(out)
    sim.unlink()
    return row


def seeds_of(text: str) -> list[int]:
    a, _, b = text.partition("-")
    return list(range(int(a), int(b or a) + 1))


def read_rows(rows: Path) -> list[dict]:
    return [json.loads(p.read_text()) for p in sorted(rows.glob("*.json"))]


def paired_bias(
    rows: list[dict], phi: float, sigma: float, coarse: float = DEFAULT, fine: float = SMALL
) -> dict:
    """Mean over seeds of eta_r(coarse) / eta_r(fine) - 1 (tau_fractions), with its standard error
    over seeds; a pair where either run jammed is counted apart (a jam is a bias no ratio shows).
    In a convergent scheme it is a lower bound on the coarse step's own bias: the fine step's has
    the same sign and is smaller."""
    by = {(r["seed"], r["tau_fraction"]): r for r in rows if (r["phi"], r["sigma"]) == (phi, sigma)}
    ratios, jams, errs = [], 0, []
    for seed in sorted({s for s, _ in by}):
        a, b = by.get((seed, coarse)), by.get((seed, fine))
        if a is None or b is None:
            continue
        if a["jammed"] or b["jammed"]:
            jams += 1
            continue
        ratios.append(a["eta_r"] / b["eta_r"] - 1)
        errs += [a["eta_r_err"] / a["eta_r"], b["eta_r_err"] / b["eta_r"]]
    n = len(ratios)
    mean = float(np.mean(ratios)) if n else math.nan
    se = float(np.std(ratios, ddof=1) / math.sqrt(n)) if n > 1 else math.nan
    block = float(np.mean(errs)) if errs else math.nan  # a run's relative block error at strain 3
    return dict(phi=phi, sigma=sigma, coarse=coarse, fine=fine, pairs=n, jammed_pairs=jams, bias=mean,
                bias_err=se, block_err=block)  # fmt: skip


def step_verdict(b: dict) -> str:
    """The decision rule (benchmarks/README.md "Long-run step bias near jamming"), committed before
    the pairs it judges: the coarse step is "good enough" where |bias| + 2 x its error over seeds is
    below a third of a run's block error, "biased" where |bias| - 2 x that error is above it, and
    otherwise "not resolved" (which the study treats as not good enough)."""
    if not b["pairs"] > 1 or not math.isfinite(b["bias_err"]):
        return "not resolved"
    bound = b["block_err"] / 3
    if abs(b["bias"]) + 2 * b["bias_err"] < bound:
        return "good enough"
    return "biased" if abs(b["bias"]) - 2 * b["bias_err"] > bound else "not resolved"


def table(rows: list[dict]) -> str:
    lines = [
        "| phi | sigma | seed | tau_fraction | eta_r | block err | jammed | steps | CPU s "
        "| largest overlap |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in sorted(rows, key=lambda r: (r["phi"], r["sigma"], r["seed"], -r["tau_fraction"])):
        lines.append(
            f"| {r['phi']:g} | {r['sigma']:g} | {r['seed']} | {r['tau_fraction']:g} | {r['eta_r']:.0f} "
            f"| {r['eta_r_err']:.0f} | {r['jammed']} | {r['steps']} | {r['cpu_s']:.0f} "
            f"| {r['production_max_overlap']:.4f} |"
        )
    lines += [
        "",
        "| phi | sigma | steps (tau_fraction) | pairs | jammed pairs | bias eta(coarse)/eta(fine) - 1 "
        "| error over seeds | run's block error | bias / block error | the coarse step |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for phi, sigma in sorted({(r["phi"], r["sigma"]) for r in rows}):
        fractions = sorted({r["tau_fraction"] for r in rows if (r["phi"], r["sigma"]) == (phi, sigma)})[::-1]
        for coarse, fine in zip(fractions, fractions[1:], strict=False):
            b = paired_bias(rows, phi, sigma, coarse, fine)
            if not b["pairs"] and not b["jammed_pairs"]:
                continue
            lines.append(
                f"| {phi:g} | {sigma:g} | {coarse:g} / {fine:g} | {b['pairs']} | {b['jammed_pairs']} "
                f"| {100 * b['bias']:+.1f} % | {100 * b['bias_err']:.1f} % | {100 * b['block_err']:.1f} % "
                f"| {b['bias'] / b['block_err']:+.2f} | {step_verdict(b)} |"
            )
    return "\n".join(lines)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="what", required=True)
    one = sub.add_parser("run")
    one.add_argument("--phi", type=float, required=True)
    one.add_argument("--sigma", type=float, required=True)
    one.add_argument("--seed", type=int, required=True)
    one.add_argument("--tau-fraction", type=float, required=True)
    q = sub.add_parser("queue")
    q.add_argument("--states", nargs="+", default=["0.8:5", "0.79:10"])
    q.add_argument("--seeds", default="1-8")
    tb = sub.add_parser("table")
    tb.add_argument("--md", type=Path)
    for p in (one, q):
        p.add_argument("--n", type=int, default=N, help="particles (a small N tests the driver)")
    for p in (one, q, tb):
        p.add_argument("--rows", type=Path, default=ROWS)
        p.add_argument("--work", type=Path, default=Path(os.environ.get("TMPDIR", "/tmp")) / "step_bias")
    args = ap.parse_args(argv)
    if args.what == "run":
        row = run(args.phi, args.sigma, args.seed, args.tau_fraction, args.rows, args.work, args.n)
        print(json.dumps(row))
    elif args.what == "queue":
        for seed in seeds_of(args.seeds):  # seed-major: a stop leaves whole pairs at every state
            for state in args.states:
                phi, sigma = (float(x) for x in state.split(":"))
                for fraction in (DEFAULT, SMALL):
                    r = run(phi, sigma, seed, fraction, args.rows, args.work, args.n)
                    print(
                        f"phi {phi:g} sigma {sigma:g} seed {seed} tau {fraction:g}: eta_r {r['eta_r']:.0f} "
                        f"+- {r['eta_r_err']:.0f}, jammed {r['jammed']}, {r['cpu_s']:.0f} CPU s",
                        flush=True,
                    )
    else:
        text = table(read_rows(args.rows))
        print(text)
        if args.md:
            args.md.write_text(text + "\n")


if __name__ == "__main__":
    main()
