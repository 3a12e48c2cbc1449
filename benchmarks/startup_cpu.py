"""Start-up against work: the CPU seconds of each analysis job of a run, split where the stage's work
begins.

Each job is one `python -m forcespace` process with the flags its rule gives (workflow/scripts/
_common.py `stage_args` on the config), as a Snakemake job runs it: tile, clusters and coarse-segment
per strain segment, then join-segments, join-clusters and potential-run per run. A small driver
process builds the command's parser (which imports its stage), parses the flags, reads its own CPU
time (user + system, the interpreter's start included): that is the start-up; then it runs the
command, and the rest of its CPU time is the work, including any import the work makes when it needs
it. The Snakemake script preamble (snakemake's own imports, about 0.2 s a job) is not in either.

    python benchmarks/startup_cpu.py --src /path/to/src --l-bin 1.1 0.2 --out /tmp/startup \
        --repeat 3 SEG0.nc,SEG1.nc,... [another run's segments ...]

`--src` chooses the checkout measured (its src/), so that two checkouts are measured in one invocation;
the median of `--repeat` runs of each job is printed.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(HERE / "workflow" / "scripts"))

from _common import stage_args, stage_params  # noqa: E402

from forcespace import schema  # noqa: E402

#: run in the measured process: start-up is its CPU time when the command is about to run
DRIVER = """
import json, os, sys
from forcespace.cli import command_parser, main
parser, _ = command_parser(sys.argv[2])
parser.parse_args(sys.argv[3:])
t = os.times()
start = t.user + t.system
code = main(sys.argv[2:])
t = os.times()
with open(sys.argv[1], "w") as out:
    json.dump({"startup": start, "work": t.user + t.system - start, "modules": sorted(sys.modules)}, out)
sys.exit(code)
"""

#: the imports alone: a process that imports every module a job had when it ended
IMPORTS = """
import importlib, json, os, sys
for name in json.load(open(sys.argv[1]))["modules"]:
    if name != "__main__" and name not in sys.modules:
        try:
            importlib.import_module(name)
        except Exception:  # a module that only its parent can import (e.g. a backport shim)
            pass
t = os.times()
print(t.user + t.system)
"""

RULES = ("tile", "clusters_segment", "coarse_grain", "join_segments", "clusters", "potential")


def measure(argv, src, out: Path, log) -> dict:
    """Start-up and work CPU seconds of `python -m forcespace ARGV` with PYTHONPATH `src`."""
    record = out / "cpu.json"  # the last job's, which `imports` reads
    cmd = [sys.executable, "-c", DRIVER, str(record), *map(str, argv)]
    done = subprocess.run(cmd, env=dict(os.environ, PYTHONPATH=str(src)), capture_output=True, text=True)
    log.write(done.stdout + done.stderr)
    if done.returncode:
        raise SystemExit(f"{' '.join(map(str, argv))} failed:\n{done.stderr[-2000:]}")
    return json.loads(record.read_text())


def imports(out: Path, src) -> float:
    """CPU seconds of importing the modules of the job last measured in `out` (its import floor)."""
    cmd = [sys.executable, "-c", IMPORTS, str(out / "cpu.json")]
    done = subprocess.run(cmd, env=dict(os.environ, PYTHONPATH=str(src)), capture_output=True, text=True)
    return float(done.stdout.split()[-1])


def jobs(segments: list[Path], config: dict, l_bins: list[str], d: Path) -> list[tuple[str, list]]:
    """(rule, argv) of every analysis job of one run, in the order Snakemake can run them."""
    pot = config["potential"]
    counts = [f"--{k.replace('_', '-')}={pot[k]}" for k in ("dh", "h_max", "null_seed", "null_realizations")]
    coarse = stage_args("coarse_grain", stage_params(config, "coarse_grain"))
    tile = stage_args("tile", stage_params(config, "tile"))
    clusters = stage_args("clusters", stage_params(config, "clusters"))
    potential = stage_args("potential", stage_params(config, "potential"))
    out = []
    for k, seg in enumerate(segments):
        tiles = d / f"tiles{k}.nc"
        out.append(("tile", ["tile", seg, *tile, "--out", tiles]))
        out.append(("clusters_segment", ["clusters", seg, tiles, *clusters, "--out", d / f"clusters{k}.nc"]))
        argv = ["coarse-segment", tiles, "--l-bin", *l_bins, *coarse, *counts, "--out", d / f"cs{k}.nc"]
        out.append(("coarse_grain", argv))
    ks = range(len(segments))
    out.append(("join_segments", ["join-segments", *segments, "--out", d / "sim.nc"]))
    out.append(
        ("clusters", ["join-clusters", *(d / f"clusters{k}.nc" for k in ks), "--out", d / "clusters.nc"])
    )
    argv = ["potential-run", *(d / f"cs{k}.nc" for k in ks), "--l-bin", *l_bins, *coarse, *potential]
    argv += ["--out", *(d / f"potential{lb}.nc" for lb in l_bins)]
    argv += ["--out-coarse", *(d / f"coarse{lb}.nc" for lb in l_bins)]
    out.append(("potential", argv))
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="a run's segment files, comma-separated, in order")
    parser.add_argument("--src", type=Path, default=HERE / "src", help="src/ of the checkout measured")
    parser.add_argument("--config", type=Path, nargs="+", default=[HERE / "config.yaml"], help="its layers")
    parser.add_argument("--l-bin", nargs="+", help="the l_bin values (default: the config's)")
    parser.add_argument("--repeat", type=int, default=3, help="runs of each job (the median is printed)")
    parser.add_argument("--out", type=Path, required=True, help="working directory")
    parser.add_argument("--label", default="", help="a name for the checkout in the table")
    parser.add_argument(
        "--imports", action="store_true", help="also the CPU of importing each job's modules alone (median)"
    )
    args = parser.parse_args()
    config = schema.config(*args.config)
    l_bins = args.l_bin or [str(v) for v in config["coarse"]["l_bin"]]
    extra = " imports the job needs CPU s |" if args.imports else ""
    print(f"| run | checkout | rule | jobs | start-up CPU s | work CPU s | total CPU s |{extra}")
    print("|---|---|---|---|---|---|---|" + ("---|" if args.imports else ""))
    args.out.mkdir(parents=True, exist_ok=True)
    with open(args.out / "startup_cpu.log", "a") as log:
        for run in args.runs:
            segments = [Path(p) for p in run.split(",")]
            name = segments[0].stem
            d = args.out / name
            d.mkdir(parents=True, exist_ok=True)
            cost = {rule: [0.0, 0.0, 0, 0.0] for rule in RULES}
            for rule, argv in jobs(segments, config, l_bins, d):
                runs = [measure(argv, args.src, d, log) for _ in range(args.repeat)]
                cost[rule][0] += statistics.median(r["startup"] for r in runs)
                cost[rule][1] += statistics.median(r["work"] for r in runs)
                cost[rule][2] += 1
                if args.imports:
                    cost[rule][3] += statistics.median(imports(d, args.src) for _ in range(args.repeat))
            cost["**all**"] = [sum(c[i] for c in cost.values()) for i in range(4)]
            for rule, (startup, work, n, floor) in cost.items():
                cells = f"{n} | {startup:.2f} | {work:.2f} | {startup + work:.2f} |"
                cells += f" {floor:.2f} |" if args.imports else ""
                print(f"| {name} | {args.label} | {rule} | {cells}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
