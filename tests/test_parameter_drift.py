"""Nothing but the schema (workflow/schemas/config.schema.yaml, read by forcespace.schema) holds a
default, a range or a guard of a config key. A second copy is looked for wherever one could hide: a
stage option's `default=` (a literal rather than `schema.default`); a settings dataclass's field
(simulate's parameters, the claims' Settings, PotentialSettings, the LAMMPS input's MDParameters); a
module constant, dataclass field or keyword default that holds the schema's default under the
key's name; a command line's own bound on an option of a config key; a rule's
or rule script's fallback for a config value. One edit of the schema file moves every stage.

The flag table's completeness and the rule scripts' forwarding: tests/test_flag_table.py."""

import ast
import importlib
import inspect
import re
import sys
import textwrap
from dataclasses import fields
from pathlib import Path

import _common  # the rule scripts' helper (on pytest's pythonpath): the table of every stage option
import pytest

from forcespace import schema
from forcespace.cli import STAGES as COMMANDS
from forcespace.cli import command_parser
from tests.support.options import action, flag_of, same

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "forcespace"


def _leaves(entry, prefix=""):
    """(dotted key below `entry`, its schema entry) of every parameter of a schema object."""
    for name, sub in entry.get("properties", {}).items():
        if "properties" in sub:
            yield from _leaves(sub, f"{prefix}{name}.")
        else:
            yield f"{prefix}{name}", sub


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
    COMMAND_FLAGS.setdefault(_stage.command, set()).update(flag_of(s) for s in _stage.flags.values())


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
        got = action(parser, flag).default
        want = spec(key)["default"]
        want = [want["min"] + 1, want["max"] + 1, want["count"] + 1] if isinstance(want, dict) else want + 1
        assert same(got, want), f"{command} {flag}: {got!r}, the moved schema says {want!r}"


# --------------------------------------------------------------------------- settings objects


def _setting_keys():
    """(settings class, {field: config key}) of every settings dataclass of config keys."""
    from forcespace.claims.settings import Settings
    from forcespace.md.inputs import MDParameters
    from forcespace.potential.pipeline import PotentialSettings

    md = set(_common.STAGES["lammps_input"].flags)  # the input's keys (N and T* are the grid's)
    return [
        (PotentialSettings, {f.name: f.metadata["key"] for f in fields(PotentialSettings)}),
        (Settings, {f.name: f"claims.{f.name}" for f in fields(Settings)}),
        (MDParameters, {f.name: f"md.{f.name}" for f in fields(MDParameters) if f.name in md}),
    ]


@pytest.mark.parametrize("cls, keys", _setting_keys(), ids=lambda x: getattr(x, "__name__", "fields"))
def test_a_settings_object_takes_the_schema_default(cls, keys):
    """Built with no argument, each field of a config key holds the schema's default (a list key's
    as a tuple, a per-parameter mapping in `MODEL.names` order)."""
    from forcespace.potential.model import MODEL

    assert len(keys) >= 10, f"{cls.__name__}: the fields of config keys are not found"
    built = cls()
    for name, key in keys.items():
        want = schema.default(key)
        if isinstance(want, dict) and set(want) == set(MODEL.names):
            want = [want[n] for n in MODEL.names]
        assert same(getattr(built, name), want), f"{cls.__name__}.{name} != schema {key} = {want!r}"


# --------------------------------------------------------------------------- copies of a default

#: the schema sections whose keys a stage package's modules go by (any other module: every section)
SECTIONS = {
    "simulate": ("simulate",),
    "rheology": ("rheology",),
    "tiling": ("tiling",),
    "clusters": ("clusters",),
    "potential": ("potential", "coarse"),
    "md": ("md",),
    "claims": ("claims",),
}

_NOT_LITERAL = object()


def key_names(sections) -> dict:
    """{name: {config keys}}: the names a copy of a key's default goes by in the code: the key's
    last part, its option's (the flag table), the simulator's field (`params.CONFIG_KEYS`) and
    PotentialSettings' field."""
    from forcespace.potential.pipeline import PotentialSettings
    from forcespace.simulate.params import CONFIG_KEYS

    names: dict[str, set] = {}

    def add(name, key):
        if key.split(".", 1)[0] in sections:
            names.setdefault(name.lower(), set()).add(key)

    for section in sections:
        for key, _ in _leaves(schema.spec(section)):
            add(key.rsplit(".", 1)[-1], f"{section}.{key}")
    for stage in _common.STAGES.values():
        for key, spec in stage.flags.items():
            add(
                flag_of(spec).removeprefix("--").removeprefix("no-").replace("-", "_"),
                f"{stage.section}.{key}",
            )
    for name, key in CONFIG_KEYS.items():
        add(name, key)
    for f in fields(PotentialSettings):
        add(f.name, f.metadata["key"])
    return names


def _literal_value(node):
    """The value a default written out in the source holds (None is no default), else _NOT_LITERAL."""
    try:
        value = ast.literal_eval(node)
    except (ValueError, TypeError, SyntaxError):  # a name, a call, arithmetic: not written out
        return _NOT_LITERAL
    return _NOT_LITERAL if value is None else value


def _equal(value, default) -> bool:
    if isinstance(value, bool) or isinstance(default, bool):
        return value is default
    if isinstance(value, tuple):
        value = list(value)
    return value == default


def schema_copies(source: str, names: dict) -> list[str]:
    """The literals of a module's `source` that repeat the schema's default of a config key under one
    of its `names` (`key_names`): a module constant, a class's field (also `field(default=...)`),
    a function's keyword default; each as 'CONSTANT', 'Class.field' or 'function(arg)' with its
    value and key."""
    found = []

    def check(where, name, node):
        if isinstance(node, ast.Call) and getattr(node.func, "id", getattr(node.func, "attr", "")) == "field":
            node = next((k.value for k in node.keywords if k.arg == "default"), None)
        value = _NOT_LITERAL if node is None else _literal_value(node)
        for key in sorted(names.get(name.lower(), ())):
            default = schema.spec(key).get("default", _NOT_LITERAL)
            if value is not _NOT_LITERAL and _equal(value, default):
                found.append(f"{where} = {ast.unparse(node)} ({key})")

    tree = ast.parse(source)
    for statement in tree.body:
        if isinstance(statement, ast.Assign):
            for target in statement.targets:
                if isinstance(target, ast.Name):
                    check(target.id, target.id, statement.value)
        elif (
            isinstance(statement, ast.AnnAssign)
            and isinstance(statement.target, ast.Name)
            and statement.value
        ):
            check(statement.target.id, statement.target.id, statement.value)
    classes = {
        child: node.name for node in ast.walk(tree) if isinstance(node, ast.ClassDef) for child in node.body
    }
    for node in ast.walk(tree):
        if isinstance(node, ast.ClassDef):
            for statement in node.body:
                if isinstance(statement, ast.AnnAssign) and isinstance(statement.target, ast.Name):
                    if statement.value is not None:
                        check(f"{node.name}.{statement.target.id}", statement.target.id, statement.value)
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            function = f"{classes[node]}.{node.name}" if node in classes else node.name
            a = node.args
            positional = a.posonlyargs + a.args
            pairs = list(zip(positional[len(positional) - len(a.defaults) :], a.defaults, strict=True))
            pairs += [(k, d) for k, d in zip(a.kwonlyargs, a.kw_defaults, strict=True) if d is not None]
            for arg, value in pairs:
                check(f"{function}({arg.arg})", arg.arg, value)
    return found


def _module_copies() -> dict:
    """{'where = value (key)': module} over every module of the package."""
    out = {}
    everything = tuple(schema.spec_sections())
    for path in sorted(PACKAGE.rglob("*.py")):
        sections = SECTIONS.get(path.relative_to(PACKAGE).parts[0], everything)
        for copy in schema_copies(path.read_text(), key_names(sections)):
            out[copy] = path.relative_to(PACKAGE).as_posix()
    return out


def test_no_module_holds_a_copy_of_a_schema_default():
    """A literal equal to the schema's default, under the key's name, is a second copy: changed in the
    schema alone, a run by hand or a call of the library keeps the old one."""
    copies = _module_copies()
    found = sorted(f"{module}: {copy}" for copy, module in copies.items())
    assert not found, "copies of schema defaults (take them from forcespace.schema.default): " + "; ".join(
        found
    )


def test_the_copy_check_catches_a_written_out_default():
    names = key_names(("rheology", "potential"))
    clean = (
        "from forcespace.schema import default\n"
        "MIN_BLOCKS = default('rheology.min_blocks')\n"
        "class Averages:\n    min_blocks: int = default('rheology.min_blocks')\n"
        "def averages(ds, min_blocks=None, weighting=default('rheology.weighting')):\n    pass\n"
    )
    assert schema_copies(clean, names) == []
    blocks, weighting = schema.default("rheology.min_blocks"), schema.default("rheology.weighting")
    samples = schema.default("potential.bootstrap_samples")
    planted = [  # (source, what is found)
        (f"MIN_BLOCKS = {blocks}\n", f"MIN_BLOCKS = {blocks} (rheology.min_blocks)"),
        (f"class A:\n    min_blocks: int = {blocks}\n", f"A.min_blocks = {blocks} (rheology.min_blocks)"),
        (
            f"class A:\n    min_blocks: int = field(default={blocks})\n",
            f"A.min_blocks = {blocks} (rheology.min_blocks)",
        ),
        (
            f"def f(ds, *, weighting={weighting!r}):\n    pass\n",
            f"f(weighting) = {weighting!r} (rheology.weighting)",
        ),
        # under the option's name (--bootstrap of potential.bootstrap_samples)
        (
            f"def g(bootstrap={samples}):\n    pass\n",
            f"g(bootstrap) = {samples} (potential.bootstrap_samples)",
        ),
    ]
    for source, found in planted:
        assert schema_copies(clean + source, names) == [found], source
    # another value under the name is another parameter, not a copy
    assert schema_copies(f"def f(min_blocks={blocks + 1}):\n    pass\n", names) == []


# --------------------------------------------------------------------------- ranges


def _option_keys(module) -> dict:
    """{dest: config key} of the table's options of the commands in `module`."""
    out = {}
    for stage in _common.STAGES.values():
        if COMMANDS[stage.command] == module:
            parser, _ = command_parser(stage.command)
            for key, spec in stage.flags.items():
                out[action(parser, flag_of(spec)).dest] = f"{stage.section}.{key}"
    return out


def _options_named(node, loops) -> list[str]:
    """The options an expression reads: `args.name`, `getattr(args, "name")`, or `getattr(args, v)`
    in a loop of v over names (`loops`: loop variable -> its names)."""
    if isinstance(node, ast.Attribute) and getattr(node.value, "id", None) == "args":
        return [node.attr]
    if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "getattr" and len(node.args) >= 2:
        obj, name = node.args[:2]
        if getattr(obj, "id", None) == "args":
            if isinstance(name, ast.Constant) and isinstance(name.value, str):
                return [name.value]
            if isinstance(name, ast.Name):
                return loops.get(name.id, [])
    return []


def own_bounds(source: str, keys: dict) -> list[str]:
    """The tests in a command line's `source` of an option of a config key (`keys` from
    `_option_keys`) against a number written out: a bound of its own, whether it repeats the
    schema's or has drifted from it."""
    found = []

    def visit(node, loops):
        if isinstance(node, ast.For) and isinstance(node.target, ast.Name):
            items = getattr(node.iter, "elts", [])
            names = [e.value for e in items if isinstance(e, ast.Constant) and isinstance(e.value, str)]
            loops = {**loops, node.target.id: names}
        if isinstance(node, ast.Compare):
            operands = [node.left, *node.comparators]
            if any(isinstance(o, ast.Constant) and type(o.value) in (int, float) for o in operands):
                for dest in (d for o in operands for d in _options_named(o, loops)):
                    if dest in keys:
                        found.append(f"{ast.unparse(node)} ({keys[dest]})")
        for child in ast.iter_child_nodes(node):
            visit(child, loops)

    visit(ast.parse(source), {})
    return found


@pytest.mark.parametrize("module", sorted({COMMANDS[s.command] for s in _common.STAGES.values()}))
def test_no_command_line_holds_a_bound_of_its_own(module):
    """A bound is the schema's: a stage tests an option with `schema.check` (which names the key and
    its range), not against a number of its own."""
    source = inspect.getsource(importlib.import_module(module))
    found = own_bounds(source, _option_keys(module))
    assert not found, f"{module}: bounds of its own {found}; use schema.check"


def test_the_bound_check_catches_a_written_out_bound():
    keys = _option_keys("forcespace.rheology.cli")
    low = schema.spec("rheology.min_blocks")["minimum"]
    for bound in (low, low - 1):  # the schema's bound repeated, or drifted from it
        assert own_bounds(f"if args.min_blocks < {bound}:\n    fail()\n", keys) == [
            f"args.min_blocks < {bound} (rheology.min_blocks)"
        ]
    assert own_bounds("schema.check('rheology.min_blocks', args.min_blocks)\n", keys) == []
    looped = "for name in ('min_blocks', 'sims'):\n    if not getattr(args, name) >= 2:\n        fail()\n"
    assert own_bounds(looped, keys) == ["getattr(args, name) >= 2 (rheology.min_blocks)"]
    assert own_bounds("if getattr(args, 'min_blocks') < 2:\n    fail()\n", keys) == [
        "getattr(args, 'min_blocks') < 2 (rheology.min_blocks)"
    ]
    assert own_bounds("if args.sims < 2:\n    fail()\n", keys) == []  # not a config key's option


# --------------------------------------------------------------------------- the workflow

#: a config value read with a fallback of its own: `.get("key", 3)`, `.get('key', "time")`
FALLBACK = re.compile(
    r"""\.get\(\s*["'][\w.]+["']\s*,\s*(-?[\d.]+(e-?\d+)?|["'][^"']*["']|True|False)\s*\)"""
)


def workflow_fallbacks(text: str) -> list[str]:
    return [m.group(0) for m in FALLBACK.finditer(text)]


def test_no_rule_or_rule_script_falls_back_to_a_value_of_its_own():
    """The Snakefile validates the config against the schema, which fills every key it leaves out:
    a rule or a rule script that reads a key with a fallback holds a second default."""
    files = [ROOT / "Snakefile", *sorted((ROOT / "workflow").rglob("*.smk"))]
    files += sorted((ROOT / "workflow" / "scripts").glob("*.py"))
    assert len(files) > 20
    found = [f"{p.relative_to(ROOT)}: {g}" for p in files for g in workflow_fallbacks(p.read_text())]
    assert not found, found
    assert workflow_fallbacks('n = config["simulate"].get("n_particles", 500)') == [
        '.get("n_particles", 500)'
    ]
    assert workflow_fallbacks("w = RHEO.get('weighting', 'time')") == [".get('weighting', 'time')"]
    assert workflow_fallbacks('md = config.get("md", {})') == []


# --------------------------------------------------------------------------- simulate parameters


def test_simulate_parameters_take_the_schema_default_and_range():
    """params.py has no second default or range of a config key: each comes from the schema."""
    from forcespace.errors import UserError
    from forcespace.simulate import params

    run = params.RunParameters()
    for name, key in params.CONFIG_KEYS.items():
        obj = next(o for o in (run, run.model, run.integrator) if hasattr(o, name))
        assert same(getattr(obj, name), schema.default(key)), f"params.{name} != schema {key}"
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
