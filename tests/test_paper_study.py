"""sweeps/paper_study.py: the seeds' config layers and the progress of a study's worktree."""

import importlib.util
import sys
from pathlib import Path

import xarray as xr
import yaml

ROOT = Path(__file__).resolve().parent.parent


def _driver():
    sys.path.insert(0, str(ROOT / "sweeps"))
    spec = importlib.util.spec_from_file_location("paper_study", ROOT / "sweeps" / "paper_study.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_only_the_first_seed_at_the_papers_n_runs_the_md():
    ps = _driver()
    assert ps.layer(1, md=True) == {"simulate": {"seed": 1}}
    assert ps.layer(2, md=False) == {"simulate": {"seed": 2}, "md": {"seeds": []}}
    assert ps.layer(1, md=False, n_particles=500)["simulate"] == {"seed": 1, "n_particles": 500}


def test_progress_of_a_worktree_names_every_state_point(tmp_path):
    """An empty worktree has the paper grid pending; a checkpoint makes its state point running at
    the checkpoint's strain."""
    ps = _driver()
    grid = yaml.safe_load((ROOT / "sweeps" / "paper.yaml").read_text())["simulate"]
    rows = ps.runs(tmp_path)
    assert len(rows) == len(grid["phi"]) * len(grid["sigma"])
    assert {r["state"] for r in rows} == {"pending"}
    (tmp_path / "results" / "checkpoints").mkdir(parents=True)
    xr.Dataset(attrs={"ckpt_strain": 2.5}).to_netcdf(
        tmp_path / "results" / "checkpoints" / "phi0.8_sigma5.ckpt.nc"
    )
    (row,) = [r for r in ps.runs(tmp_path) if (r["phi"], r["sigma"]) == (0.8, 5)]
    assert row["state"] == "running" and row["end"] == 2.5
    assert ps._cell(row) == "running (strain 2.50)"
