"""Every reference to the repository's docs resolves: each file of docs/ named in the code, the
workflow, the tests, the benchmarks or the README exists, and each section quoted after it (as in
docs/physics.md "Units") is one of that file's headings. And every code name the README and docs/
cite in backticks exists: a dotted name of the package (`forcespace.io.write_dataset`,
`potential.dataset.read_coarse`, `coarse.coarse_grain_tiles`, `_common.STAGES`) is an importable
attribute, a config key (`md.box`, `fit.h_min` of potential) is the schema's, and a function cited
bare (`read_clusters`, `stage_params(config, rule)`) is defined in the package."""

import dataclasses
import importlib
import inspect
import pkgutil
import re
from pathlib import Path

import pytest

import forcespace
from forcespace import schema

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


# --------------------------------------------------------------------------- code names

DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
DOTTED = re.compile(r"`([A-Za-z_]\w*(?:\.[A-Za-z_]\w*)+)(?:\([^`()]*\))?`")
#: a bare name is a code name when it is called (`name(...)`) or names a file reader or writer
BARE = re.compile(r"`([a-z_]\w*)(\([^`()]*\))?`")
FUNCTION_LIKE = ("read_", "write_", "build_")
#: suffixes of file names, which look dotted (`sim.nc`, `config.yaml`)
FILE_SUFFIXES = {
    "nc", "md", "yaml", "yml", "py", "lmp", "table", "html", "png", "pdf", "json", "txt", "tsv", "smk",
    "dat", "rst", "csv", "npz", "toml", "log", "out", "zip", "gz", "cfg", "sh", "in", "ckpt",
}  # fmt: skip
SCRIPTS = ROOT / "workflow" / "scripts"
#: the rule scripts' shared helper, which docs cite as `_common.NAME` (the rule scripts themselves
#: run on import)
SCRIPT_MODULES = {"_common"}
MODULES = sorted(
    m.name
    for m in pkgutil.walk_packages(forcespace.__path__, "forcespace.")
    if not m.name.endswith("__main__")
)
TOP = {name.split(".")[1] for name in MODULES}
#: a module's short name -> its full names (`coarse` -> forcespace.potential.coarse)
BY_SHORT: dict[str, list[str]] = {}
for _name in MODULES:
    BY_SHORT.setdefault(_name.rsplit(".", 1)[-1], []).append(_name)


def _attribute(module: str, path: list[str]) -> bool:
    try:
        obj = importlib.import_module(module)
    except ImportError:
        return False
    for part in path:
        if not hasattr(obj, part):
            return False
        obj = getattr(obj, part)
    return True


def _code(name: str) -> bool:
    """An importable attribute: `forcespace.a.b.c`, `a.b.c` below forcespace, `short.c` of a module
    whose last name is `short`, or `_common.c`."""
    parts = name.split(".")
    if parts[0] in SCRIPT_MODULES:  # workflow/scripts is on pytest's pythonpath
        return _attribute(parts[0], parts[1:])
    full = parts if parts[0] == "forcespace" else ["forcespace", *parts]
    for cut in range(len(full), 1, -1):
        if ".".join(full[:cut]) in MODULES:
            return _attribute(".".join(full[:cut]), full[cut:])
    return any(_attribute(module, parts[1:]) for module in BY_SHORT.get(parts[0], []))


def _config_key(name: str) -> bool:
    """A schema key, from the top (`md.box`) or below a section (`fit.h_min`: potential.fit.h_min)."""
    for key in (name, *(f"{section}.{name}" for section in schema.spec_sections())):
        try:
            schema.spec(key)
            return True
        except (KeyError, TypeError):
            continue
    return False


def _parameters_key(name: str) -> bool:
    """A key of a sim.nc's `parameters` JSON (`model.kn_per_sigma`, `integrator.disp_max`)."""
    from forcespace.simulate.params import RunParameters

    node = dataclasses.asdict(RunParameters())
    for part in name.split("."):
        if not isinstance(node, dict) or part not in node:
            return False
        node = node[part]
    return True


def _code_names():
    for doc in DOCS:
        for number, line in enumerate(doc.read_text().splitlines(), 1):
            where = f"{doc.relative_to(ROOT)}:{number}"
            for match in DOTTED.finditer(line):
                name = match.group(1)
                first, last = name.split(".")[0], name.split(".")[-1]
                if last in FILE_SUFFIXES or first not in TOP | set(BY_SHORT) | SCRIPT_MODULES | {
                    "forcespace"
                }:
                    continue  # a file, or another library's name (`np.linalg`, `ds.attrs`)
                yield where, name, "dotted"
            for match in BARE.finditer(line):
                name, call = match.groups()
                if call is not None or name.startswith(FUNCTION_LIKE):
                    yield where, name, "bare"


CODE_NAMES = sorted(set(_code_names()))


def _defined_names() -> set[str]:
    names = set()
    for module in MODULES:
        names |= {
            k for k, v in vars(importlib.import_module(module)).items() if callable(v) or inspect.ismodule(v)
        }
    return names | {k for k, v in vars(importlib.import_module("_common")).items() if callable(v)}


def test_code_names_are_found():
    assert len(CODE_NAMES) > 100  # the docs cite the code throughout, not a handful of names
    assert ("docs/contracts.md", "forcespace.clusters.dataset.read_clusters") in {
        (w.split(":")[0], n) for w, n, _ in CODE_NAMES
    }


def test_every_code_name_the_docs_cite_exists():
    defined = _defined_names()
    missing = [
        f"{where}: {name}"
        for where, name, kind in CODE_NAMES
        if not (
            (kind == "bare" and name in defined)
            or (kind == "dotted" and (_code(name) or _config_key(name) or _parameters_key(name)))
        )
    ]
    assert not missing, "the docs cite names the code does not have:\n" + "\n".join(missing)


def test_the_code_name_check_catches_a_moved_name():
    assert _code("forcespace.clusters.dataset.read_clusters") and _code("coarse.coarse_grain_tiles")
    assert not _code("forcespace.clusters.cli.read_clusters")  # where it was before it moved
    assert not _code("clusters.cli.run") and not _code("coarse.no_such_function")
    assert _config_key("md.box") and _config_key("fit.h_min") and not _config_key("fit.h_minimum")
    assert _parameters_key("model.overlap_production_strain") and not _parameters_key("model.kn_per_phi")


def test_the_design_counts_no_lines():
    """Line counts go stale with every edit: docs/design.md states none."""
    text = (ROOT / "docs" / "design.md").read_text()
    counted = re.findall(r"\b\d+ lines\b|\b\d+-line\b|\(\d+ lines?\)", text)
    assert not counted, f"docs/design.md counts lines: {counted}"
