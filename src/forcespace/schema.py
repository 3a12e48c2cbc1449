"""The config schema, workflow/schemas/config.schema.yaml, as the package reads it: package data
(forcespace/config.schema.yaml, a link to it in a checkout, the file itself in a built package),
the one default and the one range of every parameter. Stage options and settings that are config
keys take their default from here (`default`) and are checked against its range (`check`), so a
run by hand and a run by the workflow agree and no second copy can drift."""

from __future__ import annotations

import functools
import importlib.resources
from pathlib import Path

#: the schema as the installed package holds it (a Traversable: a file in any kind of install)
SCHEMA = importlib.resources.files("forcespace") / "config.schema.yaml"
_BOUNDS = (
    ("minimum", ">=", lambda v, b: v >= b),
    ("exclusiveMinimum", ">", lambda v, b: v > b),
    ("maximum", "<=", lambda v, b: v <= b),
    ("exclusiveMaximum", "<", lambda v, b: v < b),
)


@functools.cache
def _schema() -> dict:
    import yaml

    return yaml.safe_load(SCHEMA.read_text(encoding="utf-8"))


def spec(key: str) -> dict:
    """The schema entry of a dotted config key, e.g. 'simulate.kn_per_sigma'."""
    node = _schema()
    for part in key.split("."):
        node = node["properties"][part]
    return node


def spec_sections() -> list[str]:
    """The config's sections (simulate, rheology, ...), in the schema's order."""
    return [k for k, v in _schema()["properties"].items() if "properties" in v]


def default(key: str):
    """The schema's default of a config key: the default of every stage option and setting that is
    one (argparse's `default=default("rheology.min_blocks")`)."""
    return spec(key)["default"]


def knob(key: str, value=None):
    """A dataclass field whose default is the schema's default of `key` (a list as a tuple), or
    `value` given (the default in the form the field keeps), the key in its metadata."""
    import dataclasses

    if value is None:
        value = default(key)
        value = tuple(value) if isinstance(value, list) else value
    return dataclasses.field(default=value, metadata={"key": key})


def default_text(key: str, names=None) -> str:
    """The schema's default of a list key as an option's comma-separated text; of a mapping key,
    its values in the order `names`, None as 'auto' (the text the workflow gives the option)."""
    value = default(key)
    items = value if names is None else ["auto" if value[n] is None else value[n] for n in names]
    return ",".join(str(v) for v in items)


def default_grid(key: str) -> list:
    """The schema's default of a {min, max, count} grid key as an option's three values."""
    value = default(key)
    return [value["min"], value["max"], value["count"]]


def _merged(base: dict, over: dict) -> dict:
    """`over` merged into a copy of `base`, section by section (Snakemake's merge of config files)."""
    out = dict(base)
    for key, value in over.items():
        nested = isinstance(value, dict) and isinstance(out.get(key), dict)
        out[key] = _merged(out[key], value) if nested else value
    return out


def _filled(node: dict, entry: dict) -> dict:
    """`node` with every key of the schema object `entry` it lacks given its default."""
    out = dict(node)
    for key, sub in entry.get("properties", {}).items():
        if "properties" in sub:
            out[key] = _filled(out.get(key, sub.get("default", {})), sub)
        elif key not in out and "default" in sub:
            out[key] = sub["default"]
    return out


def config(*layers) -> dict:
    """A workflow config as the Snakefile sees it: the layers (dicts, or paths of YAML files such as
    config.yaml and a sweep), each merged over the ones before it section by section as Snakemake
    merges `--configfile`, and every key they leave out given the schema's default. With no layer:
    the schema's defaults."""
    out: dict = {}
    for layer in layers:
        over = layer if isinstance(layer, dict) else load_yaml(layer)
        out = _merged(out, over)
    return _filled(out, _schema())


def load_yaml(path) -> dict:
    """A config file's mapping; a file that is not YAML, or not a mapping, is a UserError naming the
    file and the line (and column) where parsing stopped."""
    import yaml

    from forcespace.errors import UserError

    try:
        data = yaml.safe_load(Path(path).read_text())
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f"{path}, line {mark.line + 1}, column {mark.column + 1}" if mark else str(path)
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise UserError(f"{where}: not valid YAML ({problem})") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise UserError(f"{path}: a config file is a mapping of sections, got a {type(data).__name__}")
    return data


def range_text(entry: dict) -> str:
    """The range of a schema entry (of its items, for an array), e.g. '> 0, <= 0.1' ('' when
    unbounded): the error messages here and the config reference (forcespace.configdoc)."""
    entry = entry.get("items", entry) if entry.get("type") == "array" else entry
    return ", ".join(f"{sym} {entry[name]}" for name, sym, _ in _BOUNDS if name in entry)


def bounds_text(key: str) -> str:
    """The schema's range of a config key."""
    return range_text(spec(key))


def check(key: str, value, name: str | None = None, where: str | None = None) -> None:
    """UserError naming the parameter when `value` is outside the schema's range or enum of `key`."""
    from forcespace.errors import UserError

    s = spec(key)
    label = f"{where}: {name or key}" if where else (name or key)
    if "enum" in s and value not in s["enum"]:
        raise UserError(f"{label} must be one of {', '.join(map(str, s['enum']))}, got {value!r}")
    for bound, sym, ok in _BOUNDS:
        if bound in s and not ok(value, s[bound]):
            raise UserError(
                f"{label} must be {sym} {s[bound]} (config {key}: {bounds_text(key)}), got {value!r}"
            )
