"""What a new user trips on, mended: output files take the umask's mode (not mkstemp's 0600),
`python -m forcespace --help` lists every stage with a line on what it does, and `--version` prints
the package's version (the one pyproject.toml gives)."""

import os
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import forcespace
from forcespace.cli import STAGES, summary
from forcespace.io import global_attrs, write_dataset, write_text

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def umask():
    """Run under a chosen umask, restored afterwards."""
    saved = os.umask(0o022)
    try:
        yield lambda mask: os.umask(mask)
    finally:
        os.umask(saved)


def _dataset():
    ds = xr.Dataset({"x": ("n", np.arange(3.0), {"units": "1"})})
    ds.attrs.update(global_attrs("umask test", {}, None, "test"))
    return ds


@pytest.mark.parametrize("mask", [0o022, 0o002, 0o077])
def test_outputs_take_the_umask_mode(tmp_path, umask, mask):
    from forcespace.plotstyle import figure, save

    umask(mask)
    written = [write_dataset(_dataset(), tmp_path / "a.nc"), write_text("text\n", tmp_path / "a.md")]
    fig, _ = figure()
    written += save(fig, [tmp_path / "a.png", tmp_path / "a.pdf"])
    for path in written:
        assert path.stat().st_mode & 0o777 == 0o666 & ~mask, f"{path.name}: {oct(path.stat().st_mode)}"
    # a rewrite keeps the rule (the temporary file replaces the old one)
    write_dataset(_dataset(), tmp_path / "a.nc")
    assert (tmp_path / "a.nc").stat().st_mode & 0o777 == 0o666 & ~mask
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.md", "a.nc", "a.pdf", "a.png"]


def _forcespace(*args):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    return subprocess.run(
        [sys.executable, "-m", "forcespace", *args], capture_output=True, text=True, env=env, timeout=300
    )


def test_help_lists_every_stage_with_its_line():
    result = _forcespace("--help")
    assert result.returncode == 0, result.stderr
    text = result.stdout
    listed = text[text.index("stages:") :].splitlines()[1:]
    for name in STAGES:
        line = next((row for row in listed if row.split()[:1] == [name]), None)
        assert line is not None, f"--help does not list {name}"
        words = line.split()[1:]
        assert len(words) >= 4, f"{name}: no line on what it does"
        assert " ".join(words) in " ".join(summary(name).split())
    assert summary("flowcurve").startswith("Collect sim.nc runs into flowcurve.nc")
    assert _forcespace().returncode == 0 and "stages:" in _forcespace().stdout


def test_version_is_the_package_version():
    result = _forcespace("--version")
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == f"forcespace {forcespace.__version__}"
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["version"] == forcespace.__version__, "pyproject.toml and forcespace.__version__ disagree"
