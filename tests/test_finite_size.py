"""sweeps/finite_size.py, the finite-size, seed and start study's driver: every group's config layer
is a config the workflow takes, the fraction of seeds jammed has its Wilson interval, eta_r its
error between seeds, and the table reads the groups' finished runs as the flowcurve stage does."""

import itertools
from pathlib import Path

import jsonschema
import numpy as np
import pytest
import yaml

from forcespace import schema
from forcespace.configdoc import SCHEMA
from forcespace.rheology.dataset import build_flowcurve_dataset
from forcespace.rheology.synthetic import synthetic_sim
from tests.support.scripts import load_script

ROOT = Path(__file__).resolve().parents[1]


def _driver():
    return load_script("sweeps/finite_size.py")


@pytest.mark.parametrize("large_start", [None, "random", "step_up"])
def test_every_group_is_a_config_the_workflow_takes(tmp_path, large_start):
    """Over config.yaml each group's layer validates against the schema, and its MD potentials lie
    on its own grid (the workflow refuses the config otherwise, before any job: md.smk)."""
    fs = _driver()
    groups = fs.groups(large_start)
    assert len(groups) == 6 + (4 if large_start else 0)
    for name, g in groups.items():
        (tmp_path / "study.yaml").write_text(yaml.safe_dump(fs.layer(g), sort_keys=False))
        config = schema.config(ROOT / "config.yaml", tmp_path / "study.yaml")
        jsonschema.validate(config, yaml.safe_load(SCHEMA.read_text()))
        sim = config["simulate"]
        assert (sim["n_particles"], sim["seed"], sim["start"]) == (g["n"], g["seed"], g["start"]), name
        grid = set(itertools.product(sim["phi"], sim["sigma"]))
        for p in config["md"]["potentials"]:
            assert (p["phi"], p["sigma"]) in grid, f"{name}: md potential {p} is not on its grid"


def test_the_wilson_interval_of_k_of_n_seeds():
    fs = _driver()
    # z = 1, none of one jammed: centre 1/4, half-width 1/4, so [0, z^2 / (n + z^2)] = [0, 1/2]
    np.testing.assert_allclose(fs.wilson(0, 1), (0.0, 0.0, 0.5), atol=1e-15)
    for n in (2, 3, 5):
        assert fs.wilson(n, n)[1] == pytest.approx(n / (n + 1))  # all jammed: [n / (n + z^2), 1]
        for k in range(n + 1):
            p, low, high = fs.wilson(k, n)
            assert 0 <= low <= p <= high <= 1 and high > low  # never empty, never outside [0, 1]
            mirrored = fs.wilson(n - k, n)
            assert (low, high) == pytest.approx((1 - mirrored[2], 1 - mirrored[1]))  # jammed <-> flowing
    # the width shrinks as 1 / sqrt(n) at a fixed fraction in the normal limit (p (1 - p) / n), to
    # corrections of order z^2 / n, 1e-4 here
    wide, narrow = fs.wilson(5000, 10000), fs.wilson(500000, 1000000)
    assert (wide[2] - wide[1]) / (narrow[2] - narrow[1]) == pytest.approx(10, rel=1e-3)


def test_mean_eta_is_the_spread_between_seeds_or_the_one_runs_block_error():
    fs = _driver()
    assert np.isnan(fs.mean_eta([])).all()
    assert fs.mean_eta([{"eta_r": 300.0, "eta_r_err": 12.0}]) == (300.0, 12.0)
    runs = [{"eta_r": v, "eta_r_err": 1.0} for v in (100.0, 200.0, 300.0)]
    assert fs.mean_eta(runs) == pytest.approx((200.0, 100.0 / np.sqrt(3)))  # std 100 over sqrt(3)


def _group(root: Path, name: str, start: str, runs: dict) -> None:
    tree = root / name
    (tree / "results" / "sim").mkdir(parents=True)
    (tree / "study.yaml").write_text(yaml.safe_dump({"simulate": {"start": start, "transient_strain": 1.0}}))
    for key, ds in runs.items():
        ds.to_netcdf(tree / "results" / "sim" / f"{key}.nc")


def _run(sigma, eta_r, seed, jammed=False):
    ds = synthetic_sim(0.8, sigma, eta_r, n_samples=400, jammed=jammed, seed=seed)
    ds.attrs |= {
        "N": 500, "seed": seed, "final_strain": float(ds["strain"][-1]), "kn": 200.0 * sigma,
        "production_max_overlap": 0.03, "model_overlap_target": 0.03,
    }  # fmt: skip
    return ds


def test_the_table_counts_the_seeds_jammed_and_averages_the_flowing_ones(tmp_path):
    """Two seeds at sigma 5, one jammed: 1 / 2 jammed, eta_r the flowcurve stage's of the other."""
    fs = _driver()
    flowing, jammed = _run(5.0, 400.0, seed=1), _run(5.0, 400.0, seed=2, jammed=True)
    _group(tmp_path / "study", "N500_seed1_random", "random", {"phi0.8_sigma5": flowing})
    _group(tmp_path / "study", "N500_seed2_random", "random", {"phi0.8_sigma5": jammed})
    out = tmp_path / "table.md"
    fs.table(tmp_path / "study", out)
    (row,) = [line for line in out.read_text().splitlines() if line.startswith("| 500 | 0.8 | 5 |")]
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[3:5] == ["random", "1 / 2"]
    path = tmp_path / "study" / "N500_seed1_random" / "results" / "sim" / "phi0.8_sigma5.nc"
    fc = build_flowcurve_dataset([path], 1.0)
    assert cells[6] == f"{float(fc['viscosity'][0]):.0f} ± {float(fc['viscosity_err'][0]):.0f}"
    assert abs(float(fc["viscosity"][0]) - 400.0) < 5 * float(fc["viscosity_err"][0])  # the planted eta_r
    assert out.with_suffix(".png").stat().st_size > 0
