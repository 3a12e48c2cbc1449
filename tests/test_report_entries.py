"""Snakemake's report (`snakemake --report`) shows each figure once: the PNG, with its caption; the
PDF beside it is an output of the same rule but no second entry of the report."""

import json
import os
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest

from tests.support.workflow import ROOT, copy_workflow

#: every output a rule flags for the report, as [rule, path] pairs, from the parsed workflow
LIST_REPORTED = """
import json, os, sys
from pathlib import Path
from snakemake.api import SnakemakeApi
from snakemake.settings.types import ConfigSettings, OutputSettings, ResourceSettings

workdir = Path(sys.argv[1])
os.chdir(workdir)
with SnakemakeApi(OutputSettings(quiet={"all"})) as api:
    workflow = api.workflow(
        resource_settings=ResourceSettings(cores=1), config_settings=ConfigSettings(),
        snakefile=Path("Snakefile"), workdir=workdir,
    )._workflow
    print(json.dumps([[r.name, str(f)] for r in workflow.rules for f in r.output if "report" in f.flags]))
"""


@pytest.fixture(scope="module")
def reported(tmp_path_factory):
    wd = copy_workflow(tmp_path_factory.mktemp("workflow"))
    result = subprocess.run(
        [sys.executable, "-c", LIST_REPORTED, str(wd)],
        capture_output=True,
        text=True,
        timeout=600,
        env=dict(os.environ, PYTHONPATH=str(ROOT / "src")),
    )
    assert result.returncode == 0, result.stderr[-3000:]
    return json.loads(result.stdout.splitlines()[-1])


@pytest.mark.workflow
def test_the_report_lists_each_figure_once(reported):
    figures = [Path(path) for _, path in reported if path.startswith("results/figures/")]
    assert len(figures) >= 10, reported  # every figure rule of the paper is in the report
    twice = [stem for stem, n in Counter(p.stem for p in figures).items() if n > 1]
    assert not twice, f"figures listed more than once in the report: {twice}"
    assert {p.suffix for p in figures} == {".png"}, figures


@pytest.mark.workflow
def test_each_figure_rule_still_writes_its_pdf(reported):
    """Out of the report is not out of the workflow: every reported figure's rule writes its PDF."""
    from snakemake.io import report

    assert "report" in report("a.png").flags  # the flag the listing above reads
    text = "\n".join(p.read_text() for p in (ROOT / "workflow" / "rules").glob("*.smk"))
    for rule, path in reported:
        if path.startswith("results/figures/"):
            stem = Path(path).stem
            assert f'figure("{stem}")' in text, f"{rule}: {stem} no longer made by figure()"
