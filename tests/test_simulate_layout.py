"""The package's layout: no import circle, the simulation engine apart from its LF_DEM interop, and
the committed study store still made by this simulator (a refactoring of the engine must not move
its numerics: the store's fingerprint is a hash of a reference trajectory)."""

import ast
import json
from pathlib import Path

from forcespace.store import fingerprint

SRC = Path(__file__).resolve().parents[1] / "src"
STORE = Path(__file__).resolve().parents[1] / "studies" / "paper" / "seed1" / "store.json"


def _module(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph(package: str = "forcespace") -> dict[str, set[str]]:
    """{module: modules of `package` it imports}, function-level imports included (a lazy import is
    a dependency too). A package's own submodules are not its dependencies (they import it)."""
    modules = {_module(p): p for p in (SRC / package.replace(".", "/")).rglob("*.py")}
    graph = {}
    for name, path in modules.items():
        deps = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                for alias in node.names:  # `from pkg import module` names the module
                    full = f"{node.module}.{alias.name}"
                    deps.add(full if full in modules else node.module)
            elif isinstance(node, ast.Import):
                deps.update(alias.name for alias in node.names)
        is_package = path.name == "__init__.py"
        graph[name] = {
            d for d in deps if d in modules and d != name and not (is_package and d.startswith(name + "."))
        }
    return graph


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The import circles of `graph` (each as the modules along it, the first again at the end)."""
    found, state, path = [], {}, []

    def visit(node):
        state[node] = "open"
        path.append(node)
        for dep in sorted(graph[node]):
            if state.get(dep) == "open":
                found.append(path[path.index(dep) :] + [dep])
            elif dep not in state:
                visit(dep)
        path.pop()
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node)
    return found


def test_circles_finds_a_planted_circle():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert circles(graph) == [["a", "b", "c", "a"]]
    assert circles({"a": {"b"}, "b": set()}) == []


def test_the_package_has_no_import_circle():
    assert circles(import_graph()) == []


def test_the_engine_never_imports_the_lfdem_interop():
    graph = import_graph("forcespace.simulate")
    interop = "forcespace.simulate.lfdem"
    engine = {m for m in graph if not (m == interop or m.startswith(interop + "."))}
    assert engine and len(engine) < len(graph)
    leaks = {m: sorted(d for d in graph[m] if d.startswith(interop)) for m in engine}
    assert {m: d for m, d in leaks.items() if d} == {}


def test_the_committed_store_was_made_by_this_simulator():
    # the first run of the paper study's store: its numerics (model, integrator) and its fingerprint
    run = next(iter(json.loads(STORE.read_text())["runs"].values()))
    assert fingerprint.simulator_fingerprint(run["parameters"]) == run["fingerprint"]
