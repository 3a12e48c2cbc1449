"""Speed against error of the claim statistics (issue 12, item 3): CPU hours per resolved claim part.

    python benchmarks/claims_cost.py --study DIR [--configfile sweeps/claims.yaml] [--other-n DIR2]
        [--measure PHI,SIGMA ...] [--md FILE]
    python benchmarks/claims_cost.py --quick          # a study of its own, 2 x 2 state points (2 min)

DIR is a worktree that ran the claims study (`snakemake --configfile sweeps/claims.yaml`): its
results/ and its config (DIR/config.yaml and each --configfile, relative to DIR, over the schema's
defaults). DIR2 holds sim.nc files (phi{phi}_sigma{sigma}.nc) of some of its state points at another
N. The method is the docstring of benchmarks/_claims_cost_lib.py; the tables replace those of the
record (--md, default benchmarks/claims_cost.md; in --quick mode a file in the work folder).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import _claims_cost_lib as lib

HERE = Path(__file__).resolve().parent


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", type=Path, help="worktree of the claims study (its results/ and config.yaml)")
    ap.add_argument("--configfile", nargs="*", default=[], help="the study's config files, relative to it")
    ap.add_argument(
        "--other-n", type=Path, help="folder of sim.nc files at another N, phi{phi}_sigma{sigma}.nc"
    )
    ap.add_argument("--measure", nargs="*", metavar="PHI,SIGMA",
                    type=lambda t: tuple(float(x) for x in t.split(",")),
                    help="state points whose V* is recomputed on every subset (default: every run of "
                    "claims.phi_cst and phi_dst; the others keep the study's potential.nc)")  # fmt: skip
    ap.add_argument("--work", type=Path, default=HERE / "out" / "claims_cost", help="scratch folder")
    ap.add_argument("--md", type=Path, help="markdown record to write (default benchmarks/claims_cost.md)")
    ap.add_argument("--quick", action="store_true", help="a 2 x 2 study of its own at N = 64 (and 32)")
    args = ap.parse_args(argv)
    if args.quick:
        args.work = args.work / "quick"
        args.study, args.configfile = lib.make_quick_study(args.work / "study")
        args.other_n = args.other_n or args.work / "study" / "other_n"
        args.md = args.md or args.work / "claims_cost.md"
    elif args.study is None:
        ap.error("--study is required (or --quick)")
    study, seconds = lib.measure(args.study, args.configfile, args.work, args.other_n, args.measure)
    text = lib.report(study, seconds)
    print(text)
    md = args.md or HERE / "claims_cost.md"
    header = "# Claim statistics: speed against error\n\n" + lib.__doc__.split("\n\n", 1)[1]
    lib.write_md(md, text, header)
    print(f"\n-> {md}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
