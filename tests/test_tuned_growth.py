"""A tuned study that can grow (docs/contact_model.md "The tuned rule", `overlap_production_strain`):
the tuned rule's n is the run's own production (null, the default) or the production strain the
config names. Set, the tuned kn does not depend on simulate.strain: a shorter run is the start of a
longer one, value for value, and raising the strain in the workflow adds segments instead of
rerunning segment 0. Null, the strain stays a rerun trigger of a tuned run, as before."""

import io
import json
import re

import numpy as np
import pytest
import xarray as xr

from forcespace.cli import main
from forcespace.simulate.dataset import read_run, read_sim
from forcespace.simulate.params import ModelParameters, RunParameters
from forcespace.simulate.run import simulate
from tests.support.workflow import copy_workflow, snakemake
from tests.test_continuation import assert_same_run

#: N = 64 at phi 0.78, sigma 2 flows; the adaptation starts at 0.02 and ends at 0.2, so that runs to
#: 0.4 and 0.6 have productions of 0.2 and 0.4 strain (n = 20 and 40 blocks of 0.01)
SETTINGS = dict(n=64, phi=0.78, sigma=2.0, transient_strain=0.2, sample_interval=0.005, snapshot_interval=0.1)


def _params(strain, production=None):
    model = ModelParameters(
        contact_stiffness="tuned",
        overlap_target=0.03,
        kn_start_strain=0.02,
        overlap_production_strain=production,
    )
    return RunParameters(strain=strain, seed=1, model=model, **SETTINGS)


def _run(strain, production=None):
    ds = simulate(_params(strain, production), progress=io.StringIO())
    assert ds.attrs["stop_reason"] == "strain"
    return ds


def test_null_is_the_runs_own_production_and_a_value_moves_kn():
    """Null and the run's own production strain (0.6 - 0.2) give the same run bit for bit; a longer
    production (more blocks, a higher quantile of their largest) gives a stiffer kn."""
    own, named = _run(0.6), _run(0.6, production=0.4)
    assert_same_run(own, named)
    longer = _run(0.6, production=10.0)
    assert longer.attrs["kn"] > own.attrs["kn"]
    assert longer.attrs["production_max_overlap"] < own.attrs["production_max_overlap"]


def test_a_set_production_makes_the_tuned_kn_independent_of_the_strain():
    """Runs to strain 0.4 and 0.6, same seed: with overlap_production_strain set, the same frozen kn
    and the shorter run's samples are the longer run's first ones, value for value; with null the
    two tune to different kn (the test tells the two apart)."""
    short, long_ = _run(0.4, production=10.0), _run(0.6, production=10.0)
    assert short.attrs["kn"] == long_.attrs["kn"]
    first = long_["strain"].values <= short["strain"].values[-1]
    assert first.sum() == short.sizes["sample"]
    for name in short.data_vars:
        if "sample" in short[name].dims:
            assert np.array_equal(short[name].values, long_[name].values[first], equal_nan=True), name
    assert np.array_equal(short["position"].values, long_["position"].values[: short.sizes["snapshot"]])
    own_short, own_long = _run(0.4), _run(0.6)
    assert abs(own_short.attrs["kn"] / own_long.attrs["kn"] - 1) > 0.05


def test_a_set_production_continues_a_tuned_run_to_a_raised_strain(tmp_path):
    """Segment 0 made as a run to strain 0.4, extended with the raised strain 0.6 as the workflow
    does: the joined run equals the run to 0.6 at once, bit for bit."""
    seg0, end0 = tmp_path / "seg0.nc", tmp_path / "seg0.end.nc"
    simulate(_params(0.4, 10.0), out=seg0, segment_end=0.4, end_state=end0, progress=io.StringIO())
    seg1 = tmp_path / "seg1.nc"
    simulate(
        _params(0.6, 10.0), out=seg1, segment_end=0.6, extend=end0, end_state=tmp_path / "seg1.end.nc",
        progress=io.StringIO(),
    )  # fmt: skip
    assert_same_run(_run(0.6, production=10.0), read_run([seg0, seg1]))


def test_the_value_is_recorded_with_the_model_and_read_downstream(tmp_path, capsys):
    """sim.nc's `parameters` carries it under "model" (null when unset); flowcurve reads the run; a
    step-up start from the file takes it as every model parameter; a bad value is refused by name."""
    sim, unset = tmp_path / "sim.nc", tmp_path / "unset.nc"
    base = ["simulate", "--n", "64", "--phi", "0.78", "--sigma", "2", "--strain", "0.3"]
    base += ["--transient-strain", "0.25", "--contact-stiffness", "tuned"]
    assert main([*base, "--overlap-production-strain", "10", "--out", str(sim)]) == 0
    assert main([*base, "--out", str(unset)]) == 0
    model = json.loads(read_sim(sim).attrs["parameters"])["model"]
    assert model["overlap_production_strain"] == 10.0
    assert json.loads(read_sim(unset).attrs["parameters"])["model"]["overlap_production_strain"] is None
    assert read_sim(sim).attrs["model_overlap_production_strain"] == 10.0
    assert read_sim(unset).attrs["model_overlap_production_strain"] == "none"  # netCDF has no null
    flow = tmp_path / "flowcurve.nc"
    assert main(["flowcurve", str(sim), "--transient-strain", "0.25", "--out", str(flow)]) == 0
    with xr.open_dataset(flow) as fc:
        assert float(fc["kn"].values.ravel()[0]) == float(read_sim(sim).attrs["kn"])
    up = tmp_path / "up.nc"
    assert main([*base[:6], "4", *base[7:], "--initial", str(sim), "--out", str(up)]) == 0
    assert json.loads(read_sim(up).attrs["parameters"])["model"]["overlap_production_strain"] == 10.0
    capsys.readouterr()
    for bad in ("0", "-1"):
        assert main([*base, "--overlap-production-strain", bad, "--out", str(tmp_path / "bad.nc")]) == 2
        assert "overlap_production_strain" in capsys.readouterr().err
    assert not (tmp_path / "bad.nc").exists()


# --------------------------------------------------------------------------- the workflow

ONE_STATE = """simulate:
  phi: [0.78]
  sigma: [2]
  n_particles: 64
  strain: {strain}
  segment_strain: 0.3
  transient_strain: 0.25
  snapshot_interval: 0.1
  contact_stiffness: tuned
  overlap_production_strain: {production}
rheology:
  transient_strain: 0.25
md:
  potentials: [{{phi: 0.78, sigma: 2}}]
"""
SEG0 = "results/sim/seg0/phi0.78_sigma2.nc"
RUN = "results/sim/phi0.78_sigma2.nc"


def _scheduled_segments(wd):
    """The simulate jobs a dry run of the joined run schedules (their segment files)."""
    result = snakemake(wd, RUN, "-n", "--configfile", "sweeps/smoke.yaml", "one.yaml")
    text = result.stdout + result.stderr
    assert result.returncode == 0, text[-3000:]
    pattern = r"^rule simulate:\n(?:    (?!output:).*\n)*    output: ([^,\n]+)"
    return set(re.findall(pattern, text, re.M))


@pytest.mark.workflow
@pytest.mark.parametrize("production, rerun", [("10.0", set()), ("null", {SEG0})])
def test_a_raised_strain_reruns_segment_0_of_a_tuned_run_only_without_a_set_production(
    tmp_path, production, rerun
):
    """Segment 0 (strain 0.3) made, then the strain raised to 0.6: a dry run schedules segment 1 and,
    with overlap_production_strain null (the tuned kn aims at the run's own production), segment 0
    again; set, segment 0 stays."""
    wd = copy_workflow(tmp_path)
    (wd / "one.yaml").write_text(ONE_STATE.format(strain=0.3, production=production))
    done = snakemake(wd, SEG0, "--cores", "1", "--configfile", "sweeps/smoke.yaml", "one.yaml", timeout=600)
    assert done.returncode == 0, (done.stdout + done.stderr)[-5000:]
    assert _scheduled_segments(wd) == set(), "a dry run at the same strain schedules no segment"
    (wd / "one.yaml").write_text(ONE_STATE.format(strain=0.6, production=production))
    assert _scheduled_segments(wd) == {"results/sim/seg1/phi0.78_sigma2.nc"} | rerun
