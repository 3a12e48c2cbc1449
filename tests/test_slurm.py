"""Scale-out on a real single-node SLURM cluster on localhost (Debian's slurmctld/slurmd/munge),
started once for this module and run with the user's SLURM profile (workflow/profiles/slurm).

Nothing here assumes a machine's speed: runs are sized by strain, the run that SLURM times out is
open-ended and the resume extends it by a fixed strain, and finished jobs stay listed by the
scheduler for longer than the tests (MinJobAge in tests/slurm/cluster.sh).
Skips, with the reason, only where the packages cannot be installed (no root or no apt)."""

import os
import shutil
import signal
import subprocess
from pathlib import Path

import pytest
import yaml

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
    write_tiny_config,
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


def slurm_profile(wd: Path) -> str:
    """The user's SLURM profile with the plugin's first status check after 1 s instead of 5 s: the
    plugin waits 10 s longer at each check that finds no finished job and starts over after one
    that does, so on short test jobs the wait is mostly that first interval."""
    profile = wd / "workflow" / "profiles" / "slurm" / "config.yaml"
    settings = yaml.safe_load(profile.read_text())
    settings["slurm-init-seconds-before-status-checks"] = 1
    test_profile = wd / "test-profile-slurm"
    test_profile.mkdir()
    (test_profile / "config.yaml").write_text(yaml.safe_dump(settings))
    return str(test_profile)


def jobs_of(wd: Path) -> list[str]:
    """The scheduler's one-line records of the jobs submitted from `wd` (finished ones included)."""
    jobs = subprocess.run(["scontrol", "-o", "show", "jobs"], capture_output=True, text=True).stdout
    return [line for line in jobs.splitlines() if f" WorkDir={wd} " in f"{line} "]


@pytest.mark.slow
@pytest.mark.workflow
@pytest.mark.timeout(3600)  # a guard: 10-15 min measured on a loaded 2-core machine
def test_smoke_sweep_on_slurm(tmp_path, slurm):
    wd = copy_workflow(tmp_path)
    result = snakemake(
        wd,
        "--workflow-profile", slurm_profile(wd),
        "--configfile", "sweeps/smoke.yaml",
        "--jobs", "4",
        timeout=3600,
    )  # fmt: skip
    assert result.returncode == 0, (result.stdout + result.stderr)[-5000:]
    sims = sorted(Path(wd, "results", "sim").glob("*.nc"))
    assert sims, "no simulation ran"
    # every simulation was a SLURM job that completed (finished jobs stay listed for MinJobAge)
    completed = [line for line in jobs_of(wd) if "JobState=COMPLETED" in line]
    simulations = [line for line in completed if "Comment=rule_simulate_" in line]
    assert len(simulations) == len(sims), "\n".join(jobs_of(wd))[-3000:]
    # the figures ran on the submitting host (localrules), never in the queue
    comments = [field for line in jobs_of(wd) for field in line.split() if field.startswith("Comment=")]
    assert not any("figure" in c for c in comments), comments
    assert sorted(Path(wd, "results", "figures").glob("*.png")), "no figure was drawn"


@pytest.mark.slow
@pytest.mark.workflow
@pytest.mark.timeout(3600)  # a guard: 4-5 min measured on a loaded 2-core machine
def test_timed_out_simulation_resumes_on_slurm(tmp_path, slurm):
    """A simulation killed at its SLURM time limit (1 minute) resumes from its checkpoint when the
    workflow is run again, and ends equal to an uninterrupted run value for value.

    Sized by work, not by a speed: the first run's strain target is out of reach of any machine
    within the limit; the second run extends the checkpoint by one strain unit (a resume may change
    the target, forcespace.simulate.checkpoint.RESUME_MAY_CHANGE), and the uninterrupted reference runs to
    that same target."""
    (tmp_path / "ref").mkdir()
    (tmp_path / "run").mkdir()
    settings = dict(checkpoint_minutes=0.17, snapshot_interval=5.0)
    wd = tiny_workflow(tmp_path / "run", 1e6, **settings)
    on_slurm = [TARGET, "--workflow-profile", slurm_profile(wd), "--jobs", "1", "--retries", "0"]
    first = snakemake(
        wd, *on_slurm, "--set-resources", "simulate:runtime=1", "--configfile", "tiny.yaml", timeout=900
    )
    assert first.returncode != 0, "the simulation was not stopped by its time limit"
    mine = jobs_of(wd)
    assert any("JobState=TIMEOUT" in line for line in mine), "\n".join(mine)
    assert not (wd / TARGET).exists()
    killed_at = checkpoint_strain(wd / CHECKPOINT)
    assert killed_at > 0, "no checkpoint survived the time limit"
    strain = round(killed_at + 1.0, 4)
    write_tiny_config(wd, strain, **settings)  # the same workflow, its target now within reach
    ref = tiny_workflow(tmp_path / "ref", strain, **settings)
    # the same code without a scheduler, on the other core meanwhile (targets before --configfile FILE...)
    uninterrupted = snakemake_popen(ref, TARGET, "--cores", "1", "--configfile", "tiny.yaml")
    try:
        before = (wd / LOG).read_text() if (wd / LOG).exists() else ""
        second = snakemake(wd, *on_slurm, "--configfile", "tiny.yaml", timeout=900)
        assert second.returncode == 0, (second.stdout + second.stderr)[-5000:]
        assert resumed_strain(new_log_text(wd, before)) == pytest.approx(killed_at, abs=1e-4)
        assert not (wd / CHECKPOINT).exists(), "the checkpoint is removed once the run is done"
        mine = jobs_of(wd)
        assert any("JobState=COMPLETED" in line for line in mine), "\n".join(mine)
        assert uninterrupted.wait(timeout=1800) == 0, "the uninterrupted run failed"
    finally:
        if uninterrupted.poll() is None:
            os.killpg(uninterrupted.pid, signal.SIGKILL)
            uninterrupted.wait()
    assert "resuming" not in (ref / LOG).read_text()
    assert_same_sim(ref / TARGET, wd / TARGET)
