"""sweeps/paper_study.py: the seeds' config layers and the progress of a study's worktree."""

import datetime
import math
import re
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from forcespace import schema
from tests.support.scripts import load_script

ROOT = Path(__file__).resolve().parent.parent


def _driver():
    return load_script("sweeps/paper_study.py")


def test_only_the_first_seed_at_the_papers_n_runs_the_md():
    ps = _driver()
    assert ps.layer(1, md=True) == {"simulate": {"seed": 1}}
    assert ps.layer(2, md=False) == {"simulate": {"seed": 2}, "md": {"seeds": []}}
    assert ps.layer(1, md=False, n_particles=500)["simulate"] == {"seed": 1, "n_particles": 500}


def test_a_cut_of_the_grid_is_carried_by_the_seed_layer_and_a_further_seed_still_runs_no_md():
    ps = _driver()
    cut = yaml.safe_load((ROOT / "sweeps" / "paper_cut.yaml").read_text())
    first, further = ps.layer(1, md=True, cut=cut), ps.layer(2, md=False, cut=cut)
    assert first["simulate"] == {**cut["simulate"], "seed": 1}
    assert first["md"] == cut["md"]
    assert further["md"] == {**cut["md"], "seeds": []}
    assert cut["md"]["seeds"] == [1, 3]  # the cut is not applied in place
    # the further cut over the first: its stresses, the first cut's strain and MD
    both = ps.read_layers([ROOT / "sweeps" / "paper_cut.yaml", ROOT / "sweeps" / "paper_cut_sigma10.yaml"])
    assert both["simulate"] == {"strain": 3.0, "sigma": [0.5, 1, 2, 5, 10]} and both["md"] == cut["md"]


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


def test_a_seed_whose_grid_is_cut_shows_the_cut_points_as_not_run(tmp_path):
    ps = _driver()
    (tmp_path / "seed.yaml").write_text("simulate: {seed: 2, sigma: [0.5, 1, 2, 5, 10]}\n")
    rows = ps.runs(tmp_path)
    cut = {(r["phi"], r["sigma"]) for r in rows if r["state"] == "cut"}
    assert {s for _, s in cut} == {20, 50, 100} and len(cut) == 15
    assert {r["state"] for r in rows if r["sigma"] <= 10} == {"pending"}
    assert ps._cell(rows[-1]) == "not run (cut)"
    # a run stopped when its seed's grid was cut keeps its strain, marked as outside the claims
    (tmp_path / "results" / "checkpoints").mkdir(parents=True)
    xr.Dataset(attrs={"ckpt_strain": 0.9}).to_netcdf(
        tmp_path / "results" / "checkpoints" / "phi0.79_sigma50.ckpt.nc"
    )
    (row,) = [r for r in ps.runs(tmp_path) if (r["phi"], r["sigma"]) == (0.79, 50)]
    assert ps._cell(row) == "running (strain 0.90) (cut, not in the claims)"


def test_progress_of_a_run_held_in_segments_is_its_joined_time_series(tmp_path):
    """A run still in strain segments (results/sim/seg{k}/, not joined) is growing: its strain is
    the last segment's, its eta_r the flow curve of the segments end to end, equal to that of the
    run written as one file; a segment missing in between ends what counts."""
    from forcespace.rheology.dataset import build_flowcurve_dataset
    from forcespace.rheology.synthetic import synthetic_sim

    ps = _driver()
    run = synthetic_sim(0.78, 2.0, eta_r=150.0, n_samples=500, seed=3)
    run.attrs |= {"kn": 400.0, "seed": 1}
    whole = tmp_path / "whole.nc"
    run.to_netcdf(whole)
    cuts = [(0, 200), (200, 500)]
    for k, (a, b) in enumerate(cuts):
        part = run.isel(sample=slice(a, b))
        part.attrs = dict(run.attrs) | {"final_strain": float(run["strain"][b - 1])}
        folder = tmp_path / "results" / "sim" / f"seg{k}"
        folder.mkdir(parents=True)
        part.to_netcdf(folder / "phi0.78_sigma2.nc")
        xr.Dataset().to_netcdf(folder / "phi0.78_sigma2.end.nc")
    (row,) = [r for r in ps.runs(tmp_path) if (r["phi"], r["sigma"]) == (0.78, 2)]
    transient = float(
        yaml.safe_load((ROOT / "sweeps" / "paper.yaml").read_text())["simulate"]["transient_strain"]
    )
    fc = build_flowcurve_dataset([whole], transient, row["min_blocks"])
    assert row["state"] == "flowing" and row["partial"]
    assert row["end"] == float(run["strain"][-1])
    assert row["eta_r"] == float(fc["viscosity"][0]) and row["eta_r_err"] == float(fc["viscosity_err"][0])
    assert ps._cell(row).endswith(f"strain {row['end']:.2f}")
    (tmp_path / "results" / "sim" / "seg0" / "phi0.78_sigma2.end.nc").unlink()  # seg1 alone is no run
    (row,) = [r for r in ps.runs(tmp_path) if (r["phi"], r["sigma"]) == (0.78, 2)]
    assert row["state"] == "pending"


def test_progress_names_the_step_of_a_run_near_jamming(tmp_path):
    """A run made at its own step bound (simulate.near_jamming) says so in its cell; one at the
    default step does not."""
    import json

    from forcespace.rheology.synthetic import synthetic_sim

    ps = _driver()
    for sigma, fraction in ((2.0, None), (5.0, 0.25)):
        run = synthetic_sim(0.8, sigma, eta_r=900.0, n_samples=300, seed=3)
        run.attrs |= {
            "kn": 400.0,
            "seed": 1,
            "final_strain": float(run["strain"][-1]),
            "parameters": json.dumps({"integrator": {"tau_fraction": fraction}}),
        }
        folder = tmp_path / "results" / "sim"
        folder.mkdir(parents=True, exist_ok=True)
        run.to_netcdf(folder / f"phi0.8_sigma{sigma:g}.nc")
    rows = {r["sigma"]: r for r in ps.runs(tmp_path) if r["phi"] == 0.8}
    assert ps._cell(rows[5]).endswith("[tau_fraction 0.25]")
    assert "tau_fraction" not in ps._cell(rows[2])


def test_record_combines_the_seeds_and_puts_n500_beside(tmp_path):
    """A finished study (claims.nc in seed1, seed2 and n500_seed1): the record holds the claims over
    the two seeds, the N = 500 study beside them, each seed's claims.md and seed 1's figures."""
    from forcespace.claims import verdict as vd
    from forcespace.claims.report import write_all
    from forcespace.claims.settings import Settings

    ps = _driver()
    cfg = Settings()
    for name, value in (("seed1", 0.5), ("seed2", 0.52), ("n500_seed1", 0.0)):
        results = tmp_path / name / "results"
        (results / "figures").mkdir(parents=True)
        (tmp_path / name / "seed.yaml").write_text("simulate: {seed: 1}\n")
        row = vd.tested(vd.Row("a", "a1", "s", "stat", "1", ">", 0.1), value, 0.05, cfg.n_sigmas)
        write_all([row], cfg, {}, results / "claims.nc", results / "claims.md")
    (tmp_path / "seed1" / "results" / "figures" / "fig01_flow_curve.png").write_bytes(b"png")
    after_freeze = (ps.freeze_time() + datetime.timedelta(hours=1)).strftime("%Y-%m-%dT%H:%M:%SZ")
    for rho, temperatures in (("rho0.1", [0.2, 0.4, 0.8]), ("rho0.2", [0.2, 0.3, 0.4, 0.8])):
        folder = tmp_path / "seed1" / "results" / "md" / "phi0.8_sigma2" / "seed1" / rho
        folder.mkdir(parents=True)
        processes = 1 + 2 * len(temperatures)  # the anneal, two production blocks a temperature
        xr.Dataset(
            {"cpu_seconds": ("lammps_process", np.full(processes, 360.0))},
            coords={"temperature": temperatures},
            attrs={"history": f"{after_freeze} md-bisect", "runs": "", "slow_anneal_runs": "", "t_cl": 0.4},
        ).to_netcdf(folder / "boundary.nc")
    out = tmp_path / "record"
    out.mkdir()
    (out / "comparisons.yaml").write_text("1: thickening steepens with phi, as in the paper\n")
    # a segment written a minute before the statistics' freeze: the record refuses, naming it
    segment = tmp_path / "seed2" / "results" / "sim" / "seg0" / "phi0.8_sigma2.nc"
    segment.parent.mkdir(parents=True)
    frozen = ps.freeze_time()
    for minutes in (-1, 1):
        stamp = (frozen + datetime.timedelta(minutes=minutes)).strftime("%Y-%m-%dT%H:%M:%SZ")
        xr.Dataset(attrs={"history": f"{stamp} python -m forcespace simulate"}).to_netcdf(segment)
        if minutes < 0:
            with pytest.raises(SystemExit, match=f"before the statistics' freeze.*{segment}"):
                ps.record(tmp_path, out)
            assert not (out / "provenance.md").exists()  # refused before any page is written
    ps.record(tmp_path, out)
    provenance = (out / "provenance.md").read_text()
    assert "frozen at commit 2a512ec" in provenance and re.search(r"\| seed2 \| \w* \| 1 \|", provenance)
    figures = (out / "figures.md").read_text()
    assert (
        "| Fig. 1 | eta_r against" in figures and "thickening steepens with phi, as in the paper |" in figures
    )
    assert (
        "| Fig. 5 | the DBSCAN method, a schematic (nothing to reproduce) | - | (not compared yet) |"
        in figures
    )
    assert (
        "| a1 | > 0.1 | 0.5 ± 0.05 (reproduced) | 0.52 ± 0.05 (reproduced) |"
        in (out / "claims_seeds.md").read_text()
    )
    beside = (out / "claims_n500_n2000.md").read_text()
    assert "| part | test | N = 500 (seed1) | N = 2000 (2 seeds) |" in beside
    assert "| a1 | > 0.1 | 0 ± 0.05 (not resolved, error too large) | 0.51 ± 0.035 (reproduced) |" in beside
    assert (out / "claims_seed2.md").exists() and (out / "figures" / "fig01_flow_curve.png").exists()
    assert (out / "progress.md").exists() and (tmp_path / "claims_seeds.nc").exists()
    assert "| a1 |" not in (out / "unresolved.md").read_text()  # combined, a1 is decided
    # N = 500 alone leaves a1 open: 0 ± 0.05 against > 0.1 at k = 2 needs the error at 0.05, so the
    # strain as it is (factor 1); the grid then costs (2 + 1) x 10 + 100 CPU s
    ps.unresolved_page(tmp_path / "n500_seed1" / "results" / "claims.nc", tmp_path / "u.md", 2, 1, (10, 100))
    assert "| a1 | 0 ± 0.05 | > 0.1 | - | 2 | 0.0361 |" in (tmp_path / "u.md").read_text()
    cost = (out / "cost.md").read_text()
    assert all(f"## {name} " in cost for name in ("seed1", "seed2", "n500_seed1"))
    assert (
        "MD: 2 md_bisect jobs holding 7 MD runs" in cost and "in 16 LAMMPS processes, 1.60 CPU hours" in cost
    )


def test_the_strain_to_resolve_is_where_the_error_shrunk_as_strain_to_the_minus_half_decides():
    """strain_factor (of the unresolved page) against the claims' own decide(): with the error
    divided by sqrt(factor) a little more, the part is decided; a little less, it is still open."""

    from forcespace.claims.verdict import NOT_RESOLVED, decide, interval, strain_factor

    k = 2.0
    for value, error, test, threshold in (
        (0.5, 0.4, ">", 0.1),
        (-0.05, 0.05, "|x| <", 0.1),
        (0.3, 0.2, "<", 0.2),
    ):
        factor = strain_factor(value, error, test, threshold, k)
        assert 1 < factor < math.inf
        decided = decide(test, threshold, *interval(value, error / math.sqrt(factor * 1.02), k))
        still_open = decide(test, threshold, *interval(value, error / math.sqrt(factor * 0.98), k))
        assert decided != NOT_RESOLVED and still_open == NOT_RESOLVED
    assert strain_factor(0.1, 0.05, ">", 0.1, k) == math.inf  # on the threshold: never
    assert strain_factor(0.9, 0.05, ">", 0.1, k) == 1.0  # already decided


def test_progress_flags_an_error_from_fewer_than_min_blocks_blocks(tmp_path):
    """A flowing run whose production strain holds fewer blocks than rheology.min_blocks (a long
    autocorrelation time in a short run) shows its error flagged and drawn without an error bar;
    a run with many blocks shows its count unflagged; a seed's own min_blocks moves the flag."""
    from forcespace.rheology.synthetic import synthetic_sim

    ps = _driver()
    tree = tmp_path / "seed1"
    (tree / "results" / "sim").mkdir(parents=True)
    (tree / "seed.yaml").write_text("simulate: {seed: 1}\n")
    # 0.01 strain per sample, production after strain 1: 1900 samples at tau_int ~ 1 sample (rho 0.3),
    # 200 samples at tau_int ~ 100 samples (rho 0.99; blocks of 5 tau_int: 2 blocks of this draw)
    for sigma, rho, n in ((0.5, 0.3, 2000), (1, 0.99, 300)):
        ds = synthetic_sim(0.76, sigma, 40.0, n_samples=n, rho=rho, seed=3)
        ds.attrs.update(final_strain=float(ds["strain"].values[-1]), kn=1.0, seed=1)
        ds.to_netcdf(tree / "results" / "sim" / f"phi0.76_sigma{sigma:g}.nc")
    assert ps.min_blocks(tree) == schema.config(ROOT / "config.yaml")["rheology"]["min_blocks"]
    rows = {r["sigma"]: r for r in ps.runs(tree) if r["state"] == "flowing"}
    many, few = rows[0.5], rows[1]
    assert many["n_blocks"] > many["min_blocks"] > few["n_blocks"] >= 1
    assert ps._cell(many).endswith(f"({many['n_blocks']} blocks)") and not ps.too_few_blocks(many)
    assert ps.too_few_blocks(few)
    cell = ps._cell(few)
    assert f"({few['n_blocks']} block" in cell and f"< min_blocks {few['min_blocks']}" in cell
    # the flag is flowcurve.nc's own: its too-few-samples bit on the same runs, with that min_blocks
    from forcespace.rheology.dataset import build_flowcurve_dataset
    from forcespace.rheology.flowcurve import STATUS_FEW_SAMPLES

    sims = [tree / "results" / "sim" / f"phi0.76_sigma{s:g}.nc" for s in (0.5, 1)]
    transient = yaml.safe_load((ROOT / "sweeps" / "paper.yaml").read_text())["simulate"]["transient_strain"]
    fc = build_flowcurve_dataset(sims, transient, few["min_blocks"])
    assert fc["n_blocks"].values.tolist() == [many["n_blocks"], few["n_blocks"]]
    assert [bool(v & STATUS_FEW_SAMPLES) for v in fc["status"].values] == [False, True]
    seeds = ps.progress(tmp_path, tmp_path / "progress.md")
    table = (tmp_path / "progress.md").read_text()
    assert f"| 0.76 | 1 | {ps._cell(few)} |" in table and "too few, not fitted" in table
    assert seeds["seed1"][1]["n_blocks"] == few["n_blocks"]
    # the seed's own config sets the count: every run below 10^4 blocks is flagged
    (tree / "seed.yaml").write_text("simulate: {seed: 1}\nrheology: {min_blocks: 10000}\n")
    assert all(ps.too_few_blocks(r) for r in ps.runs(tree) if r["state"] == "flowing")


def test_a_comparison_says_where_a_part_fails_from_the_claims_themselves(tmp_path):
    """{d3 not reproduced} in comparisons.yaml becomes the stresses at which the claims decided d3
    not reproduced: the highest ones as 'sigma >= 5', others listed; an unknown part is refused
    naming the file, the figure and the placeholder."""

    from forcespace.claims import verdict as vd
    from forcespace.claims.report import write_all
    from forcespace.claims.seeds import read_rows
    from forcespace.claims.settings import Settings

    ps = _driver()
    cfg = Settings()
    sigmas = [0.5, 1, 2, 5, 10, 20]
    # depth < 0.5 at k = 2: d3 passes at 0.5-2 and fails from 5 on; d1 fails at 1 alone and straddles
    # the threshold at 10
    depth = vd.tested_all(
        vd.Row("d", "d3", "s", "stat", "1", "<", 0.5), [f"sigma={s:g}" for s in sigmas],
        [0.05, 0.08, 0.2, 0.58, 0.67, 0.67], [0.01, 0.01, 0.03, 0.03, 0.01, 0.01], cfg.n_sigmas,
    )  # fmt: skip
    other = vd.tested_all(
        vd.Row("d", "d1", "s", "stat", "1", "<", 0.5), [f"sigma={s:g}" for s in sigmas],
        [0.1, 0.7, 0.1, 0.1, 0.49, 0.1], [0.01] * 6, cfg.n_sigmas,
    )  # fmt: skip
    claims = tmp_path / "claims.nc"
    write_all([other, depth], cfg, {}, claims, tmp_path / "claims.md")
    rows, _ = read_rows(claims)
    assert ps.decided_at(rows, "d3", "not reproduced", cfg.n_sigmas) == "sigma >= 5"
    assert ps.decided_at(rows, "d3", "reproduced", cfg.n_sigmas) == "sigma = 0.5, 1, 2"
    assert ps.decided_at(rows, "d1", "not reproduced", cfg.n_sigmas) == "sigma = 1"
    assert ps.decided_at(rows, "d1", "not resolved", cfg.n_sigmas) == "sigma = 10"
    (tmp_path / "comparisons.yaml").write_text("7: 0.76 grows a hump too at {d3 not reproduced} (claim d3)\n")
    ps.figures_page(tmp_path, tmp_path / "comparisons.yaml", claims)
    assert "| 0.76 grows a hump too at sigma >= 5 (claim d3) |" in (tmp_path / "figures.md").read_text()
    (tmp_path / "comparisons.yaml").write_text("7: at {x9 not reproduced}\n")
    with pytest.raises(
        SystemExit, match=r"comparisons.yaml: figure 7: \{x9 not reproduced\} names part 'x9'"
    ):
        ps.figures_page(tmp_path, tmp_path / "comparisons.yaml", claims)


def test_the_time_to_go_prices_each_run_at_its_own_cost_and_a_pending_one_at_its_nearest_stress():
    """hours_to_go: a growing run's strain to go at its seconds per strain so far; a pending
    run at that of the nearest stress (in log sigma) of its phi, or of any phi when its own has none."""
    ps = _driver()
    rows = [
        dict(phi=0.8, sigma=2.0, state="flowing", partial=True, end=4.0, s_per_strain=360.0),
        dict(phi=0.8, sigma=10.0, state="running", partial=True, end=8.0, ckpt=10.0, s_per_strain=720.0),
        dict(phi=0.8, sigma=5.0, state="pending"),
        dict(phi=0.77, sigma=1.0, state="pending"),
        dict(phi=0.8, sigma=20.0, state="jammed", end=0.3, s_per_strain=1e6),
    ]
    for row in rows:
        row["to_go"] = ps._strain_to_go(row, 11.0)
    assert [r["to_go"] for r in rows] == [7.0, 1.0, 11.0, 11.0, 0.0]
    # 7 x 360 + 1 x 720 + 11 x 720 (sigma 10 is nearer 5 than 2 is) + 11 x 360 (phi 0.77: sigma 2)
    assert math.isclose(ps.hours_to_go(rows), (7 * 360 + 720 + 11 * 720 + 11 * 360) / 3600)
    assert math.isnan(ps.hours_to_go([dict(phi=0.8, sigma=1.0, state="pending", to_go=11.0)]))
