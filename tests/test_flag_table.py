"""The one table from config key to flag (workflow/scripts/_common.py STAGES) is complete and the rule
scripts follow it: every config key has a place (a stage's flag, or a grid, resource or figure key),
no option named after a config key is left out of the table, every rule script forwards each
config value to its stage's option (a dropped or hard-coded flag fails), and a stage's run control
reaches the command without being a rerun trigger."""

import types
from pathlib import Path

import _common  # the rule scripts' helper (on pytest's pythonpath): the table and its readers
import pytest

from forcespace import schema
from forcespace.cli import command_parser
from forcespace.potential.model import MODEL
from tests.support.options import action, flag_of, same

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = ROOT / "workflow" / "scripts"

ENTRIES = [
    (rule, stage.command, f"{stage.section}.{key}", spec)
    for rule, stage in _common.STAGES.items()
    for key, spec in stage.flags.items()
]


def test_the_table_covers_the_stages():
    # the checks below are only as good as its coverage: most stage options map to a schema key
    assert len(ENTRIES) >= 100
    assert set(_common.STAGES) >= {
        "simulate", "flowcurve", "meanfield", "shear_rate_pdf", "tile", "clusters", "coarse_grain",
        "potential", "lammps_input", "md_state", "claims",
    }  # fmt: skip
    for rule in _common.STAGES:
        assert (SCRIPTS / f"{rule}.py").exists(), f"table entry {rule}: no workflow/scripts/{rule}.py"


def test_every_config_key_has_a_place():
    """Every schema key is a stage's flag or a grid / resource / figure key, and the reverse."""
    _common.check_config(schema.config())


def test_a_key_without_a_place_is_named():
    config = schema.config()
    config["simulate"]["stiffness_target"] = 0.01
    with pytest.raises(ValueError, match=r"simulate\.stiffness_target"):
        _common.check_config(config)
    stages = dict(_common.STAGES)
    flags = dict(stages["simulate"].flags)
    del flags["kn_per_sigma"]  # a flag dropped from the table
    stages["simulate"] = _common.Stage("simulate", "simulate", flags)
    with pytest.raises(ValueError, match=r"simulate\.kn_per_sigma"):
        _common.check_config(schema.config(), stages=stages)
    with pytest.raises(ValueError, match="kn_per_sigm"):
        params = _common.stage_params(schema.config(), "simulate")
        _common.stage_args("simulate", {**params, "kn_per_sigm": 1})


def left_out(rule):
    """The options of the rule's stage named after a key of its section that the table does not give
    them (unless the key is a grid, resource or figure key)."""
    stage = _common.STAGES[rule]
    section = schema.config()[stage.section]
    leaves = {k.rsplit(".", 1)[-1] for k in stage.flags}
    taken = {flag_of(s) for s in stage.flags.values()}
    parser, _ = command_parser(stage.command)
    return [
        f"{stage.command} {act.option_strings[0]} is named after config {stage.section}."
        f"{act.dest}, which the table does not give it"
        for act in parser._actions
        if act.dest != "help"
        and act.dest in section
        and act.dest not in _common.NOT_FLAGS.get(stage.section, {})
        and not set(act.option_strings) & taken
        and act.dest not in leaves
    ]


@pytest.mark.parametrize("rule", sorted(_common.STAGES))
def test_no_option_named_after_a_config_key_is_left_out(rule):
    """A new option cannot silently keep its default in the workflow."""
    assert not left_out(rule)


# --------------------------------------------------------------------------- rule scripts


def _as_cli(spec, value):
    """A config value in the form the stage's parsed option takes."""
    kind = None if isinstance(spec, str) else spec[1]
    if isinstance(kind, bool):  # a --no-name switch of a BooleanOptionalAction: its dest holds the value
        return value
    if kind == "range":
        return [value["min"], value["max"], value["count"]]
    if kind == "five":
        return ",".join("auto" if value[k] is None else f"{float(value[k]):g}" for k in MODEL.names)
    if kind == "commas":
        return ",".join(f"{float(q):g}" for q in value)
    return value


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
            if name in ("sims", "clusters", "potentials", "md_states", "runs", "slow", "segments", "coarse")
            else f"{name}.nc"
        )


def _script_argv(text, params, config, monkeypatch):
    """The argv a rule script's text hands to `python -m forcespace` (run_stage), without running it."""
    seen = []
    monkeypatch.setattr("forcespace.cli.main", lambda argv: seen.append(argv) or 0)
    files = _Files(["input_0.nc"])
    snakemake = types.SimpleNamespace(
        input=files, output=files, log=[], params=types.SimpleNamespace(**params), config=config,
        wildcards=types.SimpleNamespace(phi="0.78", sigma="2", T="0.5", rho="0.1", segment="0", seed="1"),
    )  # fmt: skip
    exec(compile(text, "rule script", "exec"), {"snakemake": snakemake, "__name__": "__main__"})  # noqa: S102
    assert len(seen) == 1, f"the script ran {len(seen)} stages"
    return seen[0]


def forwarding_failures(rule, text, monkeypatch):
    """What a rule script (its text) gets wrong: with every config value moved off its default, each
    flag of the table must reach the stage with the config's value."""
    config = _perturbed(schema._schema())
    stage = _common.STAGES[rule]
    params = {
        "stage": _common.stage_params(config, rule),
        "checkpoint": "ckpt.nc",
        "l_bin": 1.1,
        "start": config["simulate"]["start"],
        # the potential stage's per-segment and per-run jobs: every l_bin, the coarse seed, the bins
        "l_bins": ["1.1", "0.9"],
        "coarse": _common.stage_params(config, "coarse_grain"),
        "g_counts": {k: config["potential"][k] for k in ("dh", "h_max", "null_seed", "null_realizations")},
        # md_bisect's own params: the run's N, the classifier whole, the slow-anneal factor
        "n": 1000,
        "classifier": config["md"]["classifier"],
        "anneal_check_factor": None,
    }
    argv = _script_argv(text, params, config, monkeypatch)
    if argv[0] != stage.command:
        return [f"runs {argv[0]}, not {stage.command}"]
    parser, _ = command_parser(stage.command)
    args = parser.parse_args(argv[1:])
    failures = []
    for key, spec in stage.flags.items():
        expected = _as_cli(spec, _common._get(config[stage.section], key))
        if expected is None:
            continue
        got = getattr(args, action(parser, flag_of(spec)).dest)
        if not same(got, expected):
            failures.append(f"{flag_of(spec)} = {got!r}, but config {stage.section}.{key} is {expected!r}")
    return failures


@pytest.mark.parametrize("rule", sorted(_common.STAGES))
def test_rule_script_forwards_every_config_value(rule, monkeypatch):
    text = (SCRIPTS / f"{rule}.py").read_text()
    failures = forwarding_failures(rule, text, monkeypatch)
    assert not failures, f"workflow/scripts/{rule}.py: " + "; ".join(failures)


def test_the_forwarding_check_catches_a_hard_coded_or_dropped_flag(monkeypatch):
    text = (SCRIPTS / "simulate.py").read_text()
    out = '"--out", snakemake.output[0],'
    hard = text.replace(out, out + ' "--kn-per-sigma", 200.0,')
    assert hard != text
    assert any("--kn-per-sigma" in f for f in forwarding_failures("simulate", hard, monkeypatch))
    # a flag dropped from the table: the config key has no place, the option is left out
    stages = dict(_common.STAGES)
    stages["simulate"] = _common.Stage(
        "simulate", "simulate", {k: v for k, v in stages["simulate"].flags.items() if k != "mu"}
    )
    monkeypatch.setattr(_common, "STAGES", stages)
    assert any("--mu" in f for f in left_out("simulate"))
    with pytest.raises(ValueError, match=r"simulate\.mu"):
        _common.check_config(schema.config())


def test_a_key_left_out_of_the_params_is_unset_only_where_the_config_leaves_it_unset():
    """segment_params leaves an unset tau_fraction out (no rerun trigger of the segments made before
    the key existed): the same flags as with it in. Left out while the config sets it, the job
    would run without the user's value: an error naming the key."""
    config = schema.config({})
    assert config["simulate"]["tau_fraction"] is None
    params = _common.stage_params(config, "simulate")
    short = {k: v for k, v in params.items() if k != "tau_fraction"}
    assert _common.stage_args("simulate", short, config) == _common.stage_args("simulate", params, config)
    with pytest.raises(ValueError, match="lack tau_fraction"):
        _common.stage_args("simulate", short, schema.config({"simulate": {"tau_fraction": 0.25}}))
    with pytest.raises(ValueError, match="lack tau_fraction"):  # no config to tell it is unset
        _common.stage_args("simulate", short)


def test_run_control_is_a_flag_but_no_rerun_trigger(monkeypatch):
    """simulate's checkpoint spacing and wall-time budget reach the command from the config but are
    not in the job's params (changing them reruns nothing); in the params they are refused."""
    stage = _common.STAGES["simulate"]
    assert stage.run_control == {"checkpoint_minutes", "max_wall_minutes"}
    config = _perturbed(schema._schema())
    params = _common.stage_params(config, "simulate")
    assert set(params) == set(stage.flags) - stage.run_control
    argv = [str(a) for a in _common.stage_args("simulate", params, config)]
    for key in stage.run_control:
        flag = stage.flags[key]
        assert argv[argv.index(flag) + 1] == str(config["simulate"][key])
    with pytest.raises(ValueError, match="checkpoint_minutes changes no output"):
        _common.stage_args("simulate", {**params, "checkpoint_minutes": 3}, config)
    with pytest.raises(ValueError, match="run control is read from the config"):
        _common.stage_args("simulate", params)
    with pytest.raises(ValueError, match="lack kn_per_sigma"):
        _common.stage_args("simulate", {k: v for k, v in params.items() if k != "kn_per_sigma"}, config)
    # a run-control flag dropped from the table is caught like any other
    stages = dict(_common.STAGES)
    flags = {k: v for k, v in stage.flags.items() if k != "checkpoint_minutes"}
    with pytest.raises(ValueError, match="not among its flags"):
        _common.Stage("simulate", "simulate", flags, stage.run_control)
    control = stage.run_control - {"checkpoint_minutes"}
    stages["simulate"] = _common.Stage("simulate", "simulate", flags, control)
    monkeypatch.setattr(_common, "STAGES", stages)
    assert any("--checkpoint-minutes" in f for f in left_out("simulate"))
