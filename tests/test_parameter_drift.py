"""One source per parameter: every stage option whose parameter is in the config schema has the
schema's default, so a stage run by hand and run by the workflow give the same result (issue 13)."""

import argparse
import math
from pathlib import Path

import pytest
import yaml

from forcespace.cli import command_parser

SCHEMA = Path(__file__).resolve().parents[1] / "workflow" / "schemas" / "config.schema.yaml"

#: config sections searched, in order, for an option's dest
SECTIONS = {
    "simulate": ["simulate"],
    "flowcurve": ["rheology"],
    "meanfield": ["rheology"],
    "shear-rate-pdf": ["rheology"],
    "tile": ["tiling"],
    "clusters": ["clusters"],
    "coarse-grain": ["coarse"],
    "potential": ["potential", "potential.fit"],
    "lammps-input": ["md"],
    "md-state": ["md.classifier"],
    "claims": ["claims"],
}
#: options named differently from their config key
ALIASES = {
    ("simulate", "n"): "simulate.n_particles",
    ("simulate", "blowup_overlap"): "simulate.max_overlap",
    ("meanfield", "error_scaling"): "rheology.fit_error_scaling",
    ("meanfield", "on_failure"): "rheology.fit_on_failure",
    ("shear-rate-pdf", "weighting"): "rheology.pdf_weighting",
    ("shear-rate-pdf", "bins"): "rheology.pdf_bins",
    ("shear-rate-pdf", "range"): "rheology.pdf_range",
    ("shear-rate-pdf", "bootstrap"): "rheology.bootstrap_samples",
    ("shear-rate-pdf", "seed"): "rheology.bootstrap_seed",
    ("shear-rate-pdf", "min_samples"): "rheology.pdf_min_samples",
    ("potential", "bootstrap"): "potential.bootstrap_samples",
    ("potential", "fit_h_max"): "potential.fit.h_max",
    ("potential", "on_fit_failure"): "potential.fit.on_failure",
    ("potential", "q_fit_max"): "potential.lowq_q_max",
    ("potential", "q_fit_stability"): "potential.lowq_stability_q_max",
}
#: grid keys: a list of values in the config, one value per run on the command line
GRIDS = {
    ("simulate", "phi"),
    ("simulate", "sigma"),
    ("lammps-input", "n_particles"),
    ("lammps-input", "temperatures"),
}
FIVE = ("eps", "s", "A", "h0", "w")


def _defaults(node, prefix=""):
    out = {}
    for key, value in node.get("properties", {}).items():
        if "properties" in value:
            out.update(_defaults(value, f"{prefix}{key}."))
        if "default" in value:
            out[f"{prefix}{key}"] = value["default"]
    return out


def _as_cli(stage, dest, value):
    """A schema default in the form the stage's option takes."""
    if isinstance(value, dict) and set(value) == {"min", "max", "count"}:
        return [value["min"], value["max"], value["count"]]
    if isinstance(value, dict) and set(value) == set(FIVE):
        return ",".join("auto" if value[k] is None else f"{float(value[k]):g}" for k in FIVE)
    if (stage, dest) == ("coarse-grain", "l_bin"):
        return value[0]  # the first l_bin is the primary one
    if dest == "q_fit_stability":
        return ",".join(f"{float(q):g}" for q in value)
    return value


def _same(a, b):
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, str) and isinstance(b, str) and "," in a:
        return [_norm(x) for x in a.split(",")] == [_norm(x) for x in b.split(",")]
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return math.isclose(a, b, rel_tol=1e-12)
    return a == b


def _norm(x):
    try:
        return float(x)
    except ValueError:
        return x


def _options():
    defaults = _defaults(yaml.safe_load(SCHEMA.read_text()))
    for stage, sections in SECTIONS.items():
        parser, _ = command_parser(stage)
        for action in parser._actions:
            if action.dest == "help" or action.default in (None, argparse.SUPPRESS):
                continue
            if (stage, action.dest) in GRIDS:
                continue
            keys = [ALIASES[(stage, action.dest)]] if (stage, action.dest) in ALIASES else []
            keys += [f"{s}.{action.dest}" for s in sections]
            key = next((k for k in keys if k in defaults), None)
            if key is not None:
                yield stage, action, key, defaults[key]


OPTIONS = list(_options())


def test_the_drift_check_sees_the_options():
    # the check is only as good as its coverage: most stage options map to a schema key
    assert len(OPTIONS) >= 60
    assert {s for s, *_ in OPTIONS} >= set(SECTIONS) - {"claims"}


@pytest.mark.parametrize("stage, action, key, default", OPTIONS, ids=[f"{s}:{k}" for s, _, k, _ in OPTIONS])
def test_option_default_equals_schema_default(stage, action, key, default):
    expected = _as_cli(stage, action.dest, default)
    assert _same(action.default, expected), (
        f"python -m forcespace {stage} {action.option_strings[0]} defaults to {action.default!r}, "
        f"but the config schema's {key} to {expected!r}"
    )
