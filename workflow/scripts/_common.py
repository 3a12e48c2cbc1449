"""Shared by the rule scripts: send output to the rule's log and run a forcespace stage."""

from __future__ import annotations

import contextlib
import sys


@contextlib.contextmanager
def logged(snakemake):
    """Redirect stdout and stderr to the rule's log file (line-buffered)."""
    log = snakemake.log[0] if snakemake.log else None
    if log is None:
        yield
        return
    with (
        open(log, "a", buffering=1) as handle,
        contextlib.redirect_stdout(handle),
        contextlib.redirect_stderr(handle),
    ):
        yield


def run_stage(argv: list[str]) -> None:
    """Run `python -m forcespace ARGV` in-process; a non-zero exit fails the rule."""
    from forcespace.cli import main

    argv = [str(a) for a in argv]
    print("forcespace", " ".join(argv), flush=True)
    code = main(argv)
    if code:
        sys.exit(code)
