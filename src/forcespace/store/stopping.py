"""Stopping a study's Snakemake runs so that the store loses nothing (docs/design.md "The study store").

A working stretch ends before its segments do. A segment that finishes stores whole (no
checkpoint to carry, nothing to run again), so a stop may first drain: SIGTERM tells Snakemake to
start no new job and to exit when its running ones have finished, each recorded as done; what has
not finished within the drain's time is stopped hard. Snakemake goes first, and hard (SIGKILL):
once its running jobs are stopped, a Snakemake not draining (--keep-going) would start the next
job at once. Then each `simulate` job gets SIGTERM: it writes its checkpoint at the next step and
exits, and the store carries that checkpoint (kind `checkpoint`). Every other job (an analysis, a
bisection and its LAMMPS) is stopped too; its outputs are incomplete, and it runs again after the
import. Processes are found by their working directory (Linux /proc): everything running below
`root`.
"""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path


def _ancestors() -> set[int]:
    """This process and its parents (a shell started below the root is not stopped)."""
    pids, pid = set(), os.getpid()
    while pid > 1:
        pids.add(pid)
        try:
            pid = int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            break
    return pids


def processes_below(root) -> dict[int, list[str]]:
    """{pid: argv} of the processes whose working directory is `root` or below it, but this one and
    its parents."""
    root, own = Path(root).resolve(), _ancestors()
    found = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) in own:
            continue
        try:
            cwd = Path(os.readlink(entry / "cwd"))
            argv = (entry / "cmdline").read_bytes().split(b"\0")
        except OSError:  # gone, or another user's
            continue
        if cwd == root or root in cwd.parents:
            found[int(entry.name)] = [a.decode(errors="replace") for a in argv if a]
    return found


def is_snakemake(argv: list[str]) -> bool:
    """Snakemake itself: its executable, run directly or by a Python interpreter."""
    return any(Path(a).name == "snakemake" for a in argv[:2])


def is_simulate(argv: list[str]) -> bool:
    """A `simulate` job: the rule's script (.snakemake/scripts/...simulate.py), or the stage itself."""
    return any(a.endswith("simulate.py") for a in argv[:2]) or argv[1:4] == ["-m", "forcespace", "simulate"]


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie (exited, not reaped by its killed parent) is done
        return (Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]) != "Z"
    except OSError:
        return False


def _signal(pid: int, sig: int) -> None:
    try:
        os.kill(pid, sig)
    except ProcessLookupError:
        pass


def _wait(pids, seconds: float) -> list[int]:
    """The pids still alive after waiting up to `seconds` for them to exit."""
    end = time.monotonic() + seconds
    left = [p for p in pids if _alive(p)]
    while left and time.monotonic() < end:
        time.sleep(0.2)
        left = [p for p in left if _alive(p)]
    return left


def drain(root, within: float, log=print) -> list[int]:
    """Let the Snakemake runs below `root` finish the jobs they are running, starting none (SIGTERM:
    Snakemake's own graceful exit), for up to `within` s (wall time). Returns the pids (k,) of the
    Snakemakes still running then."""
    snakemakes = [p for p, argv in processes_below(root).items() if is_snakemake(argv)]
    for pid in snakemakes:
        _signal(pid, signal.SIGTERM)
    left = _wait(snakemakes, within)
    log(
        f"drained below {root}: {len(snakemakes) - len(left)} of {len(snakemakes)} snakemake runs "
        "finished their jobs"
    )
    return left


def stop_study(root, wait: float = 300.0, finish_within: float = 0.0, log=print) -> dict:
    """Stop every Snakemake run below `root` and its jobs: first, for `finish_within` s, no new job
    and the running ones left to finish (`drain`); then Snakemake with SIGKILL, each simulate job
    with SIGTERM, allowed `wait` s for its checkpoint (an N = 2000 step takes 0.1 s, its checkpoint
    1 s), then every other process below `root` (SIGTERM, SIGKILL after 10 s), and Snakemake's
    locks removed. Times in s (wall time). Returns {"snakemake", "simulate", "other",
    "unfinished"}: lists (k,) of the pids of each kind stopped after the drain, the last the
    simulate jobs that did not exit in `wait` (killed: they lose what they ran since their last
    timed checkpoint)."""
    if finish_within > 0:
        drain(root, finish_within, log)
    procs = processes_below(root)
    snakemakes = [p for p, argv in procs.items() if is_snakemake(argv)]
    for pid in snakemakes:
        _signal(pid, signal.SIGKILL)
    _wait(snakemakes, 10)
    procs = processes_below(root)  # what the Snakemakes had started, now on their own
    simulates = [p for p, argv in procs.items() if is_simulate(argv)]
    for pid in simulates:
        _signal(pid, signal.SIGTERM)
    unfinished = _wait(simulates, wait)
    others = [p for p in processes_below(root) if p not in simulates or p in unfinished]
    for pid in others:
        _signal(pid, signal.SIGTERM)
    for pid in _wait(others, 10):
        _signal(pid, signal.SIGKILL)
    for lock in Path(root).glob("**/.snakemake/locks/*"):
        lock.unlink()
    log(
        f"stopped below {root}: {len(snakemakes)} snakemake, {len(simulates)} simulate jobs "
        f"(checkpointed; {len(unfinished)} did not exit in {wait:g} s and were killed), "
        f"{len(others) - len(unfinished)} other processes"
    )
    return {"snakemake": snakemakes, "simulate": simulates, "other": others, "unfinished": unfinished}
