"""One source per parameter, the schema, read through the one table from config key to flag
(workflow/scripts/_common.py STAGES): what can still drift. Every option of the table holds no
default of its own (its `default=` is the schema's, never a literal) and takes the schema's value,
no option named after a config key is missing from the table, every config key has a place, and
every rule script forwards each config value to its stage's option (a dropped or hard-coded flag
fails)."""

import ast
import importlib
import inspect
import math
import sys
import textwrap
import types
from pathlib import Path

import _common  # the rule scripts' helper (on pytest's pythonpath): the table and its readers
import pytest

from forcespace import schema
from forcespace.cli import STAGES as COMMANDS
from forcespace.cli import command_parser
from forcespace.potential.model import MODEL

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = ROOT / "workflow" / "scripts"


def _schema_config():
    """The config as the workflow sees it with no config file: the schema's defaults."""
    return schema.config()


def _action(parser, flag):
    for action in parser._actions:
        if flag in action.option_strings:
            return action
    return None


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


def _flag(spec):
    return spec if isinstance(spec, str) else spec[0]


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


ENTRIES = [
    (rule, stage.command, f"{stage.section}.{key}", spec)
    for rule, stage in _common.STAGES.items()
    for key, spec in stage.flags.items()
]


def test_the_table_covers_the_stages():
    # the check is only as good as its coverage: most stage options map to a schema key
    assert len(ENTRIES) >= 100
    assert set(_common.STAGES) >= {
        "simulate", "flowcurve", "meanfield", "shear_rate_pdf", "tile", "clusters", "coarse_grain",
        "potential", "lammps_input", "md_state", "claims",
    }  # fmt: skip
    for rule in _common.STAGES:
        assert (SCRIPTS / f"{rule}.py").exists(), f"table entry {rule}: no workflow/scripts/{rule}.py"


def test_every_config_key_has_a_place():
    """Every schema key is a stage's flag or a grid / resource / figure key, and the reverse."""
    _common.check_config(_schema_config())


def test_a_key_without_a_place_is_named():
    config = _schema_config()
    config["simulate"]["stiffness_target"] = 0.01
    with pytest.raises(ValueError, match=r"simulate\.stiffness_target"):
        _common.check_config(config)
    stages = dict(_common.STAGES)
    flags = dict(stages["simulate"].flags)
    del flags["kn_per_sigma"]  # a flag dropped from the table
    stages["simulate"] = _common.Stage("simulate", "simulate", flags)
    with pytest.raises(ValueError, match=r"simulate\.kn_per_sigma"):
        _common.check_config(_schema_config(), stages=stages)
    with pytest.raises(ValueError, match="kn_per_sigm"):
        params = _common.stage_params(_schema_config(), "simulate")
        _common.stage_args("simulate", {**params, "kn_per_sigm": 1})


# --------------------------------------------------------------------------- no literal defaults


def _literal(node, constants) -> bool:
    """A value written out in the source: a constant, a list or tuple of them, or a module name bound
    to one (`constants`)."""
    if isinstance(node, ast.UnaryOp):
        node = node.operand
    if isinstance(node, ast.Constant):
        return node.value is not None  # None: no default (the option is unset unless given)
    if isinstance(node, (ast.List, ast.Tuple)):
        return all(_literal(e, constants) for e in node.elts)
    return isinstance(node, ast.Name) and node.id in constants


def literal_defaults(source: str, module_source: str, flags) -> list[str]:
    """The options among `flags` whose `default=` in `source` (an add-arguments function) is a
    literal rather than the schema's."""
    constants = {
        target.id
        for node in ast.parse(module_source).body
        if isinstance(node, ast.Assign) and _literal(node.value, set())
        for target in node.targets
        if isinstance(target, ast.Name)
    }
    found, seen = [], set()
    for call in ast.walk(ast.parse(textwrap.dedent(source))):
        if not isinstance(call, ast.Call):
            continue
        names = {a.value for a in call.args if isinstance(a, ast.Constant) and isinstance(a.value, str)}
        default = next((k.value for k in call.keywords if k.arg == "default"), None)
        for flag in sorted(names & set(flags)):
            seen.add(flag)
            if default is not None and _literal(default, constants):
                found.append(f"{flag} = {ast.unparse(default)}")
    return found if seen or not flags else [f"none of {sorted(flags)} is an add_argument call here"]


def _with_helpers(function, module) -> str:
    """The source of an add-arguments function and of the module's functions it calls (options
    shared by two commands live in one such helper)."""
    sources, todo, seen = [], [function], set()
    while todo:
        f = todo.pop()
        if f.__name__ in seen:
            continue
        seen.add(f.__name__)
        source = textwrap.dedent(inspect.getsource(f))
        sources.append(source)
        for call in ast.walk(ast.parse(source)):
            if isinstance(call, ast.Call) and isinstance(call.func, ast.Name):
                helper = getattr(module, call.func.id, None)
                if inspect.isfunction(helper) and helper.__module__ == module.__name__:
                    todo.append(helper)
    return "\n\n".join(sources)


COMMAND_FLAGS = {}
for _rule, _stage in _common.STAGES.items():
    COMMAND_FLAGS.setdefault(_stage.command, set()).update(_flag(s) for s in _stage.flags.values())


@pytest.mark.parametrize("command", sorted(COMMAND_FLAGS))
def test_no_option_of_a_config_key_holds_a_literal_default(command):
    """A default written into a cli.py is a second copy of the schema's: each comes from
    forcespace.schema (default, default_text, default_grid), or from a dataclass that takes it
    from there (simulate's parameters)."""
    module = importlib.import_module(COMMANDS[command])
    add_arguments = module.COMMANDS[command][0]
    module_source = inspect.getsource(inspect.getmodule(add_arguments))
    # claims builds its options in a loop from claims.Settings, whose defaults are the schema's
    flags = set() if command == "claims" else COMMAND_FLAGS[command]
    found = literal_defaults(
        _with_helpers(add_arguments, inspect.getmodule(add_arguments)), module_source, flags
    )
    assert not found, f"python -m forcespace {command}: literal defaults {found}; use schema.default"


def test_the_literal_check_catches_a_written_out_default():
    from forcespace.rheology import cli

    source = inspect.getsource(cli.add_flowcurve_arguments)
    module_source = inspect.getsource(cli)
    flags = COMMAND_FLAGS["flowcurve"]
    assert literal_defaults(source, module_source, flags) == []
    planted = source.replace('default=default("rheology.min_blocks")', "default=3")
    assert planted != source
    assert literal_defaults(planted, module_source, flags) == ["--min-blocks = 3"]
    named = source.replace('default=default("rheology.min_blocks")', "default=MIN_BLOCKS")
    assert literal_defaults(named, "MIN_BLOCKS = 3\n" + module_source, flags) == ["--min-blocks = MIN_BLOCKS"]


def test_a_default_changed_in_the_schema_alone_changes_the_options(monkeypatch):
    """The options read the schema when their parser is built: one edit of the schema moves them."""
    spec = schema.spec

    def moved(key):
        entry = spec(key)
        if key in ("rheology.min_blocks", "clusters.s_real", "md.classifier.q_bin"):
            value = entry["default"]
            if isinstance(value, dict):
                value = {k: (v + 1 if isinstance(v, (int, float)) else v) for k, v in value.items()}
            else:
                value = value + 1
            return {**entry, "default": value}
        return entry

    monkeypatch.setattr(schema, "spec", moved)
    for command, flag, key in (
        ("flowcurve", "--min-blocks", "rheology.min_blocks"),
        ("clusters", "--s-real", "clusters.s_real"),
        ("md-state", "--q-bin", "md.classifier.q_bin"),
    ):
        parser, _ = command_parser(command)
        got = _action(parser, flag).default
        want = spec(key)["default"]
        want = [want["min"] + 1, want["max"] + 1, want["count"] + 1] if isinstance(want, dict) else want + 1
        assert _same(got, want), f"{command} {flag}: {got!r}, the moved schema says {want!r}"


def left_out(rule):
    """The options of the rule's stage named after a key of its section that the table does not give
    them (unless the key is a grid, resource or figure key)."""
    stage = _common.STAGES[rule]
    section = _schema_config()[stage.section]
    leaves = {k.rsplit(".", 1)[-1] for k in stage.flags}
    taken = {_flag(s) for s in stage.flags.values()}
    parser, _ = command_parser(stage.command)
    return [
        f"{stage.command} {action.option_strings[0]} is named after config {stage.section}."
        f"{action.dest}, which the table does not give it"
        for action in parser._actions
        if action.dest != "help"
        and action.dest in section
        and action.dest not in _common.NOT_FLAGS.get(stage.section, {})
        and not set(action.option_strings) & taken
        and action.dest not in leaves
    ]


@pytest.mark.parametrize("rule", sorted(_common.STAGES))
def test_no_option_named_after_a_config_key_is_left_out(rule):
    """A new option cannot silently keep its default in the workflow."""
    assert not left_out(rule)


# --------------------------------------------------------------------------- rule scripts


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
        got = getattr(args, _action(parser, _flag(spec)).dest)
        if not _same(got, expected):
            failures.append(f"{_flag(spec)} = {got!r}, but config {stage.section}.{key} is {expected!r}")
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
        _common.check_config(_schema_config())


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


# --------------------------------------------------------------------------- simulate parameters


def test_simulate_parameters_take_the_schema_default_and_range():
    """params.py has no second default or range of a config key: each comes from the schema."""
    from forcespace.errors import UserError
    from forcespace.simulate import params

    run = params.RunParameters()
    for name, key in params.CONFIG_KEYS.items():
        obj = next(o for o in (run, run.model, run.integrator) if hasattr(o, name))
        assert _same(getattr(obj, name), schema.default(key)), f"params.{name} != schema {key}"
    run.validate()
    for obj, name, bad in (
        (run.model, "kn_per_sigma", 0.0),
        (run.model, "contact_stiffness", "soft"),
        (run.integrator, "disp_max", 0.2),
        (run, "strain", 0.0),
    ):
        saved = getattr(obj, name)
        setattr(obj, name, bad)
        with pytest.raises(
            UserError, match=rf"{name} must be .*config {params.CONFIG_KEYS[name]}|{name} must"
        ):
            run.validate()
        setattr(obj, name, saved)
    source = (ROOT / "src" / "forcespace" / "simulate" / "params.py").read_text()
    assert "200.0" not in source and '"kn_per_sigma",\n' not in source


def test_one_edit_of_the_schema_file_moves_the_simulator_and_the_stages(tmp_path):
    """The schema file is the only place to change a default: edited alone (in a copy of the
    package), it moves the simulator's parameters and its command line, a stage's option and the
    claims' settings."""
    import shutil
    import subprocess

    package = tmp_path / "forcespace"
    shutil.copytree(ROOT / "src" / "forcespace", package, ignore=shutil.ignore_patterns("__pycache__"))
    text = (package / "config.schema.yaml").read_text()
    edits = {
        "simulate.disp_max": (0.02, 0.015),
        "rheology.min_blocks": (3, 4),
        "claims.hump_min_depth": (0.5, 0.4),
    }
    for key, (old, new) in edits.items():
        assert schema.default(key) == old
        section, name = key.split(".")
        head = text.index(f"\n  {section}:\n")
        at = text.index(f"\n      {name}:\n", head)
        line = text.index(f"default: {old}\n", at)
        text = text[:line] + f"default: {new}\n" + text[line + len(f"default: {old}\n") :]
    (package / "config.schema.yaml").write_text(text)
    code = (
        "from forcespace.simulate.params import RunParameters\n"
        "from forcespace.cli import command_parser\n"
        "from forcespace.claims.settings import Settings\n"
        "p = command_parser('simulate')[0].parse_args(['--out', 'x.nc'])\n"
        "print(RunParameters().integrator.disp_max, p.disp_max,\n"
        "      command_parser('flowcurve')[0].parse_args(['a.nc', '--out', 'b.nc']).min_blocks,\n"
        "      Settings().hump_min_depth)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        cwd=tmp_path,
        env={"PYTHONPATH": str(tmp_path)},
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.split() == ["0.015", "0.015", "4", "0.4"]
