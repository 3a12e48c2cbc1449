"""python -m forcespace STAGE ...: every workflow stage on files, with the code the rules use.

Each stage lives in its own module, which defines `add_arguments(parser)` and `run(args) -> int`
and whose docstring's first line is the stage's help. Modules are imported only when their stage
runs, so one stage's dependencies never slow or break another's.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from forcespace.io import COMMAND

STAGES = {
    "simulate": "forcespace.suspension.cli",
    "import-lfdem": "forcespace.lfdem",
    "flowcurve": "forcespace.rheology.cli_flowcurve",
    "meanfield": "forcespace.rheology.cli_meanfield",
    "shear-rate-pdf": "forcespace.rheology.cli_shear_rate_pdf",
    "tile": "forcespace.tiling_cli",
    "clusters": "forcespace.clustering_cli",
    "coarse-grain": "forcespace.coarse",
    "potential": "forcespace.potential_cli",
    "lammps-input": "forcespace.md.inputs",
    "md-trajectory": "forcespace.md.trajectory",
    "md-state": "forcespace.md.state",
    "claims": "forcespace.claims.cli",
}


class UserError(Exception):
    """Bad input from the user: printed as one line, exit code 2."""


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    top = argparse.ArgumentParser(prog="python -m forcespace", description=__doc__.splitlines()[0])
    top.add_argument("stage", choices=sorted(STAGES), help="the stage to run")
    if not argv or argv[0] in ("-h", "--help") or argv[0] not in STAGES:
        top.parse_args(argv[:1] or ["--help"])
        return 2
    module = importlib.import_module(STAGES[argv[0]])
    parser = argparse.ArgumentParser(
        prog=f"python -m forcespace {argv[0]}",
        description=(module.__doc__ or "").strip(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    module.add_arguments(parser)
    args = parser.parse_args(argv[1:])
    token = COMMAND.set([str(a) for a in argv])
    try:
        return int(module.run(args) or 0)
    except (UserError, ValueError, FileNotFoundError, PermissionError) as err:
        print(f"forcespace {argv[0]}: error: {err}", file=sys.stderr)
        return 2
    finally:
        COMMAND.reset(token)
