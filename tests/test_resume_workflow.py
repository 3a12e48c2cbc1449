"""Resume at the workflow level: a simulation whose snakemake is killed resumes from its checkpoint
(results/checkpoints/, not a declared output, so it survives the kill) when the workflow is run
again, and ends value for value equal to an uninterrupted run. The simulator-level kill test is
tests/test_suspension_cli.py; the same scenario under a SLURM time limit is in tests/test_slurm.py."""

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from tests.test_workflow import SNAKEMAKE, _copy_workflow, _snakemake

KEY = "phi0.78_sigma2"
TARGET = f"results/sim/{KEY}.nc"
CHECKPOINT = f"results/checkpoints/{KEY}.ckpt.nc"
LOG = f"results/logs/simulate/{KEY}.log"
# N = 200 at phi 0.78, sigma 2 runs ~1 strain/s on one core: strain 45 is ~40 s, checkpoints every 3 s
CONFIG = """simulate:
  phi: [0.78]
  sigma: [2]
  n_particles: 200
  strain: {strain}
  transient_strain: 1.0
  sample_interval: 0.02
  snapshot_interval: {snapshot_interval}
  max_wall_minutes: 30
  checkpoint_minutes: {checkpoint_minutes}
md:
  potentials: [{{phi: 0.78, sigma: 2}}]
"""


def tiny_workflow(dest: Path, strain: float, checkpoint_minutes: float, snapshot_interval: float) -> Path:
    """A copy of the workflow with the one-state-point config `tiny.yaml`."""
    wd = _copy_workflow(dest)
    text = CONFIG.format(
        strain=strain, checkpoint_minutes=checkpoint_minutes, snapshot_interval=snapshot_interval
    )
    (wd / "tiny.yaml").write_text(text)
    return wd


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
        with xr.open_dataset(path) as ds:
            return float(ds.attrs["ckpt_strain"])
    except (OSError, KeyError, ValueError):
        return 0.0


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


@pytest.mark.slow
@pytest.mark.workflow
def test_killed_workflow_resumes_from_checkpoint(tmp_path):
    strain = 45.0
    (tmp_path / "ref").mkdir()
    (tmp_path / "run").mkdir()
    ref = tiny_workflow(tmp_path / "ref", strain, checkpoint_minutes=0.05, snapshot_interval=2.0)
    wd = tiny_workflow(tmp_path / "run", strain, checkpoint_minutes=0.05, snapshot_interval=2.0)
    command = [TARGET, "--cores", "1", "--configfile", "tiny.yaml"]  # targets before --configfile FILE...
    uninterrupted = snakemake_popen(ref, *command)  # on the other core meanwhile
    proc = snakemake_popen(wd, *command)
    try:
        t0, seen = time.time(), 0.0
        while proc.poll() is None and time.time() - t0 < 300:
            seen = checkpoint_strain(wd / CHECKPOINT)
            if seen > 5.0:
                break
            time.sleep(0.2)
        if proc.poll() is not None:
            pytest.fail(f"snakemake ended (code {proc.returncode}) before it could be killed at strain > 5")
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        assert not (wd / TARGET).exists()
        killed_at = checkpoint_strain(wd / CHECKPOINT)
        assert seen <= killed_at < strain, "the checkpoint did not survive the kill"
        with xr.open_dataset(wd / CHECKPOINT) as c:
            cost_before = float(c.attrs["wall_seconds"])  # what the run cost until its checkpoint
        before = (wd / LOG).read_text() if (wd / LOG).exists() else ""
        # the SIGKILLed snakemake left its lock behind
        unlock = _snakemake(wd, "--configfile", "tiny.yaml", "--unlock")
        assert unlock.returncode == 0, unlock.stderr[-3000:]
        again = _snakemake(wd, *command, "--rerun-incomplete", timeout=600)
        assert again.returncode == 0, (again.stdout + again.stderr)[-5000:]
        log = new_log_text(wd, before)
        assert resumed_strain(log) == pytest.approx(killed_at, abs=1e-4)  # printed to 4 decimals
        assert not (wd / CHECKPOINT).exists(), "the checkpoint is removed once the run is done"
        assert uninterrupted.wait(timeout=600) == 0, "the uninterrupted run failed"
    finally:
        for p in (proc, uninterrupted):
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
    assert "resuming" not in (ref / LOG).read_text()
    assert_same_sim(ref / TARGET, wd / TARGET)
    with xr.open_dataset(wd / TARGET) as done:  # the resumed run reports its whole cost
        assert done.attrs["wall_seconds"] >= cost_before > 0
