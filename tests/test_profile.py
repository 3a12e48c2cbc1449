"""The default workflow profile (profiles/default/config.yaml) is applied to a plain `snakemake` run:
Snakemake looks for profiles/default/ beside the Snakefile and in the working directory
(snakemake/cli.py, parse_args), so the settings take effect with no `--workflow-profile`, and
`--workflow-profile none` is the control that shows they come from the profile."""

import pytest

from tests.support.workflow import ROOT, copy_workflow, snakemake

USING = "Using workflow specific profile profiles/default for setting default command line arguments."


def test_the_profile_is_where_snakemake_looks():
    assert (ROOT / "profiles" / "default" / "config.yaml").is_file()
    assert (ROOT / "Snakefile").is_file()  # profiles/default/ is found beside it


def test_the_scheduler_is_not_woken_every_second():
    """Snakemake re-runs its job selection (a stat of every ready job's inputs) once per timespan of
    max-jobs-per-timespan; at its 100/1s default that took 42 % of a core in the paper study."""
    import yaml
    from snakemake.settings.types import MaxJobsPerTimespan

    profile = yaml.safe_load((ROOT / "profiles" / "default" / "config.yaml").read_text())
    limit = MaxJobsPerTimespan.parse_choice(profile["max-jobs-per-timespan"])
    assert limit.timespan >= 60
    assert limit.max_jobs / limit.timespan >= 10  # no real limit on 2 cores: jobs last >= 1 s


@pytest.mark.workflow
def test_default_profile_is_applied(tmp_path):
    wd = copy_workflow(tmp_path)
    dry = snakemake(wd, "-n", "--configfile", "sweeps/smoke.yaml")
    assert dry.returncode == 0, (dry.stdout + dry.stderr)[-3000:]
    assert USING in dry.stderr
    # printshellcmds: each job's command is printed (script rules print "Shell command: None")
    assert "Shell command:" in dry.stdout + dry.stderr
    # cores: 2 comes from the profile, so a real run needs no --cores: Snakemake checks the cores
    # before it builds the DAG, and only then finds that no rule makes the (made-up) target
    run = snakemake(wd, "no_such_target")
    assert run.returncode != 0
    assert "cores have to be specified" not in run.stdout + run.stderr
    assert "No rule to produce no_such_target" in run.stdout + run.stderr
    # the control: without the profile the same run stops for want of --cores
    bare = snakemake(wd, "--workflow-profile", "none", "no_such_target")
    assert bare.returncode != 0 and USING not in bare.stderr
    assert "cores have to be specified" in bare.stdout + bare.stderr


@pytest.mark.workflow
def test_an_explicit_workflow_profile_replaces_the_default(tmp_path):
    """`--workflow-profile workflow/profiles/slurm` (tests/test_slurm.py, README) is used instead of
    profiles/default, not on top of it."""
    wd = copy_workflow(tmp_path)
    slurm = ["--workflow-profile", "workflow/profiles/slurm"]
    dry = snakemake(wd, "-n", *slurm, "--configfile", "sweeps/smoke.yaml")
    assert dry.returncode == 0, (dry.stdout + dry.stderr)[-3000:]
    assert "workflow specific profile workflow/profiles/slurm" in dry.stderr
    assert "profiles/default" not in dry.stderr
