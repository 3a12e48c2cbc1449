"""Configuration: the schema documents and bounds every key and ships with the package; configs and
sweeps validate; config.yaml holds only the default run's choices, and every job's params of the
default run and the smoke sweep are pinned; the reference (docs/config.md) is generated from the
schema; unknown keys are rejected by name, a file that is not YAML by its name and line; the smoke
sweep runs in a directory of its own."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import _common  # the rule scripts' helper (on pytest's pythonpath): the grid keys, NOT_FLAGS
import jsonschema
import pytest
import yaml

from forcespace import schema
from forcespace.configdoc import SCHEMA, readme_section, render
from forcespace.errors import UserError
from tests.support.rule_params import PIN, pinned_digests
from tests.support.workflow import copy_workflow, snakemake

ROOT = Path(__file__).resolve().parents[1]


def _schema():
    return yaml.safe_load(SCHEMA.read_text())


def _walk(spec, path=""):
    for key, sub in spec.get("properties", {}).items():
        yield f"{path}{key}", sub
        if sub.get("type") == "object":
            yield from _walk(sub, f"{path}{key}.")


def test_every_key_is_described_typed_and_defaulted():
    for name, spec in _walk(_schema()):
        assert spec.get("description"), f"{name}: no description"
        assert "type" in spec or "enum" in spec, f"{name}: no type"
        assert "default" in spec, f"{name}: no default"
    for name, spec in [("", _schema()), *_walk(_schema())]:
        if spec.get("type") == "object":
            assert spec.get("additionalProperties") is False, f"{name or 'top'}: accepts unknown keys"


def _merged(sweep):
    """config.yaml, the sweep merged over it, and the schema's defaults: the config Snakemake sees."""
    return schema.config(ROOT / "config.yaml", *([ROOT / sweep] if sweep else []))


@pytest.mark.parametrize(
    "sweep", [None, *sorted(str(p.relative_to(ROOT)) for p in (ROOT / "sweeps").glob("*.yaml"))]
)
def test_configs_validate(sweep):
    jsonschema.validate(_merged(sweep), _schema())


def test_unknown_and_mistyped_keys_are_named():
    config = _merged(None)
    config["simulate"]["n_particle"] = 500  # typo of n_particles
    with pytest.raises(jsonschema.ValidationError, match="n_particle"):
        jsonschema.validate(config, _schema())
    config = _merged(None)
    config["simulate"]["strain"] = -1.0
    with pytest.raises(jsonschema.ValidationError, match="-1.0"):
        jsonschema.validate(config, _schema())


def test_config_reference_matches_schema():
    assert readme_section(ROOT / "docs" / "config.md") == render(), (
        "run `python -m forcespace.configdoc --update`"
    )
    assert "(docs/config.md)" in (ROOT / "README.md").read_text(), "the README links the reference"


# --------------------------------------------------------------------------- config.yaml: choices only

#: the default run's choices that equal the schema's default, stated on purpose: its size and model
#: (the keys the paper's sweep changes) and its tier; every grid key (NOT_FLAGS "grid") is stated too
CHOICES = {
    "simulate.n_particles", "simulate.contact_stiffness", "simulate.kn_per_sigma", "simulate.start",
    "claims.tier",
}  # fmt: skip


def test_config_yaml_states_only_choices():
    """No value of config.yaml equals its schema default by accident: each that does is a grid key
    or a named choice of the default run."""
    grid = {
        f"{section}.{key}"
        for section, keys in _common.NOT_FLAGS.items()
        for key, role in keys.items()
        if role.startswith("grid")
    }
    config = yaml.safe_load((ROOT / "config.yaml").read_text())
    stated = dict(_leaves_of(config))
    assert len(stated) < 30, "config.yaml holds the run's choices, not the schema's defaults"
    accidental = sorted(
        key
        for key, value in stated.items()
        if value == schema.spec(key).get("default") and key not in grid | CHOICES
    )
    assert not accidental, f"config.yaml repeats the schema's defaults of {accidental}"
    assert CHOICES <= set(stated), "the contact model, the start and the tier are the run's stated choices"


def _leaves_of(node, prefix=""):
    """(dotted key, value) of every key a config file sets, down to the schema's leaves (a list, or a
    mapping the schema gives no keys of its own, is one value)."""
    for key, value in node.items():
        entry = schema.spec(f"{prefix}{key}")
        if isinstance(value, dict) and "properties" in entry:
            yield from _leaves_of(value, f"{prefix}{key}.")
        else:
            yield f"{prefix}{key}", value


@pytest.mark.workflow
def test_every_job_of_the_default_run_and_the_smoke_sweep_keeps_its_params(tmp_path_factory):
    """A change of config.yaml or the schema that moves any job's params would rerun that job in an
    up-to-date results directory: the params Snakemake plans are pinned (their digest per rule).
    A change meant to rerun jobs updates the pin: `python tests/support/rule_params.py --update`."""
    pinned = json.loads(PIN.read_text())
    planned = pinned_digests(lambda name: copy_workflow(tmp_path_factory.mktemp(name)))
    for name in pinned:
        moved = sorted(
            r
            for r in pinned[name].keys() | planned[name].keys()
            if pinned[name].get(r) != planned[name].get(r)
        )
        assert not moved, f"{name}: the params of rules {moved} changed (their jobs would rerun)"


# --------------------------------------------------------------------------- the schema as package data


def test_the_schema_ships_with_the_package(tmp_path):
    """A build of the package (setuptools' build_py, as a wheel holds it) carries the schema, the
    checkout's link resolved to the file, and reads its defaults from there, not from a checkout."""
    # a copy of the checkout's package, its link to the schema kept (the build writes its egg-info)
    source, build = tmp_path / "source", tmp_path / "build"
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info")
    shutil.copytree(ROOT / "src", source / "src", symlinks=True, ignore=ignore)
    shutil.copytree(ROOT / "workflow" / "schemas", source / "workflow" / "schemas")
    shutil.copy(ROOT / "pyproject.toml", source)
    setup = [sys.executable, "-c", "import setuptools; setuptools.setup()", "-q", "build_py"]
    subprocess.run([*setup, "--build-lib", str(build)], cwd=source, check=True, capture_output=True)
    shipped = build / "forcespace" / "config.schema.yaml"
    assert shipped.is_file() and not shipped.is_symlink()
    code = "import forcespace.schema as s; print(s.SCHEMA); print(s.default('rheology.min_blocks'))"
    out = subprocess.run(
        [sys.executable, "-c", code],
        cwd=tmp_path,
        env={"PYTHONPATH": str(build)},
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    where, value = out.stdout.split()
    assert Path(where).is_relative_to(build) and int(value) == schema.default("rheology.min_blocks")
    assert (ROOT / "workflow" / "schemas" / "config.schema.yaml").resolve() == Path(str(SCHEMA)).resolve()


# --------------------------------------------------------------------------- files that are not YAML


BROKEN = "simulate:\n  phi: [0.76, 0.8\n  sigma: [2]\n"


def test_a_config_that_is_not_yaml_is_named_with_its_line(tmp_path):
    bad = tmp_path / "broken.yaml"
    bad.write_text(BROKEN)
    with pytest.raises(UserError, match=r"broken\.yaml, line 3, column \d+: not valid YAML"):
        schema.config(ROOT / "config.yaml", bad)
    (tmp_path / "list.yaml").write_text("- 1\n- 2\n")
    with pytest.raises(UserError, match=r"list\.yaml: a config file is a mapping"):
        schema.load_yaml(tmp_path / "list.yaml")
    assert schema.load_yaml(ROOT / "config.yaml")["simulate"]["n_particles"] == 500


@pytest.mark.workflow
def test_the_workflow_names_a_config_yaml_that_is_not_yaml(tmp_path):
    wd = copy_workflow(tmp_path)
    (wd / "config.yaml").write_text(BROKEN)
    result = snakemake(wd, "-n")
    assert result.returncode != 0
    assert "config.yaml, line 3" in result.stdout + result.stderr


# --------------------------------------------------------------------------- the smoke sweep's directory


@pytest.mark.workflow
def test_the_smoke_sweep_runs_in_its_own_directory(tmp_path):
    """`snakemake --configfile sweeps/smoke.yaml` in a checkout works in the sweep's workdir, so the
    default run's results/ is never touched; the default config works in the checkout itself."""
    wd = copy_workflow(tmp_path)
    (wd / "sweeps" / "smoke.yaml").write_text((ROOT / "sweeps" / "smoke.yaml").read_text())  # as checked in
    workdir = schema.config(ROOT / "config.yaml", ROOT / "sweeps" / "smoke.yaml")["workdir"]
    assert Path(workdir) not in (Path("."), Path("results"))
    result = snakemake(wd, "-n", "--quiet", "rules", "--configfile", "sweeps/smoke.yaml")
    assert result.returncode == 0, (result.stdout + result.stderr)[-3000:]
    assert (wd / workdir / ".snakemake").is_dir() and not (wd / ".snakemake").exists()
    assert not (wd / "results").exists()
    assert schema.config(ROOT / "config.yaml")["workdir"] == "."


# --------------------------------------------------------------------------- check-config


def _check_config(cwd, *files):
    return subprocess.run(
        [sys.executable, "-m", "forcespace", "check-config", *files],
        cwd=cwd, capture_output=True, text=True, timeout=120,
    )  # fmt: skip


def test_check_config_names_what_snakemake_leaves_unnamed(tmp_path):
    """A --configfile that is not YAML, or missing, stops Snakemake before the Snakefile without the
    file's name; check-config names the file and line, then a refused value by its key and file."""
    shutil.copy(ROOT / "config.yaml", tmp_path / "config.yaml")
    (tmp_path / "bad.yaml").write_text("simulate:\n  phi: [0.8\n")
    (tmp_path / "range.yaml").write_text("simulate:\n  near_jamming:\n    tau_fraction: 3\n")
    (tmp_path / "ok.yaml").write_text("simulate:\n  sigma: [1, 2]\n")
    bad = _check_config(tmp_path, "ok.yaml", "bad.yaml")
    assert bad.returncode != 0 and "bad.yaml, line 3" in bad.stderr
    missing = _check_config(tmp_path, "nowhere.yaml")
    assert missing.returncode != 0 and "nowhere.yaml: no such config file" in missing.stderr
    out = _check_config(tmp_path, "ok.yaml", "range.yaml")
    assert out.returncode != 0
    assert (
        "range.yaml: config simulate.near_jamming.tau_fraction: 3 is greater than the maximum of 2"
        in out.stderr
    )
    assert _check_config(tmp_path, "ok.yaml").returncode == 0
    for sweep in sorted((ROOT / "sweeps").glob("*.yaml")):  # the shipped sweeps pass
        assert _check_config(ROOT, str(sweep)).returncode == 0, sweep
