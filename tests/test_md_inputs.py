"""LAMMPS inputs from potential.nc: content, well depth and units, bad input named."""

import json

import numpy as np
import pytest

from forcespace.cli import main
from forcespace.errors import ContractError, UserError
from forcespace.md.inputs import MDParameters, build_inputs, read_input_parameters, well
from forcespace.md.table import read_table
from forcespace.potential.model import MODEL
from tests.support.potentials import KNOWN, write_potential


def test_input_has_the_protocol_and_its_parameters(tmp_path):
    pot = write_potential(tmp_path / "potential.nc")
    p = MDParameters(n_particles=[1000, 4000], temperatures=[0.3, 1.2], cutoff=4.0, seed=7)
    in_path, table_path = build_inputs(pot, tmp_path / "md", p)
    text = in_path.read_text()
    for command in (
        "units           lj",
        "dimension       2",
        "boundary        p p p",
        "region          box block 0 100 0 100",
        "pair_style      table linear 4000",
        "pair_coeff      1 1 ${table} FORCESPACE 4",
        "create_atoms    1 random ${N} ${seed}",
        "fix             flat all enforce2d",
        "velocity        all create ${T_hi}",
        "fix             thermostat all nvt temp ${T_hi} ${T_lo}",
        "fix             thermostat all nvt temp ${T_lo} ${T_lo}",
        "dump            traj all custom 1000 ${dump} id x y",
        "variable        N index 1000",
        "variable        seed index 7",
    ):
        assert command in text, command
    meta = read_input_parameters(in_path)
    assert meta["fit_parameters"] == KNOWN and meta["n_particles"] == [1000, 4000]
    # the well depth sets the temperature scale: compare with a dense grid and F(r_well) = 0
    r = np.linspace(0.6, 4.0, 400001)
    v = MODEL.V(r, **KNOWN)
    assert meta["eps_well"] == pytest.approx(-v.min(), rel=1e-9)
    assert MODEL.force(meta["r_well"], **KNOWN) == pytest.approx(0.0, abs=1e-9)
    # LJ minimum at 2^(1/6) s, lifted by the Gaussian's tail there
    lj_min = 2 ** (1 / 6)
    assert meta["r_well"] == pytest.approx(lj_min, abs=5e-3)
    assert meta["tau"] == pytest.approx(KNOWN["s"] / np.sqrt(meta["eps_well"]), rel=1e-12)
    assert "T_hi equal 2*v_eps_well" in text
    rr, e, f = read_table(table_path, "FORCESPACE")
    assert rr[0] == pytest.approx(0.6) and rr[-1] == pytest.approx(4.0) and e[-1] == 0.0
    assert meta["energy_shift"] == pytest.approx(MODEL.V(4.0, **KNOWN), rel=1e-12)


def test_well_of_the_pure_lj_model():
    r_well, depth = well({"eps": 0.7, "s": 1.3, "A": 0.0, "h0": 2.0, "w": 0.3}, 0.8, 5.0)
    assert r_well == pytest.approx(2 ** (1 / 6) * 1.3, rel=1e-8)
    assert depth == pytest.approx(0.7, rel=1e-12)


NO_WELL = [{"eps": 0.0}, {"eps": -0.5}, {"eps": 0.2, "A": 20.0, "h0": 2.0, "w": 2.0}]


@pytest.mark.parametrize("params", NO_WELL)
def test_potential_without_attractive_well_is_refused(tmp_path, params):
    pot = write_potential(tmp_path / "flat.nc", **params)
    with pytest.raises(ContractError, match=r"flat\.nc.*fit_parameters.*no attractive well"):
        build_inputs(pot, tmp_path / "md", MDParameters())
    assert not (tmp_path / "md" / "in.lmp").exists() and not (tmp_path / "md" / "pair.table").exists()


def test_potential_missing_parameters_or_file(tmp_path):
    import xarray as xr

    pot = write_potential(tmp_path / "p.nc")
    with xr.open_dataset(pot) as ds:
        cut = ds.isel(parameter=[0, 1, 2, 3], parameter_b=[0, 1, 2, 3]).load()
    cut.to_netcdf(tmp_path / "cut.nc")
    # the potential stage's reader (one contract) names the parameters it expected
    with pytest.raises(ContractError, match=r"cut\.nc.*'parameter'.*expected \['eps', 's', 'A', 'h0', 'w'\]"):
        build_inputs(tmp_path / "cut.nc", tmp_path / "md", MDParameters())
    with xr.open_dataset(pot) as ds:
        failed = ds.load()
    failed["fit_parameters"][:] = np.nan
    failed.attrs["fit_status"] = "failed"
    failed.attrs["fit_status_reason"] = "did not converge"
    failed.to_netcdf(tmp_path / "failed.nc")
    message = r"failed\.nc.*fit_status.*'failed' \(did not converge\).*md.fit_statuses"
    with pytest.raises(ContractError, match=message):
        build_inputs(tmp_path / "failed.nc", tmp_path / "md", MDParameters())
    with pytest.raises(ContractError, match=r"nothere\.nc.*does not exist"):
        build_inputs(tmp_path / "nothere.nc", tmp_path / "md", MDParameters())


@pytest.mark.parametrize(
    "change, message",
    [
        ({"temperatures": [0.5, 2.5]}, "temperature 2.5"),
        ({"n_particles": [20000]}, "n_particles 20000"),
        ({"box": (8.0, 8.0)}, "twice cutoff"),
        ({"production_steps": 1500}, "multiple of dump_interval"),
        ({"timestep": 0.0}, "timestep"),
        ({"table_r_min": 5.0}, "table_r_min"),
        ({"temperatures": [0.0]}, "temperature 0.0 must lie in"),
        ({"temperatures": [-0.5]}, "temperature -0.5 must lie in"),
        ({"cutoff": "auto", "box": (5.0, 5.0)}, "twice cutoff"),
        ({"cutoff": "tail"}, "cutoff must be a number"),
    ],
)
def test_bad_parameters_are_named(tmp_path, change, message):
    pot = write_potential(tmp_path / "p.nc")
    with pytest.raises(UserError, match=message):
        build_inputs(pot, tmp_path / "md", MDParameters(**change))


def test_the_workflow_input_has_no_grid_and_md_run_checks_each_run(tmp_path):
    """Without n_particles and temperatures (the workflow: the grid is rule md's) the input fixes no
    default N or T*, and md-run checks each run's against the input's protocol before LAMMPS."""
    from forcespace.md.runner import run_md

    pot = write_potential(tmp_path / "p.nc")
    in_path, _ = build_inputs(pot, tmp_path / "md", MDParameters(box=(30.0, 30.0)))
    text = in_path.read_text()
    assert "variable        N index" not in text and "variable        T_star index" not in text
    meta = read_input_parameters(in_path)
    assert meta["n_particles"] is None and meta["temperatures"] is None
    bad = ((200, 2.5, r"temperature 2\.5 must lie in \(0, t_start = 2"), (5000, 0.5, "n_particles 5000"))
    for n, t, message in bad:
        with pytest.raises(UserError, match=message):
            run_md(in_path, tmp_path / "run.nc", tmp_path / "run.log", n, t, lmp="/nonexistent/lmp")
    assert not (tmp_path / "work_run").exists() and not (tmp_path / "run.log").exists()


def test_stage_command_line(tmp_path, capsys):
    pot = write_potential(tmp_path / "p.nc")
    out = tmp_path / "md"
    args = ["--n-particles", "500", "--temperatures", "0.4", "--table-spacing", "rsq", "--cutoff", "3.5"]
    code = main(["lammps-input", str(pot), "--out-dir", str(out), *args])
    assert code == 0
    meta = read_input_parameters(out / "in.lmp")
    assert meta["table_spacing"] == "rsq" and meta["cutoff"] == 3.5 and meta["n_particles"] == [500]
    assert "N 4000 RSQ" in (out / "pair.table").read_text()
    assert json.loads(json.dumps(meta)) == meta
    code = main(["lammps-input", str(tmp_path / "missing.nc"), "--out-dir", str(out)])
    assert code == 2 and "missing.nc" in capsys.readouterr().err


def test_foreign_input_file_is_refused(tmp_path):
    (tmp_path / "in.lmp").write_text("units lj\n")
    with pytest.raises(ContractError, match="forcespace-parameters"):
        read_input_parameters(tmp_path / "in.lmp")


def test_potential_stage_output_feeds_lammps_input(tmp_path):
    """The contract between the stages: a potential.nc written by `potential` (from a synthetic
    tiling) becomes a LAMMPS input whose well is the fit's."""
    make_tiles = pytest.importorskip("tests.test_coarse").make_tiles
    make_tiles(
        tmp_path / "tiles.nc", n_snapshots=10, lattice=np.array([[14.0, 1.0], [4.0, 12.0]]), n_clusters=120
    )
    assert (
        main(["coarse-grain", str(tmp_path / "tiles.nc"), "--seed", "2", "--out", str(tmp_path / "c.nc")])
        == 0
    )
    assert main(["potential", str(tmp_path / "c.nc"), "--out", str(tmp_path / "p.nc")]) == 0
    assert main(["lammps-input", str(tmp_path / "p.nc"), "--out-dir", str(tmp_path / "md")]) == 0
    import xarray as xr

    with xr.open_dataset(tmp_path / "p.nc") as ds:
        fit = dict(zip(map(str, ds["parameter"].values), ds["fit_parameters"].values.tolist(), strict=True))
    meta = read_input_parameters(tmp_path / "md" / "in.lmp")
    assert meta["fit_parameters"] == pytest.approx(fit, rel=1e-15)
    assert meta["eps_well"] == pytest.approx(-MODEL.V(meta["r_well"], **fit), rel=1e-12)


def test_a_fit_whose_status_is_not_allowed_is_refused_before_anything_is_written(tmp_path):
    import xarray as xr

    with xr.open_dataset(write_potential(tmp_path / "p.nc")) as ds:
        bound = ds.load()
    bound.attrs.update(fit_status="at_bound", fit_status_reason="w = 0.05 at its lower bound")
    bound.to_netcdf(tmp_path / "bound.nc")
    build_inputs(tmp_path / "bound.nc", tmp_path / "ok", MDParameters())  # simulated by default
    with pytest.raises(ContractError, match=r"bound\.nc.*fit_status.*'at_bound' \(w = 0.05"):
        build_inputs(tmp_path / "bound.nc", tmp_path / "md", MDParameters(fit_statuses=("ok",)))
    assert not (tmp_path / "md").exists() or not any((tmp_path / "md").iterdir())


def test_auto_cutoff_is_the_range_of_the_potential(tmp_path):
    """The tail rule against the LJ well alone, where |V| = f eps at r = s (4 / f)^(1/6) (the r^-12
    term is then 1e-3 of it); with the bump of KNOWN (A 0.5 at h0 2, w 0.3) the range is the root of
    V = f eps_well on the bump's outer flank (brentq, against the rule's grid scan)."""
    from scipy.optimize import brentq

    from forcespace.md.inputs import tail_cutoff

    lj = {"eps": 1.0, "s": 1.0, "A": 0.0, "h0": np.nan, "w": np.nan}
    for f in (0.01, 0.001):
        assert tail_cutoff(lj, 2 ** (1 / 6), 1.0, f) == pytest.approx((4 / f) ** (1 / 6), rel=2e-3)
    pot = write_potential(tmp_path / "p.nc")
    build_inputs(pot, tmp_path, MDParameters(cutoff="auto", cutoff_tail=0.01))
    meta = read_input_parameters(tmp_path / "in.lmp")
    bump = brentq(lambda r: MODEL.V(r, **KNOWN) - 0.01 * meta["eps_well"], 2.0, 5.0)
    assert meta["cutoff"] == pytest.approx(bump, abs=3e-3)  # the scan step s / 1000, rounded up to 1e-3
    # the default table interpolates the visited pairs to 1e-3 of the well depth (the NVE bound)
    assert meta["cutoff_rule"].startswith("auto") and meta["table_energy_error"] < 1e-3
    assert f"FORCESPACE {meta['cutoff']:.10g}" in (tmp_path / "in.lmp").read_text()
