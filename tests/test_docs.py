"""Every reference to the repository's docs resolves: each file of docs/ named in the code, the
workflow, the tests, the benchmarks or the README exists, and each section quoted after it (as in
docs/physics.md "Units") is one of that file's headings."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = re.compile(r'docs/([A-Za-z_/]+\.md)(?: "([^"]+)")?')


def _references():
    files = [ROOT / "README.md", *ROOT.glob("docs/*.md")]
    for folder in ("src", "workflow", "tests", "benchmarks"):
        files += [
            p for p in (ROOT / folder).rglob("*") if p.suffix in (".py", ".smk", ".md", ".yaml", ".rst")
        ]
    for path in files:
        for match in REFERENCE.finditer(path.read_text(errors="replace")):
            section = " ".join(match.group(2).split()) if match.group(2) else None
            yield path.relative_to(ROOT), match.group(1), section


REFERENCES = sorted(set(_references()), key=lambda r: (str(r[0]), r[1], r[2] or ""))


def _headings(doc: Path) -> list[str]:
    return [line.lstrip("#").strip() for line in doc.read_text().splitlines() if line.startswith("#")]


def test_references_are_found():
    assert len(REFERENCES) > 50  # the check covers the code base, not a handful of files


@pytest.mark.parametrize(
    ("source", "doc", "section"), REFERENCES, ids=[f"{s}:{d}:{x}" for s, d, x in REFERENCES]
)
def test_doc_reference_resolves(source, doc, section):
    path = ROOT / "docs" / doc
    assert path.is_file(), f"{source} cites docs/{doc}, which does not exist"
    if section is not None:
        assert any(h == section or h.startswith(section) for h in _headings(path)), (
            f'{source} cites docs/{doc} "{section}", which is not a heading there'
        )
