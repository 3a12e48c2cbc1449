"""Running the workflow in tests: a copy of it as a user runs it (with its default profile),
Snakemake as a subprocess, and a tiny resumable workflow (one N = 200 simulation) with the helpers
that read its checkpoint and log, for the resume tests (local and under SLURM)."""

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import xarray as xr

from forcespace.simulate import checkpoint as simulate_checkpoint

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))


def copy_workflow(dest: Path) -> Path:
    """The workflow as a user runs it: its default profile (profiles/default) comes along. The copy
    is a test directory of its own: there the smoke sweep writes the copy's results/, not those of
    its working directory (sweeps/smoke.yaml's workdir, for a run in the checkout)."""
    for name in ("Snakefile", "config.yaml"):
        shutil.copy(ROOT / name, dest / name)
    for name in ("workflow", "profiles", "sweeps", "envs"):
        shutil.copytree(ROOT / name, dest / name, ignore=shutil.ignore_patterns("__pycache__"))
    smoke = dest / "sweeps" / "smoke.yaml"
    smoke.write_text(re.sub(r"(?m)^workdir: .*$", 'workdir: "."', smoke.read_text()))
    return dest


def snakemake(cwd, *args, timeout=600):
    env = dict(os.environ, OMP_THREAD_LIMIT="1", OMP_NUM_THREADS="1", MPLBACKEND="Agg")
    env["LD_LIBRARY_PATH"] = f"{Path(sys.executable).parents[1] / 'lib'}:{env.get('LD_LIBRARY_PATH', '')}"
    return subprocess.run(
        [SNAKEMAKE, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout
    )


KEY = "phi0.78_sigma2"
TARGET = f"results/sim/{KEY}.nc"
CHECKPOINT = f"results/checkpoints/{KEY}.ckpt.nc"
# the log of the run's first strain segment, where the resume tests kill it (one segment for the
# whole strain unless a test asks for more: tiny_workflow's segment_strain)
LOG = f"results/logs/simulate/seg0/{KEY}.log"
# N = 200 at phi 0.78, sigma 2: 0.15-1.2 strain/s on one core, by machine; tests size runs by strain
CONFIG = """simulate:
  phi: [0.78]
  sigma: [2]
  n_particles: 200
  strain: {strain}
  segment_strain: {segment_strain}
  transient_strain: 1.0
  sample_interval: 0.02
  snapshot_interval: {snapshot_interval}
  max_wall_minutes: 30
  checkpoint_minutes: {checkpoint_minutes}
md:
  potentials: [{{phi: 0.78, sigma: 2}}]
"""


def tiny_workflow(
    dest: Path, strain: float, checkpoint_minutes: float, snapshot_interval: float, segment_strain=None
) -> Path:
    """A copy of the workflow with the one-state-point config `tiny.yaml`."""
    wd = copy_workflow(dest)
    write_tiny_config(wd, strain, checkpoint_minutes, snapshot_interval, segment_strain)
    return wd


def write_tiny_config(
    wd: Path, strain: float, checkpoint_minutes: float, snapshot_interval: float, segment_strain=None
) -> None:
    """The one-state-point config `tiny.yaml` of the workflow copy `wd` (written anew); the run in
    one strain segment unless `segment_strain` is given."""
    text = CONFIG.format(
        strain=strain,
        checkpoint_minutes=checkpoint_minutes,
        snapshot_interval=snapshot_interval,
        segment_strain=strain if segment_strain is None else segment_strain,
    )
    (wd / "tiny.yaml").write_text(text)


def snakemake_popen(cwd, *args) -> subprocess.Popen:
    """snakemake in a process group of its own (killed as a whole with os.killpg); output to a file."""
    env = dict(os.environ, OMP_THREAD_LIMIT="1", OMP_NUM_THREADS="1", MPLBACKEND="Agg")
    env["LD_LIBRARY_PATH"] = f"{Path(sys.executable).parents[1] / 'lib'}:{env.get('LD_LIBRARY_PATH', '')}"
    with open(Path(cwd) / f"snakemake.{time.time_ns()}.out", "w") as out:
        return subprocess.Popen(
            [SNAKEMAKE, *args], cwd=cwd, env=env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True
        )


def checkpoint_strain(path: Path) -> float:
    """Strain of the checkpoint at `path`, 0 when there is none (yet) or it cannot be read."""
    try:
        strain = simulate_checkpoint.checkpoint_strain(path)
    except (OSError, ValueError):
        return 0.0
    return 0.0 if np.isnan(strain) else strain


def resumed_strain(log_text: str) -> float:
    """Strain the simulator says it resumed from ("resuming from PATH at strain X"); fails if none."""
    found = re.findall(r"resuming from \S+ at strain ([0-9.]+)", log_text)
    assert found, f"the run did not resume from its checkpoint; log:\n{log_text[-3000:]}"
    return float(found[-1])


def new_log_text(wd: Path, before: str) -> str:
    """The rule log written since `before` (snakemake may or may not have removed the old log)."""
    text = (wd / LOG).read_text()
    return text[len(before) :] if text.startswith(before) else text


def assert_same_sim(a_path: Path, b_path: Path) -> None:
    """Every data variable equal value for value; the run-describing attributes too."""
    with xr.open_dataset(a_path) as a, xr.open_dataset(b_path) as b:
        assert set(a.data_vars) == set(b.data_vars)
        assert a.sizes == b.sizes
        for name in a.data_vars:
            x, y = a[name].values, b[name].values
            same = np.array_equal(x, y, equal_nan=x.dtype.kind == "f")
            assert same, f"{name} differs between the resumed and the uninterrupted run"
        for key in ("steps", "final_strain", "stop_reason", "jammed"):
            assert a.attrs[key] == b.attrs[key], key
        assert a.attrs["stop_reason"] == "strain"
