"""The stages' parsed options, read as the tests of the one source (the schema) and of the one flag
table (workflow/scripts/_common.py STAGES) compare them with the config."""

from __future__ import annotations

import math


def action(parser, flag):
    """The argparse action of `flag` (None when the parser has no such option)."""
    for act in parser._actions:
        if flag in act.option_strings:
            return act
    return None


def flag_of(spec) -> str:
    """The option of a flag-table entry: `--name` or (`--name`, kind)."""
    return spec if isinstance(spec, str) else spec[0]


def same(a, b) -> bool:
    """An option's value and a config value agree: equal item by item, numbers to rounding, and a
    comma-separated text item by item as numbers where they are numbers."""
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, str) and isinstance(b, str) and "," in a:
        return [_number(x) for x in a.split(",")] == [_number(x) for x in b.split(",")]
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return math.isclose(a, b, rel_tol=1e-12)
    return a == b


def _number(x):
    try:
        return float(x)
    except ValueError:
        return x
