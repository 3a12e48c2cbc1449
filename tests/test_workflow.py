"""The workflow as a user runs it: dry runs of every sweep, bad config rejected by name, and the
smoke sweep end to end (slow) with the HTML report holding every figure."""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from tests.support.workflow import copy_workflow, snakemake


@pytest.mark.workflow
@pytest.mark.parametrize("sweep", [None, "sweeps/smoke.yaml", "sweeps/paper.yaml"])
def test_dry_run(tmp_path, sweep):
    wd = copy_workflow(tmp_path)
    args = ["-n", "--quiet", "rules"] + (["--configfile", sweep] if sweep else [])
    result = snakemake(wd, *args)
    assert result.returncode == 0, (result.stdout + result.stderr)[-3000:]
    assert "simulate" in result.stdout + result.stderr


@pytest.mark.workflow
def test_a_seed_without_md_runs_the_claims_without_it(tmp_path):
    """A study's further simulation seed (md.seeds: [], sweeps/paper_study.py) plans no MD run and
    no Fig. 10, and still its claims; with the default seeds the MD is planned."""
    wd = copy_workflow(tmp_path)
    (wd / "no_md.yaml").write_text("md:\n  seeds: []\n")
    jobs = {}
    for name, extra in (("default", []), ("no md", ["--configfile", "config.yaml", "no_md.yaml"])):
        result = snakemake(wd, "-n", *extra)
        assert result.returncode == 0, (result.stdout + result.stderr)[-3000:]
        jobs[name] = {line.split()[0] for line in result.stdout.splitlines() if line[:1].isalpha()}
    md = {"lammps_input", "md", "md_state", "figure_md_state"}
    assert md | {"claims"} <= jobs["default"]
    assert "claims" in jobs["no md"] and not md & jobs["no md"]


@pytest.mark.workflow
def test_mistyped_key_is_rejected(tmp_path):
    wd = copy_workflow(tmp_path)
    (wd / "bad.yaml").write_text("simulate:\n  n_particle: 500\n")
    result = snakemake(wd, "-n", "--configfile", "bad.yaml")
    assert result.returncode != 0
    assert "n_particle" in result.stdout + result.stderr


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    """The CI grid run once, end to end, in a copy of the workflow."""
    wd = copy_workflow(tmp_path_factory.mktemp("smoke"))
    # a guard, several times the need: 3-4 min alone on 2 cores, 10-15 min on a loaded machine
    result = snakemake(wd, "--cores", "2", "--configfile", "sweeps/smoke.yaml", timeout=3600)
    assert result.returncode == 0, (result.stdout + result.stderr)[-5000:]
    return wd


@pytest.mark.workflow
@pytest.mark.slow
@pytest.mark.timeout(3600)  # the first test to use `smoke` waits for the sweep
def test_smoke_sweep_figures_and_report(smoke):
    figures = sorted((smoke / "results" / "figures").glob("*.png"))
    stems = {p.stem.split("_")[0] for p in figures}
    expected = {f"fig{n:02d}" for n in (1, 2, 3, 4, 6, 7, 8, 9, 10, 11)}
    assert expected <= stems, f"missing figures: {sorted(expected - stems)}"
    for png in figures:
        assert png.with_suffix(".pdf").exists(), f"{png.name} has no PDF"
    report = snakemake(smoke, "--configfile", "sweeps/smoke.yaml", "--report", "report.zip")
    assert report.returncode == 0, (report.stdout + report.stderr)[-3000:]
    with zipfile.ZipFile(smoke / "report.zip") as archive:
        names = "\n".join(archive.namelist())
    for png in figures:
        assert png.name in names, f"{png.name} missing from the report"
    # the claims table is in the report too (category Claims), and every claim has a verdict
    assert "claims.html" in names and "claims.md" in names
    claims = (smoke / "results" / "claims.md").read_text()
    assert all(f"| ({c}) |" in claims for c in "abcdefg")


# one output of each stage; its `command` attribute alone must reproduce it, value for value
RERUN = [
    "results/sim/phi0.8_sigma5.nc",
    "results/rheology/flowcurve.nc",
    "results/rheology/meanfield.nc",
    "results/rheology/shear_rate_pdf.nc",
    "results/tiles/seg0/phi0.8_sigma5.nc",
    "results/clusters/phi0.8_sigma5.nc",
    "results/coarse/phi0.8_sigma5.nc",
    "results/potential/phi0.8_sigma5.nc",
    "results/md/phi0.8_sigma5/seed1/rho0.222222_T0.4.nc",
    "results/md/phi0.8_sigma5/seed3/rho0.222222_T0.4.nc",  # the second replica: its seed is in its command
    "results/md/phi0.8_sigma5/seed1/state.nc",
]


@pytest.mark.workflow
@pytest.mark.slow
@pytest.mark.parametrize("output", RERUN)
@pytest.mark.timeout(3600)  # the first test to use `smoke` waits for the sweep
def test_output_reruns_alone_from_its_command(smoke, output):
    import json

    import numpy as np
    import xarray as xr

    original = xr.open_dataset(smoke / output)
    command = json.loads(original.attrs["command"])
    assert command[:3] == ["python", "-m", "forcespace"]
    argv = command[3:]
    fresh = f"rerun/{Path(output).parent.name}_{Path(output).name}"  # coarse and potential share names
    if "--out-coarse" in argv:  # potential-run: every l_bin's potential and coarse files, this one among them
        outputs = False
        for k, word in enumerate(argv):
            if word.startswith("--"):
                outputs = word in ("--out", "--out-coarse")
            elif outputs:  # an output path (the inputs, the segments' files, stay as they are)
                argv[k] = fresh if word == output else f"rerun/other{k}.nc"
    else:
        argv[argv.index("--out") + 1] = fresh
    if "--checkpoint" in argv:  # a fresh run, not a resume of the workflow's checkpoint
        argv[argv.index("--checkpoint") + 1] = f"rerun/{Path(output).stem}.ckpt.nc"
    for option, name in (("--log", "log"), ("--work", "work")):  # md-run: its own LAMMPS log and scratch
        if option in argv:
            argv[argv.index(option) + 1] = f"rerun/{Path(output).stem}.{name}"
    env = dict(os.environ, OMP_THREAD_LIMIT="1", MPLBACKEND="Agg")
    done = subprocess.run(
        [sys.executable, "-m", "forcespace", *argv], cwd=smoke, env=env, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr[-3000:]
    again = xr.open_dataset(smoke / fresh)
    assert set(again.data_vars) == set(original.data_vars)
    for name in original.data_vars:
        a, b = original[name].values, again[name].values
        same = np.array_equal(a, b, equal_nan=a.dtype.kind == "f")
        assert same, f"{output}: {name} differs on rerun with the same seed"
    paths = {"out", "out_coarse", "checkpoint", "checkpoint_path"}  # where the outputs went
    params = [
        {k: v for k, v in json.loads(ds.attrs["parameters"]).items() if k not in paths}
        for ds in (original, again)
    ]
    assert params[0] == params[1]
