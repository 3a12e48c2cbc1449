"""Resume at the workflow level: a simulation whose snakemake is killed resumes from its checkpoint
(results/checkpoints/, not a declared output, so it survives the kill) when the workflow is run
again, and ends value for value equal to an uninterrupted run; the run is made in two strain
segments (tests/support/workflow.py: segment_strain 4 of strain 8), killed in the first, so the
resumed segment is joined with the next one. The simulator-level kill test is
tests/test_suspension_cli.py; the same scenario under a SLURM time limit is in tests/test_slurm.py."""

import os
import signal
import time

import pytest
import xarray as xr

from tests.support.workflow import (
    CHECKPOINT,
    LOG,
    TARGET,
    assert_same_sim,
    checkpoint_strain,
    new_log_text,
    resumed_strain,
    snakemake,
    snakemake_popen,
    tiny_workflow,
)


@pytest.mark.slow
@pytest.mark.workflow
def test_killed_workflow_resumes_from_checkpoint(tmp_path):
    """Killed once its checkpoint passes strain 1 of 8: sized by strain, with checkpoints 0.6 s of
    wall time apart, so the kill lands midway at any speed between 0.1 and ~5 strain/s."""
    strain, kill_after = 8.0, 1.0
    (tmp_path / "ref").mkdir()
    (tmp_path / "run").mkdir()
    ref = tiny_workflow(tmp_path / "ref", strain, checkpoint_minutes=0.01, snapshot_interval=2.0)
    wd = tiny_workflow(tmp_path / "run", strain, checkpoint_minutes=0.01, snapshot_interval=2.0)
    command = [TARGET, "--cores", "1", "--configfile", "tiny.yaml"]  # targets before --configfile FILE...
    uninterrupted = snakemake_popen(ref, *command)  # on the other core meanwhile
    proc = snakemake_popen(wd, *command)
    try:
        t0, seen = time.time(), 0.0
        while proc.poll() is None and time.time() - t0 < 1200:  # a guard, not a size
            seen = checkpoint_strain(wd / CHECKPOINT)
            if seen > kill_after:
                break
            time.sleep(0.1)
        if proc.poll() is not None:
            pytest.fail(f"snakemake ended (code {proc.returncode}) before its checkpoint passed {kill_after}")
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        assert not (wd / TARGET).exists()
        killed_at = checkpoint_strain(wd / CHECKPOINT)
        assert seen <= killed_at < strain, "the checkpoint did not survive the kill"
        with xr.open_dataset(wd / CHECKPOINT) as c:
            cost_before = float(c.attrs["wall_seconds"])  # what the run cost until its checkpoint
        before = (wd / LOG).read_text() if (wd / LOG).exists() else ""
        # the SIGKILLed snakemake left its lock behind
        unlock = snakemake(wd, "--configfile", "tiny.yaml", "--unlock")
        assert unlock.returncode == 0, unlock.stderr[-3000:]
        again = snakemake(wd, *command, "--rerun-incomplete", timeout=1800)
        assert again.returncode == 0, (again.stdout + again.stderr)[-5000:]
        log = new_log_text(wd, before)
        assert resumed_strain(log) == pytest.approx(killed_at, abs=1e-4)  # printed to 4 decimals
        assert not (wd / CHECKPOINT).exists(), "the checkpoint is removed once the run is done"
        assert uninterrupted.wait(timeout=1800) == 0, "the uninterrupted run failed"
    finally:
        for p in (proc, uninterrupted):
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
    assert "resuming" not in (ref / LOG).read_text()
    assert_same_sim(ref / TARGET, wd / TARGET)
    with xr.open_dataset(wd / TARGET) as done:  # the resumed run reports its whole cost
        assert done.attrs["wall_seconds"] >= cost_before > 0
        assert done.attrs["segments"] == 2
