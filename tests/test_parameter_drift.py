"""One source per parameter: every stage option whose parameter is in the config schema has the
schema's default, so a stage run by hand and run by the workflow give the same result, and every
rule script forwards each config value to its stage's option (issue 13)."""

import argparse
import math
from pathlib import Path

import pytest
import yaml

from forcespace.cli import command_parser

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"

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


# --------------------------------------------------------------------------- rule scripts

SCRIPTS = ROOT / "workflow" / "scripts"
#: rule script -> (stage, the rule's params from a config), as the rule files pass them
RULE_PARAMS = {
    "simulate": ("simulate", lambda c: {"sim": c["simulate"], "checkpoint": "ckpt.nc"}),
    "flowcurve": ("flowcurve", lambda c: {"rheology": c["rheology"]}),
    "meanfield": ("meanfield", lambda c: {"rheology": c["rheology"]}),
    "shear_rate_pdf": ("shear-rate-pdf", lambda c: {"rheology": c["rheology"]}),
    "tile": ("tile", lambda c: {"tiling": c["tiling"]}),
    "clusters": ("clusters", lambda c: {"clusters": c["clusters"]}),
    "coarse_grain": (
        "coarse-grain",
        lambda c: {"l_bin": c["coarse"]["l_bin"][0], "seed": c["coarse"]["seed"]},
    ),
    "potential": ("potential", lambda c: {"potential": c["potential"]}),
    "lammps_input": ("lammps-input", lambda c: {"md": c["md"]}),
    "md_state": ("md-state", lambda c: {"classifier": c["md"]["classifier"]}),
    "claims": ("claims", lambda c: {"claims": c["claims"]}),
}


def _perturbed(node):
    """The schema's defaults, each scalar moved off its default (another enum value, a flipped
    bool, a changed number), so an option a rule script does not forward keeps its argparse default
    and fails the comparison below."""
    out = {}
    for key, spec in node.get("properties", {}).items():
        if "properties" in spec:
            out[key] = _perturbed(spec)
            continue
        value = spec.get("default")
        if isinstance(value, bool):
            value = not value
        elif isinstance(value, str) and len(spec.get("enum", [])) > 1:
            value = next(v for v in spec["enum"] if v != value)
        elif isinstance(value, int):
            value += 2
        elif isinstance(value, float):
            value = 1.5 * value + 0.25
        elif isinstance(value, dict):
            value = {k: (1.5 * v + 0.25 if isinstance(v, (int, float)) else v) for k, v in value.items()}
        out[key] = value
    return out


class _Files(list):
    """snakemake.input / output / log: any name or index is a placeholder path."""

    def __getattr__(self, name):
        if name == "lower":  # the lower-stress runs of a step-up start: none at the lowest stress
            return []
        return (
            [f"{name}_a.nc", f"{name}_b.nc"]
            if name in ("sims", "clusters", "potentials", "md_states", "runs", "slow")
            else f"{name}.nc"
        )


def _script_argv(script, params, monkeypatch):
    """The argv a rule script hands to `python -m forcespace` (run_stage), without running it."""
    import types

    seen = []
    monkeypatch.setattr("forcespace.cli.main", lambda argv: seen.append(argv) or 0)
    monkeypatch.syspath_prepend(str(SCRIPTS))
    files = _Files(["input_0.nc"])
    snakemake = types.SimpleNamespace(
        input=files, output=files, log=[], params=types.SimpleNamespace(**params),
        wildcards=types.SimpleNamespace(phi="0.78", sigma="2", T="0.5", rho="0.1"),
    )  # fmt: skip
    code = compile((SCRIPTS / f"{script}.py").read_text(), str(SCRIPTS / f"{script}.py"), "exec")
    exec(code, {"snakemake": snakemake, "__name__": "__main__"})  # noqa: S102
    assert len(seen) == 1, f"{script}.py ran {len(seen)} stages"
    return seen[0]


def _lookup(config, key):
    for part in key.split("."):
        config = config[part]
    return config


@pytest.mark.parametrize("script", sorted(RULE_PARAMS))
def test_rule_script_forwards_every_config_value(script, monkeypatch):
    """Each rule script passes every config value its stage has an option for, under the right flag:
    with every value moved off its default, the parsed command line carries the config's values."""
    config = _perturbed(yaml.safe_load(SCHEMA.read_text()))
    stage, params = RULE_PARAMS[script]
    argv = _script_argv(script, params(config), monkeypatch)
    assert argv[0] == stage
    parser, _ = command_parser(stage)
    args = parser.parse_args(argv[1:])
    checked = 0
    for s, action, key, _ in OPTIONS:
        if s != stage:
            continue
        expected = _as_cli(stage, action.dest, _lookup(config, key))
        if expected is None:
            continue
        assert _same(getattr(args, action.dest), expected), (
            f"workflow/scripts/{script}.py passes {action.option_strings[0]} = "
            f"{getattr(args, action.dest)!r}, but config {key} is {expected!r}"
        )
        checked += 1
    assert checked, f"no option of {stage} checked"
