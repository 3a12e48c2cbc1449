"""The step near jamming (simulate.near_jamming): the listed state points' segments take the listed
step bound, every other job keeps its params (a study adds it without rerunning the runs it has),
and the rule script gives the simulator the listed step as its one --tau-fraction flag."""

import _common  # the rule scripts' helper (on pytest's pythonpath)
import jsonschema
import pytest
import yaml

from forcespace import schema
from forcespace.configdoc import SCHEMA
from tests.support.rule_params import job_params
from tests.support.workflow import copy_workflow

NEAR = {"phi": 0.8, "sigma": 5}  # on the default grid


def _simulate_jobs(params: dict) -> dict:
    return {job: p for job, p in params.items() if job.startswith("simulate:")}


@pytest.mark.workflow
def test_listed_states_alone_take_the_near_jamming_step(tmp_path):
    (tmp_path / "plain").mkdir(), (tmp_path / "near").mkdir()
    plain = _simulate_jobs(job_params(copy_workflow(tmp_path / "plain")))
    layer = tmp_path / "near.yaml"
    layer.write_text(yaml.safe_dump({"simulate": {"near_jamming": {"tau_fraction": 0.25, "states": [NEAR]}}}))
    near = _simulate_jobs(job_params(copy_workflow(tmp_path / "near"), str(layer)))
    assert near.keys() == plain.keys() and plain
    listed = {job for job in near if "phi=0.8," in job and job.endswith("sigma=5")}
    assert listed, sorted(near)
    for job in near:
        if job in listed:
            assert near[job]["stage"]["tau_fraction"] == 0.25
            moved = {k for k in near[job]["stage"] if near[job]["stage"][k] != plain[job]["stage"].get(k)}
            assert moved == {"tau_fraction"}, job
        else:  # unset, the key is no trigger: not in the params at all
            assert near[job] == plain[job], job
            assert "tau_fraction" not in near[job]["stage"]


def test_the_listed_step_is_one_flag():
    """simulate.tau_fraction unset gives no flag, in the params or left out of them (as
    segment_params leaves it); a listed state's params give exactly one --tau-fraction, its own."""
    config = schema.config({})
    stage = _common.stage_params(config, "simulate")
    assert "--tau-fraction" not in _common.stage_args("simulate", stage, config)
    del stage["tau_fraction"]
    assert "--tau-fraction" not in _common.stage_args("simulate", stage, config)
    argv = _common.stage_args("simulate", {**stage, "tau_fraction": 0.25}, config)
    assert argv.count("--tau-fraction") == 1
    assert float(argv[argv.index("--tau-fraction") + 1]) == 0.25


def test_a_step_bound_out_of_range_is_refused_by_name():
    """The Snakefile validates the config against the schema: the bound and the state's fields."""
    spec = yaml.safe_load(SCHEMA.read_text())
    for near in ({"tau_fraction": 3.0, "states": [NEAR]}, {"tau_fraction": 0.25, "states": [{"phi": 0.8}]}):
        with pytest.raises(jsonschema.ValidationError, match="near_jamming|3.0|sigma"):
            jsonschema.validate(schema.config({"simulate": {"near_jamming": near}}), spec)
