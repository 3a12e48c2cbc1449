"""Scale-out on a real single-node SLURM cluster on localhost (Debian's slurmctld/slurmd/munge).

Skips, with the reason, only where the packages cannot be installed (no root or no apt)."""

import os
import shutil
import signal
import subprocess
from pathlib import Path

import pytest

from tests.support.workflow import (
    CHECKPOINT,
    LOG,
    ROOT,
    TARGET,
    assert_same_sim,
    checkpoint_strain,
    copy_workflow,
    new_log_text,
    resumed_strain,
    snakemake,
    snakemake_popen,
    tiny_workflow,
)

CLUSTER = ROOT / "tests" / "slurm" / "cluster.sh"


@pytest.fixture(scope="module")
def slurm():
    install = subprocess.run(["bash", str(CLUSTER), "install"], capture_output=True, text=True)
    if install.returncode != 0 or not shutil.which("slurmctld"):
        pytest.skip(f"SLURM packages cannot be installed here: {install.stderr.strip()[-300:]}")
    started = subprocess.run(["bash", str(CLUSTER), "start"], capture_output=True, text=True)
    try:
        assert started.returncode == 0, started.stdout + started.stderr
        ping = subprocess.run(["scontrol", "ping"], capture_output=True, text=True)
        assert "UP" in ping.stdout, ping.stdout + ping.stderr
        yield
    finally:
        subprocess.run(["bash", str(CLUSTER), "stop"], capture_output=True)


@pytest.mark.slow
@pytest.mark.workflow
def test_smoke_sweep_on_slurm(tmp_path, slurm):
    wd = copy_workflow(tmp_path)
    result = snakemake(
        wd,
        "--workflow-profile", "workflow/profiles/slurm",
        "--configfile", "sweeps/smoke.yaml",
        "--jobs", "4",
        timeout=2400,
    )  # fmt: skip
    assert result.returncode == 0, (result.stdout + result.stderr)[-5000:]
    assert sorted(Path(wd, "results", "sim").glob("*.nc")), "no simulation ran"
    # the jobs really went through SLURM: finished jobs stay listed for MinJobAge = 300 s
    jobs = subprocess.run(["scontrol", "-o", "show", "jobs"], capture_output=True, text=True).stdout
    completed = [line for line in jobs.splitlines() if "JobState=COMPLETED" in line]
    assert any("simulate" in line for line in completed), jobs[-2000:]


@pytest.mark.slow
@pytest.mark.workflow
def test_timed_out_simulation_resumes_on_slurm(tmp_path, slurm):
    """A simulation killed at its SLURM time limit (1 minute) resumes from its checkpoint when the
    workflow is run again, and ends equal to an uninterrupted run value for value."""
    # ~1 strain/s (1.2 on an idle machine): 110-150 s in all, clearly more than the job lives (limit
    # 60 s plus up to 30 s until slurmctld notices; SIGTERM ends the simulation); checkpoints every ~10 s.
    # Most of the wall time is the plugin's status polling (checks 5, 20, 45, 80, 125 s after submission)
    strain = 130.0
    (tmp_path / "ref").mkdir()
    (tmp_path / "run").mkdir()
    ref = tiny_workflow(tmp_path / "ref", strain, checkpoint_minutes=0.17, snapshot_interval=5.0)
    wd = tiny_workflow(tmp_path / "run", strain, checkpoint_minutes=0.17, snapshot_interval=5.0)
    # the same code without a scheduler, on the other core meanwhile (targets before --configfile FILE...)
    uninterrupted = snakemake_popen(ref, TARGET, "--cores", "1", "--configfile", "tiny.yaml")
    # no retry: the first workflow run fails with the timed-out job, the second one resumes
    on_slurm = [TARGET, "--workflow-profile", "workflow/profiles/slurm", "--jobs", "1", "--retries", "0"]
    try:
        first = snakemake(
            wd, *on_slurm, "--set-resources", "simulate:runtime=1", "--configfile", "tiny.yaml", timeout=600
        )
        assert first.returncode != 0, "the simulation was not stopped by its time limit"
        jobs = subprocess.run(["scontrol", "-o", "show", "jobs"], capture_output=True, text=True).stdout
        mine = [line for line in jobs.splitlines() if str(wd) in line]
        assert any("JobState=TIMEOUT" in line for line in mine), "\n".join(mine) or jobs[-2000:]
        assert not (wd / TARGET).exists()
        killed_at = checkpoint_strain(wd / CHECKPOINT)
        assert 0 < killed_at < strain, "no checkpoint survived the time limit"
        before = (wd / LOG).read_text() if (wd / LOG).exists() else ""
        second = snakemake(wd, *on_slurm, "--configfile", "tiny.yaml", timeout=600)
        assert second.returncode == 0, (second.stdout + second.stderr)[-5000:]
        assert resumed_strain(new_log_text(wd, before)) == pytest.approx(killed_at, abs=1e-4)
        assert not (wd / CHECKPOINT).exists(), "the checkpoint is removed once the run is done"
        jobs = subprocess.run(["scontrol", "-o", "show", "jobs"], capture_output=True, text=True).stdout
        mine = [line for line in jobs.splitlines() if str(wd) in line]
        assert any("JobState=COMPLETED" in line for line in mine), "\n".join(mine) or jobs[-2000:]
        assert uninterrupted.wait(timeout=600) == 0, "the uninterrupted run failed"
    finally:
        if uninterrupted.poll() is None:
            os.killpg(uninterrupted.pid, signal.SIGKILL)
            uninterrupted.wait()
    assert "resuming" not in (ref / LOG).read_text()
    assert_same_sim(ref / TARGET, wd / TARGET)
