"""Find the LAMMPS executable and run it; a failed run raises with the tail of its log.

Everything is resolved when a run starts, in the running interpreter's environment (the venv, or
the rule's conda environment under `--sdm conda`): the executable (`find_lmp`) and the library path
of the pip wheel's MPI (`lammps_env`). `run_md` is the `md-run` stage: one NVT run of an in.lmp
written by `lammps-input`, turned into the run's netCDF file.
"""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

from forcespace.errors import UserError
from forcespace.schema import default


class LammpsError(RuntimeError):
    """`lmp` is missing or a run failed; the message carries the tail of the LAMMPS log."""


#: names of the LAMMPS executable: the pip wheel's and CMake's `lmp`; conda-forge's package installs
#: `lmp_serial` (nompi builds) or `lmp_mpi` (MPI builds)
LMP_NAMES = ("lmp", "lmp_serial", "lmp_mpi")


def find_lmp(lmp: str | None = None) -> str:
    """Path of the LAMMPS executable: the argument, else $FORCESPACE_LMP, else the first of
    LMP_NAMES on PATH or beside this Python (the pip wheel's `lmp` in a venv that is not activated)."""
    here = Path(sys.executable).parent
    by_name = [c for name in LMP_NAMES for c in (name, str(here / name))]
    candidates = [lmp] if lmp else [os.environ.get("FORCESPACE_LMP"), *by_name]
    for cand in filter(None, candidates):
        found = shutil.which(cand)
        if found:
            return found
    tried = ", ".join(c for c in candidates if c)
    raise LammpsError(
        f"LAMMPS executable not found (tried {tried}); "
        "install lammps (pip 'lammps[mpi]') or set FORCESPACE_LMP"
    )


def lammps_env(threads: int = default("md.threads")) -> dict:
    """Environment for `lmp` from the pip wheel: its MPI library lives in the venv's lib/; OpenMP
    threads as asked (the schema's md.threads, one unless a run has cores to itself)."""
    env = dict(os.environ)
    lib = str(Path(sys.executable).parent.parent / "lib")
    env["LD_LIBRARY_PATH"] = ":".join(filter(None, [lib, env.get("LD_LIBRARY_PATH")]))
    env["OMP_NUM_THREADS"] = str(threads)
    return env


def tail(path, lines: int = 30) -> str:
    """The last `lines` lines of the text file `path` (a LAMMPS log or screen output), or a note that it is
    missing."""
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
    threads: int = default("md.threads"),
) -> Path:
    """Run `lmp -in input_file -log log_file -var K V ...`; return the log path.

    `tables` lists (path, keyword) of pair tables to validate first: LAMMPS reads a non-finite
    table value without complaint and fails only when the atoms blow up. Raises LammpsError with
    the last lines of the LAMMPS log (and of its screen output) when the executable is missing,
    the run fails, or it does not reach the end of the input. `threads` > 1 runs the OPENMP
    package's styles (`-sf omp -pk omp threads`; the pip wheel's `lmp` is built with it).

    The tables' radii (n,) in h* and energies in units of V* are checked by `table.read_table`.
    """
    from forcespace.md.table import read_table

    for path, keyword in tables or []:
        read_table(path, keyword)
    exe = find_lmp(lmp)
    log_file = Path(log_file).resolve()
    cmd = [exe, "-in", str(Path(input_file).resolve()), "-log", str(log_file), "-screen", "none", "-nocite"]
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise UserError(f"md threads must be an integer >= 1, got {threads!r}")
    if threads > 1:
        cmd += ["-sf", "omp", "-pk", "omp", str(threads)]
    for key, value in (variables or {}).items():
        cmd += ["-var", str(key), str(value)]
    try:
        proc = subprocess.run(
            cmd, cwd=cwd, env=lammps_env(threads), capture_output=True, text=True, timeout=timeout
        )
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


def _positive(option: str, value) -> str:
    """`value` as LAMMPS gets it (its text, unchanged: the log's `forcespace: run` line records it)."""
    text = str(value)
    try:
        number = float(text)
    except ValueError:
        number = math.nan
    if not (math.isfinite(number) and number > 0):
        raise UserError(f"{option} must be a positive number, got {text!r}")
    return text


def run_md(
    input_file,
    out,
    log_file,
    n_particles: int,
    temperature,
    anneal_rate=None,
    table=None,
    work=None,
    lmp: str | None = None,
    seed: int | None = None,
) -> Path:
    """One NVT run of a `lammps-input` in.lmp under LAMMPS, turned into the run's netCDF file.

    Runs `lmp -in input_file -log log_file -var N n_particles -var T_star temperature
    [-var anneal_rate anneal_rate] [-var seed seed] -var table table -var dump WORK/traj.dump` in
    the current folder (with `lammps_env`; the pair table is checked first), then converts the dump
    and log as `md-trajectory WORK/traj.dump --log log_file --input input_file --out out` does and
    removes WORK. WORK defaults to `work_<out stem>` beside `out`; left over from a failed run it is
    replaced, but a folder holding anything but `traj.dump` is refused. `temperature` (eps_well)
    and `anneal_rate` (eps_well/tau) reach LAMMPS as written; N and T* are checked against the
    input's protocol first (`inputs.check_state`). `seed` (an integer >= 1, default the in.lmp's)
    seeds the random positions and, plus 1, the velocities: one replica of the run. The table
    defaults to the `pair.table` beside the input. Raises UserError on bad arguments and
    LammpsError when LAMMPS is missing or fails (with the tail of its log); returns the path of `out`.

    OUT holds position (frame, particle, xy) in h* and the thermo series on (sample,) in eps_well and tau
    (docs/contracts.md "MD runs").
    """
    from forcespace.io import check_writable
    from forcespace.md.inputs import check_state, read_input_parameters
    from forcespace.md.trajectory import convert

    if isinstance(n_particles, bool) or not isinstance(n_particles, int) or n_particles <= 0:
        raise UserError(f"--n-particles must be a positive integer, got {n_particles!r}")
    variables = {"N": n_particles, "T_star": _positive("--temperature", temperature)}
    if anneal_rate is not None:
        variables["anneal_rate"] = _positive("--anneal-rate", anneal_rate)
    if seed is not None:
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 1:
            raise UserError(f"--seed must be an integer >= 1 (a LAMMPS seed), got {seed!r}")
        variables["seed"] = seed
    if not Path(input_file).is_file():
        raise UserError(f"input {str(input_file)!r} does not exist (an in.lmp written by lammps-input)")
    meta = read_input_parameters(input_file)
    # the input is the protocol of every run of its potential: this run's N and T* are checked here
    check_state(meta["box"], meta["t_start"], meta["fit_parameters"]["s"], n_particles, float(temperature))
    table = Path(input_file).parent / "pair.table" if table is None else table
    if not Path(table).is_file():
        raise UserError(f"--table {str(table)!r} does not exist")
    if not str(out).endswith(".nc"):
        raise UserError(f"--out must name a .nc file, got {str(out)!r}")
    check_writable(out)
    work = Path(out).parent / f"work_{Path(out).stem}" if work is None else Path(work)
    if work.exists():
        if not work.is_dir() or any(p.name != "traj.dump" for p in work.iterdir()):
            raise UserError(f"--work {str(work)!r} exists and holds other files than traj.dump")
        shutil.rmtree(work)
    work.mkdir(parents=True)
    Path(log_file).parent.mkdir(parents=True, exist_ok=True)
    dump = str(work / "traj.dump")
    keyword = meta["table_keyword"]
    run_lammps(input_file, log_file, {**variables, "table": table, "dump": dump}, lmp=lmp,
               tables=[(table, keyword)])  # fmt: skip
    # the file's `command` is the md-run being run (set by forcespace.cli.main): it reruns it alone
    convert(dump, log_file, input_file, out)
    shutil.rmtree(work)
    return Path(out)
