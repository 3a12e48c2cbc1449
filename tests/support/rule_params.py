"""The params of every job Snakemake plans for a config, as its DAG holds them: what decides whether a
job of an up-to-date results directory reruns (Snakemake's params trigger).

`python tests/support/rule_params.py WORKDIR [CONFIGFILE ...]` prints {job: params} as JSON for the
workflow in WORKDIR (a copy: Snakemake keeps its .snakemake/ there). `digest` reduces it to one
SHA-256 and a job count per rule, which tests/data/rule_params.json pins for the default run and the
smoke sweep (tests/test_config.py); `--update` rewrites that pin after a change meant to rerun jobs.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PIN = ROOT / "tests" / "data" / "rule_params.json"
#: the configs the pin covers: the default run (config.yaml alone) and the smoke sweep over it
PINNED = {"default": [], "smoke": ["sweeps/smoke.yaml"]}


def _plan(workdir: Path, configfiles: list[str]) -> dict:
    from snakemake.api import SnakemakeApi
    from snakemake.settings.types import ConfigSettings, DAGSettings, OutputSettings, ResourceSettings

    os.chdir(workdir)
    with SnakemakeApi(OutputSettings()) as api:
        workflow_api = api.workflow(
            resource_settings=ResourceSettings(cores=1),
            config_settings=ConfigSettings(configfiles=[Path(c).resolve() for c in configfiles]),
            snakefile=Path("Snakefile"),
            workdir=workdir,
        )
        dag_api = workflow_api.dag(dag_settings=DAGSettings(forceall=True))
        workflow = dag_api.workflow_api._workflow
        workflow._prepare_dag(forceall=True, ignore_incomplete=True, lock_warn_only=True)
        workflow._build_dag()
        out = {}
        for job in workflow.dag.jobs:
            wildcards = ",".join(f"{k}={v}" for k, v in sorted(job.wildcards_dict.items()))
            out[f"{job.rule.name}:{wildcards}"] = dict(job.params.items())
        return out


def job_params(workdir: Path, *configfiles: str) -> dict:
    """{rule:wildcards: params} of every job planned in the workflow copy `workdir` (in a process of
    its own: Snakemake changes the working directory)."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT / "src"), str(ROOT)]))
    result = subprocess.run(
        [sys.executable, __file__, str(workdir), *configfiles],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    if result.returncode:
        raise RuntimeError(result.stderr[-3000:])
    return json.loads(result.stdout)


def digest(params: dict) -> dict:
    """{rule: {"jobs": count, "sha256": digest of its jobs' params}}."""
    rules: dict[str, dict] = {}
    for job, values in sorted(params.items()):
        rules.setdefault(job.split(":")[0], {})[job] = values
    return {
        rule: {
            "jobs": len(jobs),
            "sha256": hashlib.sha256(json.dumps(jobs, sort_keys=True, default=str).encode()).hexdigest(),
        }
        for rule, jobs in rules.items()
    }


def pinned_digests(workdir_of) -> dict:
    """{config name: digest} of the pinned configs, each planned in the workflow copy workdir_of(name)."""
    return {name: digest(job_params(workdir_of(name), *files)) for name, files in PINNED.items()}


if __name__ == "__main__":
    if sys.argv[1:2] == ["--update"]:
        import tempfile

        from tests.support.workflow import copy_workflow

        with tempfile.TemporaryDirectory() as tmp:
            digests = pinned_digests(lambda name: copy_workflow(Path(tempfile.mkdtemp(dir=tmp))))
        PIN.write_text(json.dumps(digests, indent=1, sort_keys=True) + "\n")
        print(f"wrote {PIN}")
    else:
        workdir, *configfiles = sys.argv[1:]
        with open(os.devnull, "w") as quiet:  # Snakemake's log goes to stdout: keep it for the JSON
            stdout, sys.stdout = sys.stdout, quiet
            try:
                params = _plan(Path(workdir).resolve(), configfiles)
            finally:
                sys.stdout = stdout
        json.dump(params, sys.stdout, sort_keys=True, default=str)
