"""python -m forcespace STAGE ...: every workflow stage on files, with the code the rules use.

Each paper stage is a package whose `cli.py` holds `COMMANDS`: for each command, the function that
adds its arguments and the function that runs it (its docstring is the command's help). A stage's
package is imported only when one of its commands runs, so one stage's dependencies never slow or
break another's: a job's start-up is the imports of its own stage (tests/test_cli.py checks it).
"""

from __future__ import annotations

import argparse
import importlib
import sys
import textwrap

from forcespace import __version__
from forcespace.errors import UserError

#: command -> the stage package whose cli.py runs it
STAGES = {
    "simulate": "forcespace.simulate.cli",
    "import-lfdem": "forcespace.simulate.lfdem.cli",
    "join-segments": "forcespace.simulate.cli",
    "flowcurve": "forcespace.rheology.cli",
    "meanfield": "forcespace.rheology.cli",
    "shear-rate-pdf": "forcespace.rheology.cli",
    "tile": "forcespace.tiling.cli",
    "join-tiles": "forcespace.tiling.cli",
    "clusters": "forcespace.clusters.cli",
    "join-clusters": "forcespace.clusters.cli",
    "coarse-grain": "forcespace.potential.cli",
    "coarse-segment": "forcespace.potential.cli",
    "potential": "forcespace.potential.cli",
    "potential-run": "forcespace.potential.cli",
    "lammps-input": "forcespace.md.cli",
    "md-run": "forcespace.md.cli",
    "md-trajectory": "forcespace.md.cli",
    "md-state": "forcespace.md.cli",
    "md-bisect": "forcespace.md.cli",
    "claims": "forcespace.claims.cli",
    "claims-seeds": "forcespace.claims.cli",
    "compare": "forcespace.compare",
    "check-config": "forcespace.configcheck",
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


def summary(name: str) -> str:
    """What a command does, in a line: the first sentence of its help (its run function's
    docstring), up to its colon when longer than a line and the colon's head says enough."""
    run = importlib.import_module(STAGES[name]).COMMANDS[name][1]
    paragraph = " ".join((run.__doc__ or "").strip().split("\n\n")[0].split())
    sentence = paragraph.split(". ")[0].rstrip(".")
    head = sentence.split(": ")[0]
    return head if len(sentence) > 100 and len(head) >= 30 else sentence


def _stage_list() -> str:
    """Every command with its one line, in the workflow's order (the --help epilog)."""
    width = max(map(len, STAGES)) + 2
    lines = []
    for name in STAGES:
        try:
            text = summary(name)
        except ImportError as err:  # one stage's missing dependency leaves the others listed
            text = f"(unavailable here: {err})"
        lines += textwrap.wrap(
            text, width + 102, initial_indent=f"  {name:<{width}}", subsequent_indent=" " * (width + 2)
        )
    return "stages:\n" + "\n".join(lines) + "\n\n`python -m forcespace STAGE --help` gives a stage's options."


def main(argv: list[str] | None = None) -> int:
    """Run `python -m forcespace STAGE ...` with `argv` (default sys.argv[1:]): the stage's exit code, or 2
    for a bad or missing stage and for a user error (printed without a traceback)."""
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] in ("-h", "--help", "--version") or argv[0] not in STAGES:
        top = argparse.ArgumentParser(
            prog="python -m forcespace",
            description=__doc__.splitlines()[0],
            epilog=_stage_list() if argv[:1] in ([], ["-h"], ["--help"]) else None,
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        top.add_argument("--version", action="version", version=f"forcespace {__version__}")
        top.add_argument("stage", choices=list(STAGES), metavar="STAGE", help="the stage to run (below)")
        top.parse_args(argv[:1] or ["--help"])
        return 2
    parser, run = command_parser(argv[0])
    args = parser.parse_args(argv[1:])
    from forcespace.io import COMMAND  # with xarray: what a stage's files need, not its --help

    token = COMMAND.set([str(a) for a in argv])
    try:
        return int(run(args) or 0)
    except (UserError, ValueError, FileNotFoundError, PermissionError) as err:
        print(f"forcespace {argv[0]}: error: {err}", file=sys.stderr)
        return 2
    finally:
        COMMAND.reset(token)
