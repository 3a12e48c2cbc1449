"""The paper-size study: sweeps/paper.yaml once per seed, each seed in a worktree.

    python sweeps/paper_study.py --root ROOT --seeds 1 [--commit HEAD] [--cores 2] \
        [--layer sweeps/paper_cut.yaml]
    python sweeps/paper_study.py --root ROOT --progress docs/reproduction/paper/progress.md
    python sweeps/paper_study.py --root ROOT --stop [--finish-within MINUTES] [--export studies/paper]

The workflow runs one simulation seed per config (simulate.seed), so seed K is a Snakemake run of
sweeps/paper.yaml with the layer ROOT/seedK/seed.yaml, in a git worktree of one commit outside the
checkout. The first seed given to a new root runs the MD too; a further seed has `md.seeds: []`
(the MD's seed replicas are the first seed's; docs/claims.md "Seeds" combines the claims). Every
run checkpoints (simulate.checkpoint_minutes), so the same command after a stop resumes where it
stopped: finished runs are kept, stopped ones continue from their checkpoints. `--layer` puts a cut
of the grid (e.g. sweeps/paper_cut.yaml) into a new seed's seed.yaml, so a
resumed seed keeps it. `--target` is what
Snakemake builds (default: everything, the claims and figures included). `--progress` reads what
the seeds have so far (finished runs, checkpoints) and writes a table and a flow-curve PNG; it
runs nothing; `--record DIR` writes the record of the finished study (claims over the seeds, the
N = 500 comparison, figures). `--n-particles 500` runs the same protocol at N = 500 (worktree
ROOT/n500_seedK, no MD), the finite-size comparison. `--stop` ends every run below ROOT so
that an export loses nothing (forcespace.store.stopping): Snakemake first, then each simulation
with SIGTERM, which checkpoints it (the store carries the checkpoint), then the other jobs;
`--finish-within M` first lets the running jobs finish, starting none, for up to M minutes (a
finished segment stores whole, a checkpoint of N = 2000 takes megabytes). `--export STORES`
writes each worktree's store to STORES/<its name> with this checkout's code and replaces the old
one only when the new keeps every run, strain and file of it.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import subprocess
import sys
import tempfile
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import xarray as xr
import yaml

from forcespace import schema
from forcespace.claims.settings import STATISTICS_COMMIT, STATISTICS_VERSION
from forcespace.claims.verdict import strain_factor
from forcespace.cost import job_cpu, md_runs, rule_costs
from forcespace.rheology.dataset import build_flowcurve_dataset
from forcespace.simulate.checkpoint import checkpoint_strain
from forcespace.simulate.dataset import read_timeseries

ROOT = Path(__file__).resolve().parent.parent
PAPER = ROOT / "sweeps" / "paper.yaml"
#: the paper's figures: number -> {ours: our figure's file stem or null, shows: what its caption shows}
CAPTIONS = ROOT / "docs" / "reproduction" / "paper" / "captions.yaml"


def layer(seed: int, md: bool, n_particles: int | None = None, cut: dict | None = None) -> dict:
    """A seed's config layer over sweeps/paper.yaml: a cut of the grid first (`cut`, e.g.
    sweeps/paper_cut.yaml), then the seed, another N (the N = 500 comparison) and no MD for a
    further seed."""
    out = {k: dict(v) for k, v in (cut or {}).items()}
    out.setdefault("simulate", {})["seed"] = int(seed)
    if n_particles is not None:
        out["simulate"]["n_particles"] = int(n_particles)
    if not md:
        out.setdefault("md", {})["seeds"] = []
    return out


def read_layers(paths) -> dict:
    """The cuts of `paths` merged one level deep: each section's keys, later files over earlier."""
    cut: dict = {}
    for path in paths:
        for section, keys in (yaml.safe_load(Path(path).read_text()) or {}).items():
            cut.setdefault(section, {}).update(keys)
    return cut


def run_seed(
    root: Path, commit: str, seed: int, cores: int, targets: list[str], n=None, dry_run=False, cut=None
) -> int:
    tree = root / (f"n{n}_seed{seed}" if n else f"seed{seed}")
    if not tree.exists():
        # the MD and its replicas run once: in the first seed at the paper's N
        first = n is None and not any(root.glob("seed*/seed.yaml"))
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), commit], check=True)
        (tree / ".venv").symlink_to(ROOT / ".venv")
        seed_layer = layer(seed, md=first, n_particles=n, cut=cut)
        (tree / "seed.yaml").write_text(yaml.safe_dump(seed_layer, sort_keys=False))
    # profiles/study: a study is rerun for changed numbers, never for its scripts' new times
    cmd = [
        str(ROOT / ".venv" / "bin" / "snakemake"), "--cores", str(cores), "--profile", "profiles/study",
        "--configfile", "sweeps/paper.yaml", "seed.yaml", "--rerun-incomplete", "--keep-going", *targets,
    ] + (["-n"] if dry_run else [])  # fmt: skip
    # the worktree's own package: the shared .venv's editable install points at the checkout
    env = dict(os.environ, PYTHONPATH=str(tree / "src"))
    with open(tree / "study.log", "a") as log:
        print(f"seed {seed}: {' '.join(cmd)} (in {tree}, PYTHONPATH {tree / 'src'})", flush=True)
        return subprocess.run(cmd, cwd=tree, env=env, stdout=log, stderr=subprocess.STDOUT).returncode


def grid(tree: Path) -> dict:
    """The seed's simulate settings: sweeps/paper.yaml's, overridden by its seed.yaml (a cut)."""
    cfg = yaml.safe_load(PAPER.read_text())["simulate"]
    own = tree / "seed.yaml"
    return cfg | (yaml.safe_load(own.read_text()).get("simulate", {}) if own.exists() else {})


def min_blocks(tree: Path) -> int:
    """The seed's rheology.min_blocks: config.yaml's, over it sweeps/paper.yaml's, then its seed.yaml's
    (the order Snakemake reads them in). A flow-curve error from fewer blocks is itself uncertain by
    more than 1/sqrt(2 (min_blocks - 1)), and the run is left out of the mean-field fit."""
    layers = [p for p in (ROOT / "config.yaml", PAPER, tree / "seed.yaml") if p.exists()]
    return int(schema.config(*layers)["rheology"]["min_blocks"])  # over the schema's default


def runs(tree: Path) -> list[dict]:
    """Every state point of sweeps/paper.yaml's grid: finished (flowing or jammed), running (its
    checkpoint's strain), pending, or cut (not in the seed's own grid). A flowing run carries eta_r,
    its block error, the number of blocks that error rests on and the seed's min_blocks."""
    cfg, own = yaml.safe_load(PAPER.read_text())["simulate"], grid(tree)
    transient, fewest = float(cfg["transient_strain"]), min_blocks(tree)
    out = []
    for phi in cfg["phi"]:
        for sigma in cfg["sigma"]:
            key = f"phi{phi:g}_sigma{sigma:g}"
            sim = tree / "results" / "sim" / f"{key}.nc"
            ckpt = tree / "results" / "checkpoints" / f"{key}.ckpt.nc"
            cut = phi not in own["phi"] or sigma not in own["sigma"]
            row = dict(phi=phi, sigma=sigma, state="pending")
            segments = _segments(tree, key)
            if sim.exists() or segments:
                series = read_timeseries(sim) if sim.exists() else _joined_series(segments, tree, key)
                a = series.attrs
                row |= dict(
                    state="jammed" if int(a["jammed"]) else "flowing", end=float(a["final_strain"]),
                    kn=float(a["kn"]), seed=int(a["seed"]),
                    overlap=float(a.get("production_max_overlap", np.nan))
                    / float(a.get("model_overlap_target", np.nan)),
                    # the step bound of a run near jamming (simulate.near_jamming), None the default
                    tau_fraction=json.loads(a.get("parameters", "{}")).get("integrator", {})
                    .get("tau_fraction"),
                )  # fmt: skip
                # a flowing run short of the seed's strain grows by segments (not finished)
                row["partial"] = not int(a["jammed"]) and row["end"] < float(own["strain"]) - 1e-9
                # its cost so far (wall s per strain: wall_seconds is the run's to its end, resumes
                # included), for the time to go
                if "wall_seconds" in a and row["end"] > 0:
                    row["s_per_strain"] = float(a["wall_seconds"]) / row["end"]
                bench = tree / "results" / "benchmarks" / "simulate"
                tsvs = (
                    [bench / f"{key}.tsv"]
                    if sim.exists()
                    else [bench / f"seg{k}" / f"{key}.tsv" for k in segments]
                )
                row["cpu"] = sum(job_cpu(t) for t in tsvs)
                if row["partial"] and ckpt.exists():
                    row |= dict(state="running", ckpt=checkpoint_strain(ckpt))  # a segment after the last one
                if row["state"] in ("flowing", "running"):
                    row |= _eta_r(sim if sim.exists() else series, transient, fewest)
            elif ckpt.exists():
                row |= dict(state="running", end=checkpoint_strain(ckpt))
            if cut:  # a run made before its seed's grid was cut keeps its numbers, outside the claims
                row |= dict(state="cut", ran=row["state"])
            row["to_go"] = _strain_to_go(row, float(own["strain"]))
            out.append(row)
    return out


def _strain_to_go(row: dict, strain: float) -> float:
    """The strain a run has still to make to the seed's `strain` (0 when finished, jammed or cut)."""
    if row["state"] == "pending":
        return strain
    if row["state"] == "running" or row.get("partial"):
        return max(strain - max(row["end"], row.get("ckpt", -np.inf)), 0.0)
    return 0.0


def hours_to_go(rows: list[dict]) -> float:
    """Wall hours of one core (at the load the runs had) that a seed's runs still need: each run's
    strain to go at its cost per strain so far; a run without one (pending) at that of the
    nearest stress of its phi that has one, which near jamming rises with the stress."""
    costed = [r for r in rows if "s_per_strain" in r]
    total = 0.0
    for r in (r for r in rows if r["to_go"] > 0):
        like = [c for c in costed if c["phi"] == r["phi"]] or costed
        if not like:
            return float("nan")
        nearest = min(like, key=lambda c: (abs(math.log(c["sigma"] / r["sigma"])), -c["sigma"]))
        total += r["to_go"] * r.get("s_per_strain", nearest["s_per_strain"])
    return total / 3600


def _segments(tree: Path, key: str) -> list[int]:
    """The finished strain segments of a run still held as segments (results/sim/seg{k}/, the
    growing-run layout of docs/design.md), in order, up to the first one missing."""
    found = []
    while (tree / "results" / "sim" / f"seg{len(found)}" / f"{key}.end.nc").exists():
        found.append(len(found))
    return found


def _joined_series(segments: list[int], tree: Path, key: str) -> xr.Dataset:
    """The time series of a run's segments end to end, with the last segment's attributes (the
    run up to its end), as join-segments makes them (forcespace.simulate.dataset.join_segments:
    every sample of every segment is kept)."""
    parts = [read_timeseries(tree / "results" / "sim" / f"seg{k}" / f"{key}.nc") for k in segments]
    joined = xr.concat(parts, dim="sample")
    joined.attrs, joined.encoding = dict(parts[-1].attrs), {}  # no snapshot dimension to keep unlimited
    return joined


def _eta_r(run: Path | xr.Dataset, transient: float, fewest: int) -> dict:
    """eta_r, its block error and the blocks behind it, as flowcurve computes them, of a sim.nc or
    of a run's joined time series (written to a scratch file for the stage's reader)."""
    with tempfile.TemporaryDirectory() as scratch:
        if isinstance(run, xr.Dataset):
            run.to_netcdf(path := Path(scratch) / "sim.nc")
            run = path
        fc = build_flowcurve_dataset([run], transient, fewest)
        return dict(eta_r=float(fc["viscosity"][0]), eta_r_err=float(fc["viscosity_err"][0]),
                    n_blocks=int(fc["n_blocks"][0]), min_blocks=fewest)  # fmt: skip


def _cell(row: dict) -> str:
    if row.get("tau_fraction") is not None:
        return _cell(row | dict(tau_fraction=None)) + f" [tau_fraction {row['tau_fraction']:g}]"
    if row["state"] == "cut":
        ran = row["ran"] in ("flowing", "jammed", "running")
        return _cell(row | dict(state=row["ran"])) + " (cut, not in the claims)" if ran else "not run (cut)"
    if row["state"] == "pending":
        return "pending"
    if row["state"] == "running":
        if "ckpt" not in row:
            return f"running (strain {row['end']:.2f})"
        return (
            f"{_flowing(row)}, running (segments to strain {row['end']:.2f}, checkpoint at {row['ckpt']:.2f})"
        )
    if row["state"] == "jammed":
        return f"jammed at {row['end']:.2f}"
    return f"{_flowing(row)}, strain {row['end']:.2f}" if row.get("partial") else _flowing(row)


def _flowing(row: dict) -> str:
    blocks = f"{row['n_blocks']} block" + ("s" if row["n_blocks"] != 1 else "")
    if too_few_blocks(row):
        blocks += f" < min_blocks {row['min_blocks']}: too few, not fitted"
    return f"{row['eta_r']:.4g} ± {row['eta_r_err']:.2g} ({blocks})"


def too_few_blocks(row: dict) -> bool:
    """A flowing run whose block error rests on fewer than min_blocks blocks (flowcurve's
    too-few-samples flag): its error is shown flagged and drawn without an error bar."""
    return row["state"] == "flowing" and row["n_blocks"] < row["min_blocks"]


def progress(root: Path, out: Path) -> dict:
    """Per seed and state point: eta_r ± its block error (flowing), the strain where it jammed, or
    how far it is; the cost of the finished runs; and the flow curves so far (PNG beside `out`).
    Returns {worktree name: runs(worktree)}."""
    import matplotlib.pyplot as plt

    trees = sorted(
        (p for p in root.iterdir() if (p / "seed.yaml").exists()), key=lambda p: (p.name[0] == "n", p.name)
    )
    seeds = {t.name: runs(t) for t in trees}
    cfg = yaml.safe_load(PAPER.read_text())["simulate"]
    lines = [
        "# The paper-size study (sweeps/paper.yaml): what has run so far",
        "",
        f"Written by `python sweeps/paper_study.py --root ROOT --progress {out}`. "
        "eta_r ± its block error over the production strain and the number of blocks it rests on, per "
        f"seed (the study's worktrees under `ROOT`, their commits: "
        + ", ".join(f"{t.name} {_commit(t)}" for t in trees)
        + "). An error from n blocks is itself uncertain by 1/sqrt(2 (n - 1)) (71 % at 2, 50 % at 3); "
        "one from fewer than `rheology.min_blocks` is flagged, left out of the mean-field fit and drawn "
        "without an error bar (open marker).",
        "",
        "| phi | sigma/sigma0 | " + " | ".join(seeds) + " |",
        "|---|---|" + "---|" * len(seeds),
    ]
    for k, (phi, sigma) in enumerate((p, s) for p in cfg["phi"] for s in cfg["sigma"]):
        lines.append(f"| {phi:g} | {sigma:g} | " + " | ".join(_cell(rs[k]) for rs in seeds.values()) + " |")
    lines += [
        "",
        "| seed | finished | jammed | growing (flowing, short of the strain) | running | pending "
        "| not run (cut) | strain run | CPU h | strain to go | hours to go (est.) |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, rs in seeds.items():
        done = [r for r in rs if r["state"] in ("flowing", "jammed") and not r.get("partial")]
        growing = [r for r in rs if r["state"] == "flowing" and r.get("partial")]
        count = {s: sum(r["state"] == s for r in rs) for s in ("jammed", "running", "pending", "cut")}
        ran = [r for r in rs if np.isfinite(r.get("end", np.nan))]  # its finished segments count
        strain = sum(r["end"] for r in ran)
        cpu = sum(r["cpu"] for r in ran if np.isfinite(r.get("cpu", np.nan))) / 3600
        lines.append(
            f"| {name} | {len(done)} | {count['jammed']} | {len(growing)} | {count['running']} "
            f"| {count['pending']} | {count['cut']} | {strain:.1f} | {cpu:.2f} "
            f"| {sum(r['to_go'] for r in rs):.1f} | {hours_to_go(rs):.1f} |"
        )
    lines += [
        "",
        "CPU h: Snakemake's benchmark files (a job resumed from a checkpoint counts its last part). "
        "Hours to go: one core's wall hours, each run's strain to go at its wall seconds per strain "
        "so far (resumes included, at the load it ran at); a pending run at the cost of the nearest "
        "stress of its phi that ran.",
    ]
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n")
    fig, ax = plt.subplots(figsize=(5, 3.8))
    for phi in cfg["phi"]:
        for marker, (name, rs) in zip("os^", seeds.items(), strict=False):
            pts = [r for r in rs if r["phi"] == phi and r["state"] == "flowing"]
            if pts:
                (line,) = ax.plot([r["sigma"] for r in pts], [r["eta_r"] for r in pts], "-", lw=1)
                ok = [r for r in pts if not too_few_blocks(r)]
                few = [r for r in pts if too_few_blocks(r)]
                colour = line.get_color()
                at = [r["sigma"] for r in ok], [r["eta_r"] for r in ok], [r["eta_r_err"] for r in ok]
                ax.errorbar(*at, fmt=marker, capsize=2, color=colour, label=f"phi {phi:g}, {name}")
                few_at = [r["sigma"] for r in few], [r["eta_r"] for r in few]
                ax.plot(*few_at, marker, mfc="white", color=colour)
    ax.set(xscale="log", yscale="log", xlabel="sigma/sigma0", ylabel="eta_r (flowing runs)")
    if any(too_few_blocks(r) for rs in seeds.values() for r in rs):
        ax.plot([], [], "ko", mfc="white", label="fewer than min_blocks blocks: no error bar")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(out.with_suffix(".png"), dpi=120)
    print(f"wrote {out} and {out.with_suffix('.png')}")
    return seeds


#: in a comparison, "{d3 not reproduced}" stands for the state points at which part d3's verdict is
#: that one, read from the claims (decided_at): the text says what the claims say
PLACEHOLDER = re.compile(r"\{(\w+) (reproduced|not reproduced|not resolved)\}")


def decided_at(rows, part: str, verdict: str, n_sigmas: float) -> str:
    """Where part `part`'s components have `verdict` (its test and threshold on value ± n_sigmas
    errors, as the claims decide them): 'sigma >= 5' when they are the highest stresses tested,
    else 'sigma = 2, 10' (their labels joined, when they are not stresses)."""
    from forcespace.claims.verdict import VERDICTS, decide, interval

    row = {r.part: r for r in rows}[part]  # KeyError: no such part
    code = {name: k for k, name in VERDICTS.items()}[verdict]
    labels = [
        lab
        for lab, v, e in row.components
        if decide(row.test, row.threshold, *interval(v, e, n_sigmas)) == code
    ]
    if not labels:
        return "no tested state point"
    tested = [lab for lab, _, _ in row.components]
    if not all(lab.startswith("sigma=") for lab in tested):
        return ", ".join(labels)
    at = sorted(float(lab.removeprefix("sigma=")) for lab in labels)
    every = sorted(float(lab.removeprefix("sigma=")) for lab in tested)
    if len(at) > 1 and at == every[-len(at) :]:
        return f"sigma >= {at[0]:g}"
    return "sigma = " + ", ".join(f"{x:g}" for x in at)


def figures_page(out: Path, comparisons: Path, claims_nc: Path | None = None) -> None:
    """figures.md: each paper figure, what its caption shows, ours, and the one-line comparison the
    record's author wrote in `comparisons` (YAML, figure number -> text) after looking at both; a
    placeholder such as {d3 not reproduced} in it is filled from `claims_nc` (decided_at)."""
    said = yaml.safe_load(comparisons.read_text()) if comparisons.exists() else {}
    if claims_nc is not None:
        from forcespace.claims.seeds import read_rows

        rows, attrs = read_rows(claims_nc)

        def fill(figure, match):
            try:
                return decided_at(rows, match[1], match[2], float(attrs["n_sigmas"]))
            except KeyError:
                raise SystemExit(
                    f"{comparisons}: figure {figure}: {match[0]} names part {match[1]!r}, not a part of "
                    f"{claims_nc}"
                ) from None

        said = {k: PLACEHOLDER.sub(lambda m, k=k: fill(k, m), str(v)) for k, v in said.items()}
    lines = ["| paper | the paper's caption shows | ours | comparison |", "|---|---|---|---|"]
    for k, figure in yaml.safe_load(CAPTIONS.read_text()).items():
        stem, shows = figure["ours"], figure["shows"]
        ours = (
            f"![Fig. {k}](figures/{stem}.png)" if stem and (out / "figures" / f"{stem}.png").exists() else "-"
        )
        lines.append(f"| Fig. {k} | {shows} | {ours} | {said.get(k, '(not compared yet)')} |")
    (out / "figures.md").write_text("# The paper's figures beside ours\n\n" + "\n".join(lines) + "\n")


def record(root: Path, out: Path) -> None:
    """The record of a finished study in `out`: the claims over the seeds at the paper's N
    (claims_seeds.md), the N = 500 study beside them (claims_n500_n2000.md), each seed's claims.md,
    the first seed's figures (PNG) with figures.md beside the paper's, the progress table with
    the cost, and provenance.md (when each worktree's data were written). A data file written
    before the statistics' freeze (STATISTICS_COMMIT) is refused, before anything is written. The
    combined claims.nc stays in `root` (netCDF is not committed)."""
    import shutil

    from forcespace.claims.seeds import side_by_side, write_seeds

    seeds = sorted(t for t in root.glob("seed*") if (t / "results" / "claims.nc").exists())
    if not seeds:
        raise SystemExit(f"{root}: no seed*/results/claims.nc yet; the study has not finished")
    frozen = freeze_time()
    written = data_times(root)
    early = [f"{path} (written {when:%Y-%m-%dT%H:%M:%SZ})" for path, when in written if when < frozen]
    if early:
        raise SystemExit(
            f"{root}: data written before the statistics' freeze (commit {STATISTICS_COMMIT}, "
            f"{frozen:%Y-%m-%dT%H:%M:%SZ}) cannot be judged by its verdicts: " + "; ".join(early)
        )
    out.mkdir(parents=True, exist_ok=True)
    provenance_page(root, out / "provenance.md", frozen, written)
    labels = [f"seed {t.name.removeprefix('seed')}" for t in seeds]
    combined = root / "claims_seeds.nc"
    write_seeds([t / "results" / "claims.nc" for t in seeds], combined, out / "claims_seeds.md", labels)
    for t in seeds:
        shutil.copy2(t / "results" / "claims.md", out / f"claims_{t.name}.md")
    small = sorted(t for t in root.glob("n*_seed*") if (t / "results" / "claims.nc").exists())
    if small:
        files = [t / "results" / "claims.nc" for t in small] + [combined]
        names = [f"N = {t.name.split('_')[0][1:]} ({t.name.split('_')[1]})" for t in small]
        text = side_by_side(files, [*names, f"N = 2000 ({len(seeds)} seeds)"])
        (out / "claims_n500_n2000.md").write_text(text)
    (out / "figures").mkdir(exist_ok=True)
    for png in sorted((seeds[0] / "results" / "figures").glob("*.png")):
        shutil.copy2(png, out / "figures" / png.name)
    rows = progress(root, out / "progress.md")[seeds[0].name]
    cost_page(root, out / "cost.md")
    own = grid(seeds[0])
    transient = float(own["transient_strain"])
    done = [r for r in rows if r["state"] in ("flowing", "jammed") and np.isfinite(r["cpu"])]
    cost = (
        sum(r["cpu"] / r["end"] for r in done if r["state"] == "flowing"),
        sum(r["cpu"] for r in done if r["state"] == "jammed"),
    )
    unresolved_page(combined, out / "unresolved.md", float(own["strain"]) - transient, transient, cost)
    figures_page(out, out / "comparisons.yaml", combined)
    print(f"record of {root} written to {out}")


def freeze_time() -> datetime:
    """When the statistics the claims use were frozen: the commit time of STATISTICS_COMMIT (UTC)."""
    got = subprocess.run(
        ["git", "-C", str(ROOT), "log", "-1", "--format=%cI", STATISTICS_COMMIT],
        capture_output=True,
        text=True,
    )
    if got.returncode:
        raise SystemExit(
            f"{ROOT}: the statistics' freeze commit {STATISTICS_COMMIT} is not in this clone's history"
        )
    return datetime.fromisoformat(got.stdout.strip()).astimezone(UTC)


def data_files(tree: Path) -> list[Path]:
    """The files a seed's claims rest on that a job computed: its simulations' segments and its MD
    bisections (joined runs and analyses are made from them)."""
    results = tree / "results"
    sims = [p for p in results.glob("sim/seg*/*.nc") if not p.name.endswith(".end.nc")]
    return sorted(sims) + sorted(results.glob("md/**/boundary.nc"))


def written_at(path: Path) -> datetime:
    """When a job wrote `path`: the time that opens its `history` attribute (UTC)."""
    with xr.open_dataset(path) as ds:
        stamp = str(ds.attrs.get("history", "")).split(" ", 1)[0]
    try:
        return datetime.fromisoformat(stamp).astimezone(UTC)
    except ValueError:
        raise SystemExit(
            f"{path}: attribute history {stamp!r} does not open with the time it was written"
        ) from None


def data_times(root: Path) -> list[tuple[Path, datetime]]:
    """Every data file of the worktrees below `root` with the time its job wrote it, each read once."""
    trees = sorted(p for p in root.iterdir() if (p / "seed.yaml").exists())
    return [(path, written_at(path)) for tree in trees for path in data_files(tree)]


def provenance_page(root: Path, out: Path, frozen: datetime, written: list) -> None:
    """provenance.md: per worktree, its commit and when its data files were written, against the
    freeze of the statistics that judge them; `written` is data_times(root)."""
    lines = [
        "# When the study's data were made",
        "",
        f"The claims use statistics version {STATISTICS_VERSION}, frozen at commit {STATISTICS_COMMIT} "
        f"({frozen:%Y-%m-%dT%H:%M:%SZ}). Each data file (a simulation segment, an MD bisection) opens "
        "its `history` with the time its job wrote it; none was written before the freeze.",
        "",
        "| worktree | commit | data files | first written | last written |",
        "|---|---|---|---|---|",
    ]
    for tree in sorted(p for p in root.iterdir() if (p / "seed.yaml").exists()):
        times = sorted(when for path, when in written if tree in path.parents)
        span = [f"{t:%Y-%m-%dT%H:%M:%SZ}" for t in (times[0], times[-1])] if times else ["-", "-"]
        lines.append(f"| {tree.name} | {_commit(tree)} | {len(times)} | {span[0]} | {span[1]} |")
    out.write_text("\n".join(lines) + "\n")


def unresolved_page(claims_nc: Path, out: Path, strain: float, transient: float, cost: tuple[float, float]):
    """unresolved.md: each part left not resolved with an error too large, the production strain at
    which its components would all be decided (strain_factor), and what one seed's grid would cost
    there: `cost` = (CPU s per unit strain of its flowing runs, CPU s of its jammed runs)."""
    from forcespace.claims.seeds import read_rows
    from forcespace.claims.verdict import ERROR_TOO_LARGE, NOT_RESOLVED, decide, interval

    rows, attrs = read_rows(claims_nc)
    k = float(attrs["n_sigmas"])
    lines = [
        "| part | decisive value ± error | test | components still open | production strain to "
        f"decide them (now {strain:g}) | CPU h per seed at that strain |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        if r.verdict != NOT_RESOLVED or r.cause != ERROR_TOO_LARGE:
            continue
        open_ = [
            (lab, v, e) for lab, v, e in r.components
            if decide(r.test, r.threshold, *interval(v, e, k)) == NOT_RESOLVED
        ]  # fmt: skip
        factor = max((strain_factor(v, e, r.test, r.threshold, k) for _, v, e in open_), default=math.inf)
        need = strain * factor
        cpu_h = ((need + transient) * cost[0] + cost[1]) / 3600
        labels = ", ".join(lab or "-" for lab, _, _ in open_)
        test = r.test.replace("|", "\\|")  # markdown
        lines.append(
            f"| {r.part} | {r.value:.4g} ± {r.error:.2g} | {test} {r.threshold:g} | {labels} | "
            + (f"{need:.3g} | {cpu_h:.3g} |" if math.isfinite(need) else "at the threshold: never | - |")
        )
    out.write_text("\n".join(lines) + "\n")


def cost_page(root: Path, out: Path) -> None:
    """cost.md: jobs, wall and CPU seconds per rule and worktree, from Snakemake's benchmark files
    (a job resumed from a checkpoint counts its last part only)."""
    lines = ["# Cost of the study per rule (Snakemake benchmark files)", ""]
    total = 0.0
    for tree in sorted(p for p in root.iterdir() if (p / "seed.yaml").exists()):
        table = rule_costs(tree / "results" / "benchmarks")
        cpu = float(table["cpu_s"].sum()) if len(table) else 0.0
        total += cpu
        lines += [f"## {tree.name} (commit {_commit(tree)}): {cpu / 3600:.2f} CPU hours", ""]
        lines += [table.to_markdown(index=False, floatfmt=".0f"), ""]
        md = md_runs(tree / "results" / "md")
        if md["bisections"]:
            lines += [
                f"MD: {md['bisections']} md_bisect jobs holding {md['runs']} MD runs (one production per "
                f"potential, density, replica and temperature visited) in {md['lammps_processes']} LAMMPS "
                f"processes, {md['cpu_s'] / 3600:.2f} CPU hours of LAMMPS.",
                "",
            ]
    lines.append(f"Total: {total / 3600:.2f} CPU hours.")
    out.write_text("\n".join(lines) + "\n")


def export_trees(trees: list[Path], stores: Path, log=print) -> None:
    """Export each worktree's results to the store stores/<its name> with this checkout's code,
    replacing the old store only when the new one keeps all of it (forcespace.store.layout.losses);
    otherwise the new store is left beside it (stores/<name>.new) and the export stops, naming what
    was lost. Nothing is committed."""
    import shutil

    from forcespace.store.export import export_study
    from forcespace.store.layout import losses, read_index, store_size

    for tree in trees:
        old, new = stores / tree.name, stores / f"{tree.name}.new"
        shutil.rmtree(new, ignore_errors=True)
        index = export_study(tree / "results", new, log=lambda m: None)
        if (old / "store.json").exists():
            before = read_index(old)
            lost = losses(before, index)
            if lost:
                raise SystemExit(
                    f"{new}: the export has lost what {old} holds, so {old} is kept: " + "; ".join(lost)
                )
        else:
            before = {"runs": {}}
        strain = [sum(r["final_strain"] for r in i["runs"].values()) for i in (before, index)]
        shutil.rmtree(old, ignore_errors=True)
        new.rename(old)
        log(
            f"{old}: {len(index['runs'])} runs (was {len(before['runs'])}), {strain[1]:.1f} strain (was "
            f"{strain[0]:.1f}), {store_size(old)['total'] / 1e6:.2f} MB"
        )


def _commit(tree: Path) -> str:
    return subprocess.run(
        ["git", "-C", str(tree), "rev-parse", "--short", "HEAD"], capture_output=True, text=True
    ).stdout.strip()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--root", type=Path, required=True, help="folder of the seeds' worktrees (outside the checkout)"
    )
    ap.add_argument(
        "--seeds", type=int, nargs="+", default=[], help="simulation seeds to run, one after the other"
    )
    ap.add_argument("--commit", default="HEAD", help="the commit a new seed's worktree checks out")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--n-particles", type=int, help="another N than the paper's (worktree nN_seedK, no MD)")
    ap.add_argument(
        "--layer", type=Path, nargs="+", default=[],
        help="cuts of sweeps/paper.yaml (YAML, later ones over earlier) that a new seed's seed.yaml carries",
    )  # fmt: skip
    ap.add_argument("--target", nargs="*", default=[], help="Snakemake targets (default: all)")
    ap.add_argument("--dry-run", action="store_true")
    ap.add_argument(
        "--stop", action="store_true", help="stop every run below ROOT, its simulations checkpointed"
    )
    ap.add_argument(
        "--finish-within", type=float, default=0.0, metavar="MINUTES",
        help="with --stop: first let the running jobs finish, starting none, for up to MINUTES",
    )  # fmt: skip
    ap.add_argument(
        "--export", type=Path, metavar="STORES",
        help="export each worktree to STORES/<its name> (after --stop), refusing one that loses a run",
    )  # fmt: skip
    ap.add_argument("--progress", type=Path, help="write the progress table (markdown) and PNG here")
    ap.add_argument("--record", type=Path, help="write the finished study's record here (a folder)")
    args = ap.parse_args(argv)
    if args.stop:
        from forcespace.store.stopping import stop_study

        stop_study(args.root, finish_within=60 * args.finish_within)
    args.root.mkdir(parents=True, exist_ok=True)
    cut = read_layers(args.layer)
    status = 0
    for seed in args.seeds:
        status |= run_seed(
            args.root, args.commit, seed, args.cores, args.target, args.n_particles, args.dry_run, cut
        )
    if args.export:
        export_trees(sorted(p for p in args.root.iterdir() if (p / "seed.yaml").exists()), args.export)
    if args.progress:
        progress(args.root, args.progress)
    if args.record:
        record(args.root, args.record)
    return status


if __name__ == "__main__":
    sys.exit(main())
