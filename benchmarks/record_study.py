"""Write the reproduction record of a finished study: figures (PNG), claims.md and an account.

    python benchmarks/record_study.py --study /path/to/checkout --configfile sweeps/claims.yaml \
        --out docs/reproduction

The account names the config, the commit, the machine, the solver and BLAS the simulations used,
and the cost of every rule from its `benchmark:` files (wall and CPU seconds). Only small files are
written: the netCDF stay in the study's results/ (docs/reproduction/README.md says how to rebuild
them).
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import subprocess
from collections import defaultdict
from pathlib import Path

import pandas as pd

from forcespace.cost import rule_costs


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _solvers(logs: Path) -> dict:
    """How many simulation logs name each linear solver (and BLAS, when the log says)."""
    count = defaultdict(int)
    for log in sorted((logs / "simulate").glob("*.log")):
        for line in log.read_text(errors="replace").splitlines()[:5]:
            if line.startswith("linear solver:"):
                count[line.split(":", 1)[1].strip()] += 1
    return dict(count)


def _sim_states(sim: Path) -> pd.DataFrame:
    """Stop reason, final strain and wall time of every simulation (sim.nc attributes)."""
    import xarray as xr

    rows = []
    for path in sorted(sim.glob("*.nc")):
        with xr.open_dataset(path) as ds:
            a = ds.attrs
            rows.append(
                {
                    "phi": a["phi"],
                    "sigma": a["sigma"],
                    "stop": a.get("stop_reason", ""),
                    "strain": round(float(a.get("final_strain", float("nan"))), 3),
                    "wall_s": round(float(a.get("wall_seconds", float("nan"))), 1),
                }
            )
    return pd.DataFrame(rows).sort_values(["phi", "sigma"]) if rows else pd.DataFrame()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", type=Path, required=True, help="checkout the study ran in")
    parser.add_argument("--configfile", default="sweeps/claims.yaml", help="the study's config (relative)")
    parser.add_argument("--out", type=Path, default=Path("docs/reproduction"), help="record folder")
    parser.add_argument("--wall-clock", default="", help="how long the study took (free text, no dates)")
    args = parser.parse_args(argv)
    results = args.study / "results"
    if not (results / "claims.md").exists():
        raise SystemExit(f"{results / 'claims.md'}: missing; the study has not finished")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "figures").mkdir(exist_ok=True)
    figures = sorted((results / "figures").glob("*.png"))
    for png in figures:
        shutil.copy2(png, args.out / "figures" / png.name)
    shutil.copy2(results / "claims.md", args.out / "claims.md")
    commit = subprocess.run(
        ["git", "-C", str(args.study), "rev-parse", "HEAD"], capture_output=True, text=True, check=True
    ).stdout.strip()
    costs = rule_costs(results / "benchmarks")
    states = _sim_states(results / "sim")
    config = (args.study / args.configfile).read_text()
    lines = [
        "# Reproduction record: the claims study",
        "",
        f"- commit: `{commit}`",
        f"- config: `{args.configfile}` merged over `config.yaml` (below)",
        f"- command: `snakemake --cores 2 --configfile {args.configfile}`",
        f"- machine: {platform.system()} {platform.release()}, {os.cpu_count()} cores, {_cpu_model()}",
        f"- linear solver of the simulations: {_solvers(results / 'logs')}",
        *([f"- wall clock: {args.wall_clock}"] if args.wall_clock else []),
        f"- figures: {', '.join(p.name for p in figures)} (in `figures/`); claims table: `claims.md`",
        "",
        "## Cost per rule (Snakemake benchmark files)",
        "",
        costs.to_markdown(index=False, floatfmt=".1f") if len(costs) else "(no benchmark files)",
        "",
        f"Total: {costs['cpu_s'].sum() / 3600:.2f} CPU hours, {costs['wall_s'].sum() / 3600:.2f} job hours.",
        "",
        "## Simulations",
        "",
        states.to_markdown(index=False) if len(states) else "(no sim.nc)",
        "",
        "## Config of the study",
        "",
        "```yaml",
        config.rstrip(),
        "```",
        "",
    ]
    (args.out / "study.md").write_text("\n".join(lines))
    print(f"record written to {args.out}: {len(figures)} figures, claims.md, study.md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
