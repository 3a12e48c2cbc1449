"""A job's start-up is the imports of its own stage: the CLI dispatcher, building a command's parser,
imports no other stage's code (their file formats, `<stage>.dataset`, aside), and the analysis jobs
that fit nothing or build no tree do not import scipy.optimize or numba (benchmarks/README.md
"Analysis jobs": each such import is 0.2-0.4 CPU s of every job)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from forcespace.cli import STAGES

#: modules of another stage a stage may import: the formats of the files it reads, the segment joins
SHARED = ("dataset", "store.segments")
#: known cross-stage imports, each with its reason
KNOWN = {
    # the LAMMPS tables are made from potential.nc's fit (its reader, in potential.dataset) and model
    "md": {"forcespace.potential.model"},
}


def loaded(command: str, *modules: str) -> set[str]:
    """sys.modules of a fresh Python after building `command`'s parser and importing `modules`."""
    code = (
        "import json, sys\n"
        "from forcespace.cli import command_parser\n"
        f"command_parser({command!r})\n"
        f"for m in {list(modules)!r}: __import__(m)\n"
        "print(json.dumps(sorted(sys.modules)))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return set(json.loads(done.stdout))


def stage_of(module: str) -> str:
    """forcespace.<stage>.<...> -> stage ('' for the package's shared modules: io, schema, ...)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 2 else ""


@pytest.mark.parametrize("command", sorted(STAGES))
def test_a_command_imports_its_own_stage_only(command):
    own = STAGES[command].split(".")[1]
    foreign = {
        m
        for m in loaded(command)
        if m.startswith("forcespace.") and stage_of(m) not in ("", own) and not m.endswith(SHARED)
    }
    assert foreign <= KNOWN.get(own, set()), f"{command} imports other stages' modules: {sorted(foreign)}"


@pytest.mark.parametrize(
    ("command", "runs_with", "unneeded"),
    [
        # counts pairs for g*(h): no fit, no transform
        ("coarse-segment", "forcespace.potential.segments", ("scipy.optimize", "scipy.special")),
        # joins the segments' MST lengths and averages the curves: no tree, no Delaunay
        ("join-clusters", "forcespace.clusters.dataset", ("numba", "scipy.spatial", "scipy.optimize")),
        ("tile", "forcespace.tiling.tiles", ("numba", "scipy.optimize")),
        # averages of the time series: the mean-field fit is meanfield's
        ("flowcurve", "forcespace.rheology.flowcurve", ("scipy.optimize",)),
        ("shear-rate-pdf", "forcespace.rheology.pdf", ("scipy.optimize",)),
    ],
)
def test_analysis_jobs_import_what_their_work_needs(command, runs_with, unneeded):
    modules = loaded(command, runs_with)
    assert runs_with in modules
    assert not modules & set(unneeded), f"{command} imports {sorted(modules & set(unneeded))}"


def test_the_dispatcher_alone_imports_no_stage_and_no_xarray():
    code = "import json, sys; import forcespace.cli; print(json.dumps(sorted(sys.modules)))"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    modules = set(json.loads(done.stdout))
    stages = {m for m in modules if m.startswith("forcespace.") and stage_of(m)}
    assert not stages, f"forcespace.cli imports {sorted(stages)}"
    assert "xarray" not in modules
