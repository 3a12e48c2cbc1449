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

REFERENCE = SCHEMA.parents[2] / "docs" / "config.md"
BEGIN, END = "<!-- config-reference:begin -->", "<!-- config-reference:end -->"


def _type(spec: dict) -> str:
    kind = spec.get("type", "")
    if kind == "array":
        item = spec.get("items", {})
        return f"list of {item.get('type', 'any')}"
    if "enum" in spec:
        return " / ".join(json.dumps(v) for v in spec["enum"])
    return str(kind)


def render(schema_path: Path = SCHEMA) -> str:
    schema = yaml.safe_load(Path(schema_path).read_text())
    lines = ["| key | type | range | default | description |", "|---|---|---|---|---|"]
    for section, sec in schema["properties"].items():
        lines.append(f"| **{section}** | | | | {sec.get('description', '')} |")
        for key, spec in sec.get("properties", {}).items():
            default = json.dumps(spec["default"]) if "default" in spec else ""
            desc = " ".join(spec.get("description", "").split())
            lines.append(f"| `{section}.{key}` | {_type(spec)} | {range_text(spec)} | `{default}` | {desc} |")
    return "\n".join(lines) + "\n"


def readme_section(readme: Path) -> str:
    text = Path(readme).read_text()
    start, stop = text.index(BEGIN) + len(BEGIN), text.index(END)
    return text[start:stop].strip("\n") + "\n"


def update_readme(readme: Path) -> None:
    text = Path(readme).read_text()
    start, stop = text.index(BEGIN) + len(BEGIN), text.index(END)
    Path(readme).write_text(text[:start] + "\n" + render() + text[stop:])


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--update":
        update_readme(Path(sys.argv[2] if len(sys.argv) > 2 else REFERENCE))
    else:
        sys.stdout.write(render())
