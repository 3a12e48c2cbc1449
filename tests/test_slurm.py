"""Scale-out on a real single-node SLURM cluster on localhost (Debian's slurmctld/slurmd/munge).

Skips, with the reason, only where the packages cannot be installed (no root or no apt)."""

import shutil
import subprocess
from pathlib import Path

import pytest

from tests.test_workflow import ROOT, _copy_workflow, _snakemake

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
    wd = _copy_workflow(tmp_path)
    result = _snakemake(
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
