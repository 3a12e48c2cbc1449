"""The md rules as Snakemake runs them: lammps_input -> md (`python -m forcespace md-run`
through the rule's script, with logs and benchmark, once per seed replica) -> md_state (one per
seed) -> fig10, from two synthetic potential.nc files of known parameters; seeds one apart are
refused by name; a potential without a well stops the workflow with the reason."""

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from forcespace.md.dataset import LABELS
from tests.support.potentials import write_potential

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
TINY = """md:
  box: [30.0, 30.0]
  n_particles: [150, 300]
  temperatures: [0.4, 1.5]
  anneal_rate: 0.2
  production_steps: 1000
  dump_interval: 250
  thermo_interval: 50
  seeds: [1, 3]
  snapshots:
    - {n_particles: 300, temperature: 0.4}
  anneal_check:
    - {n_particles: 300, temperature: 0.4}
"""


def _workflow(tmp_path, potentials=()):
    for name in ("Snakefile", "config.yaml"):
        shutil.copy(ROOT / name, tmp_path / name)
    for name in ("workflow", "envs"):
        shutil.copytree(ROOT / name, tmp_path / name, ignore=shutil.ignore_patterns("__pycache__"))
    (tmp_path / "tiny.yaml").write_text(TINY)
    for key, params in dict(potentials).items():
        write_potential(tmp_path / "results" / "potential" / f"{key}.nc", **params)
    return tmp_path


def _snakemake(cwd, *args):
    env = dict(os.environ, OMP_THREAD_LIMIT="1", OMP_NUM_THREADS="1", MPLBACKEND="Agg")
    return subprocess.run(
        [SNAKEMAKE, "--cores", "2", "--configfile", "tiny.yaml", *args],
        cwd=cwd, env=env, capture_output=True, text=True, timeout=600,
    )  # fmt: skip


@pytest.mark.workflow
@pytest.mark.slow
def test_md_rules_end_to_end(tmp_path):
    wd = _workflow(tmp_path, {"phi0.8_sigma2": {"phi": 0.8, "A": 0.1}, "phi0.76_sigma2": {"phi": 0.76}})
    result = _snakemake(wd, "--", "results/figures/fig10_md_state.png", "results/figures/fig10_md_state.pdf")
    assert result.returncode == 0, result.stderr[-3000:]
    for key in ("phi0.8_sigma2", "phi0.76_sigma2"):
        start = {}
        for seed in (1, 3):
            rep = f"{key}/seed{seed}"
            with xr.open_dataset(wd / "results" / "md" / rep / "state.nc") as st:
                assert st.sizes == {"density": 2, "temperature": 2, "q": 12, "size_bin": 9}
                assert st.attrs["phi"] == float(key[3:].split("_")[0]) and st.attrs["seed"] == seed
                # the rerun with half the anneal rate (same seed) is recorded beside the label
                slow = st["label_slow_anneal"].values
                assert slow[1, 0] in LABELS and (slow[[0, 0, 1], [0, 1, 1]] == -1).all()
                assert st.attrs["anneal_check"].endswith("labels unchanged with the anneal rate times 0.5")
            for run in ("rho0.166667_T0.4", "rho0.333333_T1.5", "rho0.333333_T0.4_slow_anneal"):
                assert (wd / "results" / "benchmarks" / "md" / rep / f"{run}.tsv").exists()
                log = (wd / "results" / "logs" / "md" / rep / f"{run}.lammps.log").read_text()
                assert "forcespace: done" in log and "Total wall time" in log
                assert f" seed={seed} " in log  # LAMMPS ran with the replica's seed
                screen = (wd / "results" / "logs" / "md" / rep / f"{run}.log").read_text()
                assert f"md-run: wrote results/md/{rep}/{run}.nc" in screen
                assert not (wd / "results" / "md" / rep / f"work_{run}").exists()
            with xr.open_dataset(wd / "results" / "md" / rep / "rho0.333333_T0.4.nc") as run:
                assert run.attrs["seed"] == seed
                start[seed] = run["position"].values[0]
        assert not np.allclose(start[1], start[3]), "the replicas are the same run"
    assert (wd / "results" / "figures" / "fig10_md_state.pdf").stat().st_size > 1000


@pytest.mark.workflow
def test_seeds_one_apart_or_the_old_key_are_refused_by_name(tmp_path):
    wd = _workflow(tmp_path)
    (wd / "seeds.yaml").write_text("md:\n  seeds: [1, 2]\n")
    result = _snakemake(wd, "-n", "--configfile", "tiny.yaml", "seeds.yaml")
    assert result.returncode != 0
    assert "config md.seeds: 1 and 2 differ by 1" in result.stdout + result.stderr
    (wd / "old.yaml").write_text("md:\n  seed: 1\n")  # the key before seed replicas
    result = _snakemake(wd, "-n", "--configfile", "tiny.yaml", "old.yaml")
    assert result.returncode != 0 and "config md.seed is now md.seeds" in result.stdout + result.stderr
    dry = _snakemake(wd, "-n", "--", "results/claims.md")
    assert dry.returncode == 0, dry.stderr[-3000:]
    for seed in (1, 3):  # every replica's state diagram reaches the claims
        assert f"results/md/phi0.8_sigma2/seed{seed}/state.nc" in dry.stdout + dry.stderr


@pytest.mark.workflow
def test_potential_without_well_stops_the_workflow_with_the_reason(tmp_path):
    wd = _workflow(tmp_path)
    write_potential(wd / "results" / "potential" / "phi0.8_sigma2.nc", phi=0.8, eps=0.0)
    result = _snakemake(wd, "--", "results/md/phi0.8_sigma2/in.lmp")
    assert result.returncode != 0
    log = (wd / "results" / "logs" / "md" / "phi0.8_sigma2" / "lammps_input.log").read_text()
    assert "no attractive well" in log and "phi0.8_sigma2.nc" in log
    assert not (wd / "results" / "md" / "phi0.8_sigma2" / "in.lmp").exists()


BISECT = """md:
  t_placement: bisect
  anneal_rate: 0.2
  dump_interval: 100
  bisect:
    coarse: [0.4, 1.2]
    ladder_step: 0.2
    resolution: 0.4
    block_steps: 500
    min_steps: 1000
    max_steps: 1500
  snapshots:
    - {n_particles: 300, temperature: 0.4}
  anneal_check:
    - {n_particles: 300, temperature: 0.4}
"""


@pytest.mark.workflow
@pytest.mark.slow
def test_md_bisect_rules_end_to_end(tmp_path):
    """md.t_placement bisect: one md_bisect job per (potential, density, seed) in the dry run, then
    run: each folder holds its runs and boundary.nc, state.nc the union of the temperatures with
    the LAMMPS settings, the slow-anneal check at N = 300, and Fig. 10."""
    wd = _workflow(tmp_path, {"phi0.8_sigma2": {"phi": 0.8, "A": 0.1}, "phi0.76_sigma2": {"phi": 0.76}})
    (wd / "bisect.yaml").write_text(BISECT)
    args = ("--configfile", "tiny.yaml", "bisect.yaml", "--", "results/figures/fig10_md_state.png")
    dry = _snakemake(wd, "-n", *args)
    assert dry.returncode == 0, dry.stderr[-3000:]
    assert re.search(r"^md_bisect\s+8$", dry.stdout, re.M) and not re.search(r"^md\s", dry.stdout, re.M)
    result = _snakemake(wd, *args)
    assert result.returncode == 0, result.stderr[-3000:]
    for key in ("phi0.8_sigma2", "phi0.76_sigma2"):
        for seed in (1, 3):
            rep = wd / "results" / "md" / key / f"seed{seed}"
            for rho in ("0.166667", "0.333333"):
                with xr.open_dataset(rep / f"rho{rho}" / "boundary.nc") as b:
                    assert b.attrs["seed"] == seed and b.sizes["temperature"] >= 2
                    runs = json.loads(b.attrs["runs"])
                    assert all((rep / f"rho{rho}" / r).exists() for r in runs)
                    assert bool(json.loads(b.attrs["slow_anneal_runs"])) == (
                        rho == "0.333333" and b.attrs["t_cl"] == b.attrs["t_cl"]
                    )
            with xr.open_dataset(rep / "state.nc") as st:
                assert st.attrs["md_scheme"] == "bisect" and st.attrs["md_cutoff"] == 4.0
                assert st.sizes["density"] == 2 and set(np.unique(st["label"].values)) <= {-1, *LABELS}
    assert (wd / "results" / "figures" / "fig10_md_state.png").stat().st_size > 1000
