"""The config schema, workflow/schemas/config.schema.yaml, as the package reads it: the one default
and the one range of every parameter. Stage parameters that are config keys take their
default from here (`default`) and are checked against its range (`check`), so a run by hand and a
run by the workflow agree and no second copy can drift."""

from __future__ import annotations

import functools
from pathlib import Path

SCHEMA = Path(__file__).resolve().parents[2] / "workflow" / "schemas" / "config.schema.yaml"
_BOUNDS = (
    ("minimum", ">=", lambda v, b: v >= b),
    ("exclusiveMinimum", ">", lambda v, b: v > b),
    ("maximum", "<=", lambda v, b: v <= b),
    ("exclusiveMaximum", "<", lambda v, b: v < b),
)


@functools.cache
def _schema() -> dict:
    import yaml

    return yaml.safe_load(SCHEMA.read_text())


def spec(key: str) -> dict:
    """The schema entry of a dotted config key, e.g. 'simulate.kn_per_sigma'."""
    node = _schema()
    for part in key.split("."):
        node = node["properties"][part]
    return node


def default(key: str):
    """The schema's default of a config key."""
    return spec(key)["default"]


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
    import yaml

    out: dict = {}
    for layer in layers:
        over = layer if isinstance(layer, dict) else yaml.safe_load(Path(layer).read_text()) or {}
        out = _merged(out, over)
    return _filled(out, _schema())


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
