"""The repository's scripts (benchmarks/, sweeps/) as modules, for the tests of their functions."""

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def load_script(relative: str, name: str | None = None):
    """The script at ROOT / `relative` imported as a module; its folder goes on sys.path first, so
    that it finds its sibling helpers (benchmarks/_sample.py) as it does when run."""
    path = ROOT / relative
    if str(path.parent) not in sys.path:
        sys.path.insert(0, str(path.parent))
    spec = importlib.util.spec_from_file_location(name or path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
