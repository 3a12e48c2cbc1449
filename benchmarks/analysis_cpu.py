"""Analysis CPU seconds of a run's snapshots, the per-job chain of an older checkout against this one.

Each stage is one `python -m forcespace` process, as a Snakemake job runs it (its script directive
starts a Python of its own), timed by /usr/bin/time (user + system CPU seconds, start-up included).
The older chain (`--before SRC`, a checkout's src/): tile, clusters, one coarse-grain and one
potential job per l_bin, on the run's sim.nc. This one: per strain segment tile, clusters and one
coarse-segment for every l_bin, then join-clusters and one potential-run for every l_bin.

    python benchmarks/analysis_cpu.py --before /path/to/old/src --l-bin 1.1 0.2 \
        --out /tmp/cpu SEG0.nc,SEG1.nc,... [another run's segments ...]

Each run is given by its segment files (results/sim/seg{k}/{key}.nc), joined first into its sim.nc
(join-segments, not counted: both layouts have that job), which the older chain reads.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent


def timed(argv, src, log) -> float:
    """CPU seconds (user + system) of `python -m forcespace ARGV` with PYTHONPATH `src`."""
    with tempfile.NamedTemporaryFile("r") as out:
        timer = ["/usr/bin/time", "-f", "%U %S", "-o", out.name]
        cmd = [*timer, sys.executable, "-m", "forcespace", *map(str, argv)]
        done = subprocess.run(cmd, env=dict(os.environ, PYTHONPATH=str(src)), capture_output=True, text=True)
        log.write(done.stdout + done.stderr)
        if done.returncode:
            raise SystemExit(f"{' '.join(map(str, argv))} failed:\n{done.stderr[-2000:]}")
        user, system = out.read().split()[-2:]
    return float(user) + float(system)


def before(sim, l_bins, src, d, log) -> dict:
    cost = {"tile": timed(["tile", sim, "--out", d / "tiles.nc"], src, log)}
    cost["clusters"] = timed(["clusters", sim, d / "tiles.nc", "--out", d / "clusters.nc"], src, log)
    cost["coarse"] = cost["potential"] = 0.0
    for lb in l_bins:
        coarse = d / f"coarse{lb}.nc"
        cost["coarse"] += timed(["coarse-grain", d / "tiles.nc", "--l-bin", lb, "--out", coarse], src, log)
        cost["potential"] += timed(
            ["potential", coarse, "--tiles", d / "tiles.nc", "--out", d / f"potential{lb}.nc"], src, log
        )
    return cost


def after(segments, l_bins, src, d, log) -> dict:
    cost = dict.fromkeys(("tile", "clusters", "coarse", "potential"), 0.0)
    ks = range(len(segments))
    for k, seg in enumerate(segments):
        cost["tile"] += timed(["tile", seg, "--out", d / f"tiles{k}.nc"], src, log)
        cost["clusters"] += timed(
            ["clusters", seg, d / f"tiles{k}.nc", "--out", d / f"clusters{k}.nc"], src, log
        )
        cost["coarse"] += timed(
            ["coarse-segment", d / f"tiles{k}.nc", "--l-bin", *l_bins, "--seed", 1, "--dh", 0.05,
             "--h-max", 5.0, "--null-seed", 1, "--null-realizations", 20, "--out", d / f"cs{k}.nc"], src, log,
        )  # fmt: skip
    clusters = [d / f"clusters{k}.nc" for k in ks]
    cost["clusters"] += timed(["join-clusters", *clusters, "--out", d / "clusters.nc"], src, log)
    cost["potential"] = timed(
        ["potential-run", *(d / f"cs{k}.nc" for k in ks), "--l-bin", *l_bins, "--seed", 1,
         "--out", *(d / f"potential{lb}.nc" for lb in l_bins),
         "--out-coarse", *(d / f"coarse{lb}.nc" for lb in l_bins)], src, log,
    )  # fmt: skip
    return cost


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="a run's segment files, comma-separated, in order")
    parser.add_argument("--before", type=Path, required=True, help="src/ of the older checkout")
    parser.add_argument("--l-bin", nargs="+", required=True)
    parser.add_argument("--out", type=Path, required=True, help="working directory")
    args = parser.parse_args()
    print("| run | chain | tile | clusters | coarse | potential | total CPU s |")
    print("|---|---|---|---|---|---|---|")
    args.out.mkdir(parents=True, exist_ok=True)
    with open(args.out / "analysis_cpu.log", "a") as log:
        for run in args.runs:
            segments = [Path(p) for p in run.split(",")]
            name = segments[0].stem
            joined = args.out / name / "sim.nc"
            joined.parent.mkdir(parents=True, exist_ok=True)
            # the run's sim.nc, as join_segments makes it (a cost of both layouts, not counted)
            subprocess.run(
                [sys.executable, "-m", "forcespace", "join-segments", *segments, "--out", joined],
                env=dict(os.environ, PYTHONPATH=str(HERE / "src")), check=True, capture_output=True,
            )  # fmt: skip
            for chain, src, inputs in (("before", args.before, joined), ("after", HERE / "src", segments)):
                d = args.out / name / chain
                d.mkdir(parents=True, exist_ok=True)
                cost = (before if chain == "before" else after)(inputs, args.l_bin, src, d, log)
                cells = " | ".join(f"{cost[k]:.1f}" for k in ("tile", "clusters", "coarse", "potential"))
                print(
                    f"| {name} ({len(segments)} segments) | {chain} | {cells} | {sum(cost.values()):.1f} |",
                    flush=True,
                )
    return 0


if __name__ == "__main__":
    sys.exit(main())
