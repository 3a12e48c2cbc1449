"""Each file is read through its stage's reader (each file's reader beside its writer, a rule of
docs/design.md "Layout decisions"): outside the stages' `dataset.py`, no module of the package and
no figure script opens a netCDF file itself (xarray's openers, or `forcespace.io.open_dataset`),
but for the modules listed in RAW_READERS with the reason each must; and no stage imports another
stage's `read_*` from anywhere but that stage's `dataset.py`. The source is read with `ast`, lazy
imports and calls included."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
SCRIPTS = ROOT / "workflow" / "scripts"

#: the calls that open a netCDF file: xarray's openers (as `xr.name`, `xarray.name` or imported by
#: name) and `forcespace.io.open_dataset`, the checked opener the readers are built on
OPENERS = {"open_dataset", "load_dataset", "open_dataarray", "load_dataarray", "open_mfdataset"}

#: modules (paths under src/) that open files without a stage's reader, each with its reason
RAW_READERS = {
    "forcespace/io.py": "the opener itself: open_dataset checks a file's variables and names the file",
    "forcespace/store/export.py": "the study store copies the workflow's files of every stage as they are",
    "forcespace/store/packing.py": "packs a file's variables undecoded (decode_cf=False), as stored bytes",
    "forcespace/store/importing.py": "restores a stored file as its stage wrote it (curves get their means)",
    "forcespace/simulate/checkpoint.py": "a checkpoint and a segment's end state, read by their writer",
    "forcespace/simulate/configuration.py": "configuration.nc: its writer and reader (configuration-1)",
    "forcespace/simulate/initial_file.py": "an --initial file of any kind, told apart to choose its reader",
    "forcespace/simulate/run.py": "--extend of a stopped run carries its last segment's end state on",
    "forcespace/claims/seeds.py": "claims.nc, the claims' own output, merged over seeds by claims-seeds",
}


def python_files() -> list[Path]:
    """The package's modules and the workflow's scripts."""
    return sorted((SRC / "forcespace").rglob("*.py")) + sorted(SCRIPTS.glob("*.py"))


def name_of(path: Path, src: Path = SRC) -> str:
    """`forcespace/<...>.py` for a module of the package, `workflow/scripts/<name>.py` for a script."""
    return path.relative_to(src).as_posix() if path.is_relative_to(src) else path.relative_to(ROOT).as_posix()


def stage_of(name: str) -> str:
    """forcespace/<stage>/<...>.py -> stage; '' for the package's shared modules and the scripts."""
    parts = name.split("/")
    return parts[1] if parts[0] == "forcespace" and len(parts) > 2 else ""


def opened(tree: ast.AST) -> list[int]:
    """Line numbers of the calls in `tree` that open a netCDF file (OPENERS)."""
    calls = (node for node in ast.walk(tree) if isinstance(node, ast.Call))
    named = ((node.lineno, getattr(node.func, "attr", getattr(node.func, "id", ""))) for node in calls)
    return sorted(line for line, name in named if name in OPENERS)


def foreign_readers(tree: ast.AST, stage: str) -> list[str]:
    """`module.read_*` imported from another stage's module that is not its `dataset`."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            parts = node.module.split(".")
            if parts[0] != "forcespace" or len(parts) < 3 or parts[1] == stage or parts[-1] == "dataset":
                continue
            found += [f"{node.module}.{a.name}" for a in node.names if a.name.startswith("read_")]
    return found


def violations(files, allowed=RAW_READERS, src: Path = SRC) -> list[str]:
    """What breaks the rule in `files` (paths under src/ or workflow/scripts/): raw opens outside a
    `dataset.py` and the `allowed` modules, another stage's reader not from its dataset, and an
    allowed module that no longer opens a file (its entry is stale)."""
    out, raw = [], set()
    for path in files:
        name = name_of(Path(path), src)
        tree = ast.parse(Path(path).read_text(), str(path))
        lines = opened(tree)
        if lines:
            raw.add(name)
        if lines and Path(path).name != "dataset.py" and name not in allowed:
            out.append(f"{name}: opens a netCDF file itself (line {', '.join(map(str, lines))})")
        out += [
            f"{name}: imports {r}, not its stage's dataset reader"
            for r in foreign_readers(tree, stage_of(name))
        ]
    out += [f"{name}: listed in RAW_READERS but opens no file" for name in sorted(set(allowed) - raw)]
    return out


def test_every_file_is_read_through_its_stages_reader():
    assert not violations(python_files()), "\n".join(violations(python_files()))


def test_every_raw_reader_says_why():
    assert all(reason.strip() for reason in RAW_READERS.values())


def plant(tmp_path, files: dict) -> list[Path]:
    """Write `files` ({path under src/: source}) into a tree at tmp_path/src."""
    paths = []
    for rel, text in files.items():
        path = tmp_path / "src" / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        paths.append(path)
    return paths


def test_a_planted_raw_read_outside_a_dataset_module_fails(tmp_path):
    raw = "import xarray as xr\n\n\ndef flow(path):\n    return xr.open_dataset(path)\n"
    checked = "from forcespace.io import open_dataset\n\n\ndef read(path):\n    return open_dataset(path)\n"
    paths = plant(tmp_path, {
        "forcespace/claims/sneaky.py": raw,  # the claims opening a stage's file themselves
        "forcespace/md/plot.py": checked.replace("def read", "def plot"),  # its own file, not by its reader
        "forcespace/rheology/dataset.py": raw + checked,  # the stage's reader: allowed
        "forcespace/io.py": checked,  # listed below
    })  # fmt: skip
    found = violations(paths, {"forcespace/io.py": "the opener"}, tmp_path / "src")
    assert found == [
        "forcespace/claims/sneaky.py: opens a netCDF file itself (line 5)",
        "forcespace/md/plot.py: opens a netCDF file itself (line 5)",
    ]


def test_a_planted_foreign_reader_and_a_stale_exception_fail(tmp_path):
    lazy = "def f():\n    from forcespace.rheology.flowcurve import read_flowcurve\n"  # a lazy import too
    paths = plant(tmp_path, {
        "forcespace/claims/inputs.py": lazy,
        "forcespace/md/inputs.py": "from forcespace.potential.dataset import read_potential",  # its dataset
        "forcespace/md/state.py": "from forcespace.md.trajectory import read_dump\n",  # its own stage
        "forcespace/store/export.py": "import json\n",  # listed, but opens nothing
    })  # fmt: skip
    found = violations(paths, {"forcespace/store/export.py": "copies files"}, tmp_path / "src")
    assert found == [
        "forcespace/claims/inputs.py: imports forcespace.rheology.flowcurve.read_flowcurve, "
        "not its stage's dataset reader",
        "forcespace/store/export.py: listed in RAW_READERS but opens no file",
    ]
