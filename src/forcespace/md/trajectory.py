"""Turn a LAMMPS dump and log of one NVT run into netCDF: positions per frame, thermo series.

Lengths in h* (LAMMPS lengths), energies per particle and temperatures in the well depth
eps_well of the potential, times in tau = s sqrt(m / eps_well) (read from the in.lmp header
written by `lammps-input`). Production averages carry block-average standard errors.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from forcespace.errors import ContractError
from forcespace.io import write_dataset
from forcespace.md.dataset import build_run_dataset
from forcespace.md.inputs import read_input_parameters
from forcespace.schema import default

STAGES = {"minimize": -1, "anneal": 0, "production": 1}
#: LAMMPS thermo column -> (variable, scale by eps_well?, units)
THERMO = {
    "Step": ("step", None, "1"),
    "Time": ("time", "tau", "tau"),  # since the start of its stage
    "Temp": ("temperature", "eps", "eps_well"),
    "PotEng": ("potential_energy", "eps", "eps_well"),
    "KinEng": ("kinetic_energy", "eps", "eps_well"),
    "TotEng": ("total_energy", "eps", "eps_well"),
    "Press": ("pressure", "eps", "eps_well/h*^2"),
}


def block_average(x, n_blocks: int = default("md.classifier.n_blocks")) -> tuple[float, float]:
    """Mean of a correlated series and its standard error from n_blocks contiguous blocks.

    With fewer than 2 samples per block the samples themselves are the blocks; a single sample
    has an undefined error (NaN is never returned: the error is then inf).

    x (n,) in any units; mean and error in those units.
    """
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        raise ValueError("block_average of an empty series")
    n_blocks = max(1, min(n_blocks, x.size))
    blocks = np.array([b.mean() for b in np.array_split(x, n_blocks)])
    if n_blocks < 2:
        return float(x.mean()), float("inf")
    return float(x.mean()), float(blocks.std(ddof=1) / np.sqrt(n_blocks))


def read_dump(path) -> dict:
    """Frames of a LAMMPS `custom` text dump with columns `id x y` (sorted by id).

    Returns step (frame,), position (frame, particle, 2) in h*, wrapped into [0, L), and box (2,) lengths in
    h*.
    """
    path = Path(path)
    if not path.exists():
        raise ContractError(path, None, "dump file does not exist")
    lines = path.read_text().splitlines()
    steps, frames, box = [], [], None
    k = 0
    while k < len(lines):
        if lines[k].startswith("ITEM: TIMESTEP"):
            step = int(lines[k + 1])
            n = int(lines[k + 3])
            bounds = np.array([[float(v) for v in lines[k + 5 + d].split()[:2]] for d in range(2)])
            header = lines[k + 8].split()[2:]
            if header[:3] != ["id", "x", "y"]:
                raise ContractError(path, "ATOMS", f"expected columns 'id x y', got {header}")
            rows = np.array([line.split()[:3] for line in lines[k + 9 : k + 9 + n]], dtype=float)
            if rows.shape != (n, 3):
                raise ContractError(
                    path, "ATOMS", f"frame at step {step} is truncated ({len(rows)} of {n} rows)"
                )
            order = np.argsort(rows[:, 0])
            if box is None:
                box = bounds
            # LAMMPS remaps atoms into the box only when it rebuilds neighbour lists: wrap here
            length = bounds[:, 1] - bounds[:, 0]
            wrapped = np.mod(rows[order, 1:3] - bounds[:, 0], length)
            frames.append(np.where(wrapped >= length, 0.0, wrapped))
            steps.append(step)
            k += 9 + n
        else:
            k += 1
    if not frames:
        raise ContractError(path, None, "dump holds no frames")
    if len({f.shape for f in frames}) != 1:
        raise ContractError(path, "NUMBER OF ATOMS", "changes between frames")
    position = np.stack(frames)
    if not np.all(np.isfinite(position)):
        raise ContractError(path, "position", "contains non-finite values")
    return {"step": np.array(steps), "position": position, "box": box[:, 1] - box[:, 0]}


def read_log(path) -> dict:
    """Thermo series of the stages marked `forcespace: stage NAME` and the run line of a LAMMPS log.

    series: stage and each THERMO column (sample,), as LAMMPS writes them (lj units: energies in units of V*,
    times in lj time units).
    """
    path = Path(path)
    if not path.exists():
        raise ContractError(path, None, "LAMMPS log does not exist")
    lines = path.read_text(errors="replace").splitlines()
    run = None
    columns, rows, stage = None, [], "minimize"
    reading = False
    for line in lines:
        if line.startswith("forcespace: run "):
            run = dict(item.split("=") for item in line.split()[2:])
        elif line.startswith("forcespace: stage "):
            stage = line.split()[2]
        elif re.match(r"^\s*Step\s", line):
            reading = stage in ("anneal", "production")
            if reading and columns is not None and line.split() != columns:
                raise ContractError(path, "thermo", f"columns change between stages: {line.split()}")
            columns = line.split() if reading else columns
        elif reading and line.startswith("Loop time"):
            reading = False
        elif reading:
            values = line.split()
            try:
                rows.append([STAGES[stage], *map(float, values)] if len(values) == len(columns) else None)
            except ValueError:
                rows.append(None)
            if rows[-1] is None:  # a warning or other text inside the thermo block
                rows.pop()
    if run is None:
        raise ContractError(path, "forcespace: run", "line is missing (log not from a lammps-input in.lmp)")
    if not rows or not any(r[0] == STAGES["production"] for r in rows):
        raise ContractError(path, "thermo", "no production thermo output (run incomplete?)")
    missing = [c for c in THERMO if c not in columns]
    if missing:
        raise ContractError(path, "thermo", f"columns {missing} are missing (have {columns})")
    data = np.array(rows)
    series = {"stage": data[:, 0].astype(int)}
    for c in THERMO:
        series[c] = data[:, 1 + columns.index(c)]
    return {"run": run, "series": series}


def convert(dump_path, log_path, input_path, out_path) -> Path:
    """Write the run's netCDF file from its dump, log and in.lmp.

    The file: position (frame, particle, xy) in h*, thermo on (sample,) in eps_well and tau (docs/contracts.md
    "MD runs").
    """
    meta = read_input_parameters(input_path)
    dump = read_dump(dump_path)
    log = read_log(log_path)
    n = int(log["run"]["N"])
    t_star = float(log["run"]["T_star"])
    seed = int(log["run"]["seed"])
    meta["anneal_rate"] = float(log["run"].get("anneal_rate", meta["anneal_rate"]))
    if dump["position"].shape[1] != n:
        raise ContractError(
            dump_path, "NUMBER OF ATOMS", f"{dump['position'].shape[1]} atoms, log says N={n}"
        )
    eps, tau = float(meta["eps_well"]), float(meta["tau"])
    scale = {"eps": eps, "tau": tau, None: 1.0}
    series = log["series"]
    thermo = {
        name: ("sample", series[col] / scale[kind], {"units": units})
        for col, (name, kind, units) in THERMO.items()
    }
    prod = series["stage"] == STAGES["production"]
    averages = {}
    for name in ("temperature", "potential_energy", "pressure"):
        mean, err = block_average(thermo[name][1][prod])
        units = thermo[name][2]["units"]
        averages[f"production_{name}"] = ((), mean, {"units": units, "long_name": f"production mean {name}"})
        averages[f"production_{name}_err"] = (
            (),
            err,
            {"units": units, "long_name": "block-average standard error"},
        )
    step0 = int(series["Step"][prod][0])
    frame_time = (dump["step"] - step0) * float(meta["timestep"])
    history = f"md-trajectory {dump_path} {log_path} {input_path}"
    ds = build_run_dataset(
        dump, series["stage"], thermo, averages, frame_time, meta, log["run"], n, t_star, seed, history
    )
    return write_dataset(ds, out_path)
