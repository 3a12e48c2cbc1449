"""Render the config schema as a Markdown table (the configuration reference, docs/config.md).

`python -m forcespace.configdoc` prints it; a test checks that docs/config.md holds exactly this
text between the markers, so the documentation cannot drift from the schema.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import yaml

from forcespace.schema import SCHEMA, range_text

#: the reference in a checkout (src/forcespace/configdoc.py -> docs/config.md)
REFERENCE = Path(__file__).resolve().parents[2] / "docs" / "config.md"
BEGIN, END = "<!-- config-reference:begin -->", "<!-- config-reference:end -->"


def _type(spec: dict) -> str:
    kind = spec.get("type", "")
    if kind == "array":
        item = spec.get("items", {})
        return f"list of {item.get('type', 'any')}"
    if "enum" in spec:
        return " / ".join(json.dumps(v) for v in spec["enum"])
    return str(kind)


def render(schema_path=SCHEMA) -> str:
    """The reference table of the schema at `schema_path` (a path or the package's Traversable)."""
    schema = yaml.safe_load(schema_path.read_text(encoding="utf-8"))
    lines = ["| key | type | range | default | description |", "|---|---|---|---|---|"]
    for section, sec in schema["properties"].items():
        if "properties" not in sec:  # a key outside the sections (workdir)
            lines.append(_row(section, sec))
            continue
        lines.append(f"| **{section}** | | | | {sec.get('description', '')} |")
        for key, spec in sec["properties"].items():
            lines += _rows(f"{section}.{key}", spec)
    return "\n".join(lines) + "\n"


def _rows(key: str, spec: dict) -> list[str]:
    """The key's row, then one per key of an object's own (md.bisect.coarse, ...)."""
    rows = [_row(key, spec)]
    for sub, sub_spec in spec.get("properties", {}).items():
        rows += _rows(f"{key}.{sub}", sub_spec)
    return rows


def _row(key: str, spec: dict) -> str:
    default = json.dumps(spec["default"]) if "default" in spec else ""
    desc = " ".join(spec.get("description", "").split())
    return f"| `{key}` | {_type(spec)} | {range_text(spec)} | `{default}` | {desc} |"


def readme_section(readme: Path) -> str:
    """The generated text between the BEGIN and END markers of `readme` (what render() must equal)."""
    text = Path(readme).read_text()
    start, stop = text.index(BEGIN) + len(BEGIN), text.index(END)
    return text[start:stop].strip("\n") + "\n"


def update_readme(readme: Path) -> None:
    """Replace the text between the BEGIN and END markers of `readme` with render()."""
    text = Path(readme).read_text()
    start, stop = text.index(BEGIN) + len(BEGIN), text.index(END)
    Path(readme).write_text(text[:start] + "\n" + render() + text[stop:])


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--update":
        update_readme(Path(sys.argv[2] if len(sys.argv) > 2 else REFERENCE))
    else:
        sys.stdout.write(render())
