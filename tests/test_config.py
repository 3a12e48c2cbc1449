"""Configuration: the schema documents and bounds every key; configs and sweeps validate; the
reference (docs/config.md) is generated from the schema; unknown keys are rejected by name."""

from pathlib import Path

import jsonschema
import pytest
import yaml

from forcespace.configdoc import SCHEMA, readme_section, render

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
    config = yaml.safe_load((ROOT / "config.yaml").read_text())
    if sweep:
        for section, values in (yaml.safe_load((ROOT / sweep).read_text()) or {}).items():
            config.setdefault(section, {}).update(values)
    return config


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
