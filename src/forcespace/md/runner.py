"""Find the LAMMPS executable and run it; a failed run raises with the tail of its log."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path


class LammpsError(RuntimeError):
    """`lmp` is missing or a run failed; the message carries the tail of the LAMMPS log."""


def find_lmp(lmp: str | None = None) -> str:
    """Path of `lmp`: the argument, $FORCESPACE_LMP, `lmp` on PATH, or beside this Python."""
    candidates = [lmp] if lmp else [os.environ.get("FORCESPACE_LMP"), "lmp",
                                     str(Path(sys.executable).parent / "lmp")]  # fmt: skip
    for cand in filter(None, candidates):
        found = shutil.which(cand)
        if found:
            return found
    tried = ", ".join(c for c in candidates if c)
    raise LammpsError(
        f"LAMMPS executable not found (tried {tried}); "
        "install lammps (pip 'lammps[mpi]') or set FORCESPACE_LMP"
    )


def lammps_env() -> dict:
    """Environment for `lmp` from the pip wheel: its MPI library lives in the venv's lib/."""
    env = dict(os.environ)
    lib = str(Path(sys.executable).parent.parent / "lib")
    env["LD_LIBRARY_PATH"] = ":".join(filter(None, [lib, env.get("LD_LIBRARY_PATH")]))
    env.setdefault("OMP_NUM_THREADS", "1")
    return env


def tail(path, lines: int = 30) -> str:
    path = Path(path)
    if not path.exists():
        return f"(no log at {path})"
    return "\n".join(path.read_text(errors="replace").splitlines()[-lines:])


def run_lammps(
    input_file,
    log_file,
    variables: dict | None = None,
    cwd=None,
    lmp: str | None = None,
    timeout: float | None = None,
    tables: list | None = None,
) -> Path:
    """Run `lmp -in input_file -log log_file -var K V ...`; return the log path.

    `tables` lists (path, keyword) of pair tables to validate first: LAMMPS reads a non-finite
    table value without complaint and fails only when the atoms blow up. Raises LammpsError with
    the last lines of the LAMMPS log (and of its screen output) when the executable is missing,
    the run fails, or it does not reach the end of the input.
    """
    from forcespace.md.table import read_table

    for path, keyword in tables or []:
        read_table(path, keyword)
    exe = find_lmp(lmp)
    log_file = Path(log_file).resolve()
    cmd = [exe, "-in", str(Path(input_file).resolve()), "-log", str(log_file), "-screen", "none", "-nocite"]
    for key, value in (variables or {}).items():
        cmd += ["-var", str(key), str(value)]
    try:
        proc = subprocess.run(cmd, cwd=cwd, env=lammps_env(), capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired as err:
        raise LammpsError(f"LAMMPS timed out after {timeout} s: {' '.join(cmd)}\n{tail(log_file)}") from err
    log_text = log_file.read_text(errors="replace") if log_file.exists() else ""
    if proc.returncode != 0 or re.search(r"^ERROR", log_text, re.M) or "Total wall time" not in log_text:
        screen = "\n".join((proc.stdout + proc.stderr).splitlines()[-10:])
        raise LammpsError(
            f"LAMMPS failed (exit code {proc.returncode}): {' '.join(cmd)}\n"
            f"--- tail of {log_file} ---\n{tail(log_file)}\n--- screen ---\n{screen}"
        )
    return log_file
