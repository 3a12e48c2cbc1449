"""check-config: config files checked as the workflow reads them, each error named by its file.

Snakemake parses `--configfile` before the Snakefile runs and refuses a file that is not YAML
without its name or line, and a missing one with a traceback; this command names both, then checks
the layers merged in order over the base config (config.yaml) against the schema, as the
Snakefile does, naming a key that is unknown, mistyped or out of range by its path.
"""

from __future__ import annotations

from pathlib import Path

from forcespace import schema
from forcespace.errors import UserError


def check_layers(paths, base: str | None = "config.yaml") -> dict:
    """The workflow config of the layers `paths` (config files, merged in order over `base` when
    it exists) with the schema's defaults filled in; a UserError naming the file and line of a file
    that is not a YAML mapping, or the key path and file of a value the schema refuses."""
    import jsonschema

    files = ([Path(base)] if base and Path(base).is_file() else []) + [Path(p) for p in paths]
    for path in files:
        if not path.is_file():
            raise UserError(f"{path}: no such config file")
    layers = [schema.load_yaml(path) for path in files]
    merged = schema.config(*layers)
    spec = schema._schema()
    error = jsonschema.exceptions.best_match(
        jsonschema.validators.validator_for(spec)(spec).iter_errors(merged)
    )
    if error is not None:
        key = ".".join(str(part) for part in error.absolute_path) or "(top level)"
        # the last layer that sets the key is the one to edit
        named = [p for p, layer in zip(files, layers, strict=True) if _sets(layer, error.absolute_path)]
        where = f"{named[-1]}: " if named else ""
        raise UserError(f"{where}config {key}: {error.message}")
    return merged


def _sets(layer: dict, path) -> bool:
    node = layer
    for part in path:
        if isinstance(node, dict) and part in node:
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and part < len(node):
            node = node[part]
        else:
            return False
    return True


def add_arguments(parser) -> None:
    parser.add_argument("configs", nargs="+", help="config files in the order of --configfile")
    parser.add_argument(
        "--base", default="config.yaml", help="the workflow's own config, merged first when it exists"
    )


def run(args) -> int:
    """Check config files as the workflow reads them: each a YAML mapping (else its file and line
    are named), merged in order over the base config and checked against the schema (an unknown,
    mistyped or out-of-range key named by its path and file)."""
    check_layers(args.configs, args.base)
    print(f"check-config: {', '.join(args.configs)} valid")
    return 0


COMMANDS = {"check-config": (add_arguments, run)}
