"""The workflow as a user runs it: dry runs of every sweep, bad config rejected by name, and the
smoke sweep end to end (slow) with the HTML report holding every figure."""

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))


def _copy_workflow(dest: Path) -> Path:
    for name in ("Snakefile", "config.yaml"):
        shutil.copy(ROOT / name, dest / name)
    for name in ("workflow", "sweeps", "envs"):
        shutil.copytree(ROOT / name, dest / name, ignore=shutil.ignore_patterns("__pycache__"))
    return dest


def _snakemake(cwd, *args, timeout=600):
    env = dict(os.environ, OMP_THREAD_LIMIT="1", OMP_NUM_THREADS="1", MPLBACKEND="Agg")
    env["LD_LIBRARY_PATH"] = f"{Path(sys.executable).parents[1] / 'lib'}:{env.get('LD_LIBRARY_PATH', '')}"
    return subprocess.run(
        [SNAKEMAKE, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout
    )


@pytest.mark.workflow
@pytest.mark.parametrize("sweep", [None, "sweeps/smoke.yaml", "sweeps/paper.yaml"])
def test_dry_run(tmp_path, sweep):
    wd = _copy_workflow(tmp_path)
    args = ["-n", "--quiet", "rules"] + (["--configfile", sweep] if sweep else [])
    result = _snakemake(wd, *args)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "simulate" in result.stdout + result.stderr


@pytest.mark.workflow
def test_mistyped_key_is_rejected(tmp_path):
    wd = _copy_workflow(tmp_path)
    (wd / "bad.yaml").write_text("simulate:\n  n_particle: 500\n")
    result = _snakemake(wd, "-n", "--configfile", "bad.yaml")
    assert result.returncode != 0
    assert "n_particle" in result.stdout + result.stderr


@pytest.mark.workflow
@pytest.mark.slow
def test_smoke_sweep_end_to_end(tmp_path):
    wd = _copy_workflow(tmp_path)
    result = _snakemake(wd, "--cores", "2", "--configfile", "sweeps/smoke.yaml", timeout=1500)
    assert result.returncode == 0, result.stderr[-5000:]
    figures = sorted((wd / "results" / "figures").glob("*.png"))
    assert figures, "no figures produced"
    for png in figures:
        assert png.with_suffix(".pdf").exists(), f"{png.name} has no PDF"
    report = _snakemake(wd, "--configfile", "sweeps/smoke.yaml", "--report", "report.zip")
    assert report.returncode == 0, report.stderr[-3000:]
    with zipfile.ZipFile(wd / "report.zip") as archive:
        names = "\n".join(archive.namelist())
    for png in figures:
        assert png.name in names, f"{png.name} missing from the report"
