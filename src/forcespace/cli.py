"""python -m forcespace STAGE ...: every workflow stage on files, with the code the rules use.

Each paper stage is a package whose `cli.py` holds `COMMANDS`: for each command, the function that
adds its arguments and the function that runs it (its docstring is the command's help). A stage's
package is imported only when one of its commands runs, so one stage's dependencies never slow or
break another's.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from forcespace.errors import UserError
from forcespace.io import COMMAND

#: command -> the stage package whose cli.py runs it
STAGES = {
    "simulate": "forcespace.simulate.cli",
    "import-lfdem": "forcespace.simulate.cli",
    "join-segments": "forcespace.simulate.cli",
    "flowcurve": "forcespace.rheology.cli",
    "meanfield": "forcespace.rheology.cli",
    "shear-rate-pdf": "forcespace.rheology.cli",
    "tile": "forcespace.tiling.cli",
    "clusters": "forcespace.clusters.cli",
    "coarse-grain": "forcespace.potential.cli",
    "potential": "forcespace.potential.cli",
    "lammps-input": "forcespace.md.cli",
    "md-run": "forcespace.md.cli",
    "md-trajectory": "forcespace.md.cli",
    "md-state": "forcespace.md.cli",
    "md-bisect": "forcespace.md.cli",
    "claims": "forcespace.claims.cli",
    "claims-seeds": "forcespace.claims.cli",
    "compare": "forcespace.compare",
    "store-export": "forcespace.store.cli",
    "store-import": "forcespace.store.cli",
    "store-size": "forcespace.store.cli",
}


def command_parser(name: str) -> tuple[argparse.ArgumentParser, object]:
    """The argument parser of one command and the function that runs it."""
    add_arguments, run = importlib.import_module(STAGES[name]).COMMANDS[name]
    parser = argparse.ArgumentParser(
        prog=f"python -m forcespace {name}",
        description=(run.__doc__ or "").strip(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_arguments(parser)
    return parser, run


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    top = argparse.ArgumentParser(prog="python -m forcespace", description=__doc__.splitlines()[0])
    top.add_argument("stage", choices=sorted(STAGES), help="the stage to run")
    if not argv or argv[0] in ("-h", "--help") or argv[0] not in STAGES:
        top.parse_args(argv[:1] or ["--help"])
        return 2
    parser, run = command_parser(argv[0])
    args = parser.parse_args(argv[1:])
    token = COMMAND.set([str(a) for a in argv])
    try:
        return int(run(args) or 0)
    except (UserError, ValueError, FileNotFoundError, PermissionError) as err:
        print(f"forcespace {argv[0]}: error: {err}", file=sys.stderr)
        return 2
    finally:
        COMMAND.reset(token)
