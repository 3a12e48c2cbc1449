"""The contact model as a choice: stiffness modes, bad values, the overlap guard, overlaps."""

import io
import runpy
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import yaml

from forcespace.cli import main
from forcespace.errors import UserError
from forcespace.simulate.dataset import TIMESERIES, build_sim_dataset, read_sim, snapshot
from forcespace.simulate.integrator import System
from forcespace.simulate.params import IntegratorParameters, ModelParameters, RunParameters, kn_of
from forcespace.simulate.run import simulate

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = ROOT / "workflow/schemas/config.schema.yaml"

SMALL = ["simulate", "--n", "150", "--phi", "0.8", "--sigma", "10", "--strain", "0.05"]


def test_fixed_stiffness_is_independent_of_sigma_and_scaled_is_proportional():
    sigmas = np.array([0.5, 2.0, 10.0, 100.0])
    fixed = ModelParameters(contact_stiffness="fixed", kn=3000.0, kn_per_sigma=50.0)
    scaled = ModelParameters(contact_stiffness="scaled", kn=3000.0, kn_per_sigma=50.0)
    assert [kn_of(fixed, s) for s in sigmas] == [3000.0] * 4
    np.testing.assert_allclose([kn_of(scaled, s) for s in sigmas], 50.0 * sigmas, rtol=0, atol=0)
    # the defaults are today's model: kn = 200 sigma, kt = 0.5 kn, mu = 1
    d = ModelParameters()
    assert (d.contact_stiffness, d.kn_per_sigma, d.kt_ratio, d.mu) == ("scaled", 200.0, 0.5, 1.0)
    assert kn_of(d, 7.0) == 1400.0
    # and the springs the integrator uses are these, kt = kt_ratio kn
    radius, box = np.ones(4), np.array([20.0, 20.0])
    for sigma in (2.0, 20.0):
        system = System(radius, box, sigma, fixed, IntegratorParameters())
        assert system.kn == 3000.0 and system.kt == fixed.kt_ratio * 3000.0


@pytest.mark.parametrize(
    "changes, word",
    [
        ({"kn": -5.0, "contact_stiffness": "fixed"}, "kn"),
        ({"kn": 0.0}, "kn"),
        ({"kn_per_sigma": -1.0}, "kn_per_sigma"),
        ({"contact_stiffness": "soft"}, "contact_stiffness"),
        ({"kt_ratio": -0.5}, "kt_ratio"),
        ({"mu": -1.0}, "mu"),
    ],
)
def test_bad_contact_parameters_are_refused_by_name(changes, word):
    with pytest.raises(UserError, match=word):
        ModelParameters(**changes).validate()


@pytest.mark.parametrize(
    "args, word",
    [
        (["--contact-stiffness", "fixed", "--kn", "-5"], "kn"),
        (["--kn-per-sigma", "0"], "kn_per_sigma"),
        (["--max-overlap", "0"], "blowup_overlap"),
        (["--mu", "-1"], "mu"),
    ],
)
def test_cli_refuses_bad_contact_values_and_writes_nothing(tmp_path, capsys, args, word):
    out = tmp_path / "sim.nc"
    assert main(SMALL + args + ["--out", str(out)]) == 2
    assert word in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_cli_refuses_an_unknown_stiffness_mode(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(SMALL + ["--contact-stiffness", "soft", "--out", str(tmp_path / "sim.nc")])
    assert exc.value.code == 2
    assert "--contact-stiffness" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_schema_takes_the_contact_keys_and_refuses_bad_values():
    from snakemake.utils import validate

    config = yaml.safe_load((ROOT / "config.yaml").read_text())
    validate(config, str(SCHEMA))
    sim = config["simulate"]
    assert (sim["contact_stiffness"], sim["kn_per_sigma"], sim["kt_ratio"], sim["mu"]) == (
        "scaled",
        200,
        0.5,
        1,
    )
    assert sim["max_overlap"] == IntegratorParameters().blowup_overlap
    for key, value in (("kn", -1.0), ("contact_stiffness", "soft"), ("max_overlap", 0), ("mu", -0.1)):
        bad = yaml.safe_load((ROOT / "config.yaml").read_text())
        bad["simulate"][key] = value
        with pytest.raises(Exception, match="(?i)valid"):
            validate(bad, str(SCHEMA))


def test_overlap_guard_reaches_the_integrator_from_the_cli(tmp_path, capsys):
    """At phi 0.80, sigma 10 contacts form within 0.05 strain with overlaps of order 0.005 a (kn = 200
    sigma): a guard of 1e-4 a stops the run naming the limit; kn and the guard come from the flags."""
    out = tmp_path / "sim.nc"
    code = main(
        SMALL + ["--contact-stiffness", "fixed", "--kn", "3000", "--max-overlap", "1e-4", "--out", str(out)]
    )
    assert code == 3
    err = capsys.readouterr().err
    assert "> 0.0001 a" in err
    assert not out.exists()


def test_overlap_guard_and_stiffness_reach_the_integrator_from_the_config(tmp_path, monkeypatch):
    """The rule script maps simulate.max_overlap and the contact keys to the stage's flags."""
    from snakemake.utils import validate

    config = {
        "simulate": {
            "n_particles": 150,
            "strain": 0.05,
            "transient_strain": 0.01,
            "contact_stiffness": "fixed",
            "kn": 3000.0,
            "max_overlap": 1e-4,
        }
    }
    validate(config, str(SCHEMA))  # fills the defaults, as the Snakefile does
    log = tmp_path / "simulate.log"
    monkeypatch.syspath_prepend(str(ROOT / "workflow/scripts"))
    from _common import stage_params  # the rule's params, as workflow/rules/simulate.smk builds them

    class Outputs(list):  # Snakemake's named list: the segment file first, `end` its end state
        end = str(tmp_path / "sim.end.nc")

    fake = SimpleNamespace(
        params=SimpleNamespace(
            stage=stage_params(config, "simulate"), start="random", checkpoint=str(tmp_path / "ckpt.nc")
        ),
        config=config,
        wildcards=SimpleNamespace(phi="0.8", sigma="10", segment="0"),
        input=SimpleNamespace(lower=[]),
        output=Outputs([str(tmp_path / "sim.nc")]),
        log=[str(log)],
    )
    with pytest.raises(SystemExit) as exc:
        runpy.run_path(str(ROOT / "workflow/scripts/simulate.py"), init_globals={"snakemake": fake})
    assert exc.value.code == 3
    text = log.read_text()
    assert "--contact-stiffness fixed" in text and "--kn 3000.0" in text and "--max-overlap 0.0001" in text
    assert "> 0.0001 a" in text
    assert not (tmp_path / "sim.nc").exists() and not (tmp_path / "sim.end.nc").exists()
    sys.modules.pop("_common", None)


def test_mean_overlap_matches_the_snapshot_gaps_and_fixed_kn_is_recorded():
    """mean_overlap of a sample is the mean of -gap over the pairs in contact of the snapshot taken at
    the same step (recorded independently); 0 <= mean <= max."""
    for kn in (3000.0, 300.0):
        p = RunParameters(
            n=150,
            phi=0.8,
            sigma=10.0,
            strain=0.06,
            transient_strain=0.02,
            sample_interval=0.002,
            snapshot_interval=0.01,
            model=ModelParameters(contact_stiffness="fixed", kn=kn),
        )
        ds = simulate(p, progress=io.StringIO())
        assert ds.attrs["kn"] == kn and ds.attrs["model_contact_stiffness"] == "fixed"
        mean, big = ds["mean_overlap"].values, ds["max_overlap"].values
        assert np.all(mean >= 0) and np.all(mean <= big + 1e-15)
        matched = 0
        for k in range(ds.sizes["snapshot"]):
            s = snapshot(ds, k)
            i = np.flatnonzero(ds["strain"].values == s.strain)
            contact = s.contact_state > 0
            if i.size and contact.any():
                assert mean[i[0]] == pytest.approx(-s.gap[contact].mean(), rel=1e-12)
                matched += 1
        assert matched >= 2


def test_files_without_mean_overlap_still_read(tmp_path):
    """A sim-1 file (no mean_overlap) reads through read_sim and read_timeseries, as NaN."""
    from forcespace.io import write_dataset
    from forcespace.simulate.dataset import read_timeseries

    n = 5
    ts = {name: np.linspace(0.0, 1.0, n) for name in TIMESERIES if name != "mean_overlap"}
    ds = build_sim_dataset(ts, [], np.ones(4), {"phi": 0.8, "sigma": 2.0, "N": 4, "jammed": 0}, {}, 1, "test")
    ds = ds.drop_vars("mean_overlap")
    ds.attrs["contract"] = "sim-1"
    path = tmp_path / "old.nc"
    write_dataset(ds, path)
    for read in (read_sim, read_timeseries):
        got = read(path)
        assert got["mean_overlap"].sizes["sample"] == n and np.all(np.isnan(got["mean_overlap"].values))
        np.testing.assert_array_equal(got["max_overlap"].values, ts["max_overlap"])
    # a missing series that every version has is still an error naming it
    write_dataset(ds.drop_vars("max_overlap"), tmp_path / "broken.nc")
    from forcespace.errors import ContractError

    for read in (read_sim, read_timeseries):
        with pytest.raises(ContractError, match="max_overlap"):
            read(tmp_path / "broken.nc")


def test_fixed_and_scaled_give_the_same_run_at_the_same_kn():
    """The two modes differ only in how kn is set: fixed kn = 300 at sigma 10 is scaled kn_per_sigma = 30."""
    out = []
    for model in (
        ModelParameters(contact_stiffness="fixed", kn=300.0),
        ModelParameters(contact_stiffness="scaled", kn_per_sigma=30.0),
    ):
        p = RunParameters(n=150, phi=0.8, sigma=10.0, strain=0.02, transient_strain=0.01, model=model)
        out.append(simulate(p, progress=io.StringIO()))
    a, b = out
    assert a.attrs["kn"] == b.attrs["kn"] == 300.0
    for name in ("viscosity", "mean_overlap", "max_overlap"):
        np.testing.assert_array_equal(a[name].values, b[name].values)
    np.testing.assert_array_equal(a["position"].values, b["position"].values)
