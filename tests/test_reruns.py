"""A config edit reruns only what it changes: each rule's params are its own stage's config
values that change its output (workflow/scripts/_common.py), so after a run of a tiny sweep a dry run
schedules only the new state point's jobs and their dependants, only the new MD runs and their
dependants for a new density, temperature or MD seed, every simulation when a model parameter
changes, no compute job when a figure choice, a scheduler resource or a run control (checkpoint
spacing, wall-time budget) changes; a config key that has no place is refused by name before any
job runs."""

import re

import pytest

from tests.support.workflow import copy_workflow, snakemake

# one state point of the smoke grid, through every stage (MD included)
TINY = """simulate:
  phi: [0.8]
  sigma: [5]
md:
  potentials: [{phi: 0.8, sigma: 5}]
"""
#: rules whose jobs compute (everything but figures and `all`)
COMPUTE = {
    "simulate", "flowcurve", "meanfield", "shear_rate_pdf", "tile", "clusters_segment", "clusters",
    "coarse_grain", "potential", "lammps_input", "md", "md_slow_anneal", "md_state", "claims",
}  # fmt: skip
#: rules with one job for the whole grid: a new state point is among their inputs
GRID_WIDE = {"flowcurve", "meanfield", "shear_rate_pdf", "claims"}


def scheduled(wd, *configfiles):
    """{(rule, first output)} of the jobs `snakemake -n` schedules with these config files."""
    result = snakemake(wd, "-n", "--configfile", "sweeps/smoke.yaml", "tiny.yaml", *configfiles)
    text = result.stdout + result.stderr
    assert result.returncode == 0, text[-3000:]
    jobs = re.findall(r"^(?:local)?rule (\w+):\n(?:    (?!output:).*\n)*    output: ([^,\n]+)", text, re.M)
    if "Nothing to be done" not in text:
        assert jobs, f"no job parsed from the dry run:\n{text[-3000:]}"
    return set(jobs)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """The tiny sweep run once, end to end."""
    wd = copy_workflow(tmp_path_factory.mktemp("tiny"))
    (wd / "tiny.yaml").write_text(TINY)
    result = snakemake(wd, "--cores", "2", "--configfile", "sweeps/smoke.yaml", "tiny.yaml", timeout=1500)
    assert result.returncode == 0, (result.stdout + result.stderr)[-5000:]
    assert scheduled(wd) == set(), "a finished run schedules nothing"
    return wd


def _edit(wd, name, text):
    (wd / name).write_text(text)
    return name


@pytest.mark.workflow
@pytest.mark.slow
def test_a_new_stress_schedules_its_jobs_and_dependants_only(tiny):
    jobs = scheduled(tiny, _edit(tiny, "more.yaml", "simulate:\n  sigma: [5, 20]\n"))
    compute = {(rule, out) for rule, out in jobs if rule in COMPUTE}
    per_state = {(rule, out) for rule, out in compute if rule not in GRID_WIDE}
    assert {rule for rule, _ in compute} - {rule for rule, _ in per_state} == GRID_WIDE
    beyond = sorted(out for _, out in per_state if not out.endswith("/phi0.8_sigma20.nc"))
    assert not beyond, f"scheduled beyond the new state point: {beyond}"
    # the new state point's own jobs: per strain segment tile, clusters_segment and coarse_grain,
    # per run clusters and potential (every coarse.l_bin)
    per_state_rules = {"simulate", "tile", "clusters_segment", "clusters", "coarse_grain", "potential"}
    assert {rule for rule, _ in per_state} == per_state_rules
    assert ("simulate", "results/sim/seg0/phi0.8_sigma20.nc") in per_state


@pytest.mark.workflow
@pytest.mark.slow
def test_a_model_parameter_reruns_every_simulation(tiny):
    jobs = scheduled(tiny, _edit(tiny, "kn.yaml", "simulate:\n  kn_per_sigma: 250.0\n"))
    assert ("simulate", "results/sim/seg0/phi0.8_sigma5.nc") in jobs
    assert {"tile", "clusters", "potential", "md", "claims"} <= {rule for rule, _ in jobs}


@pytest.mark.workflow
@pytest.mark.slow
def test_a_new_md_seed_schedules_its_replica_and_dependants_only(tiny):
    """md.seeds [1, 3] (the smoke sweep's) -> [1, 3, 5]: the new replica's runs and state diagram,
    the claims and Fig. 10; the other seeds' runs and everything upstream stay."""
    jobs = scheduled(tiny, _edit(tiny, "seeds.yaml", "md:\n  seeds: [1, 3, 5]\n"))
    compute = {(rule, out) for rule, out in jobs if rule in COMPUTE}
    assert {rule for rule, _ in compute} == {"md", "md_slow_anneal", "md_state", "claims"}
    beyond = sorted(out for rule, out in compute if rule != "claims" and "/seed5/" not in out)
    assert not beyond, f"scheduled beyond the new replica: {beyond}"
    assert ("md_state", "results/md/phi0.8_sigma5/seed5/state.nc") in compute
    assert "figure_md_state" in {rule for rule, _ in jobs}


@pytest.mark.workflow
@pytest.mark.slow
def test_a_figure_choice_or_a_resource_schedules_no_compute_job(tiny):
    figures = _edit(
        tiny,
        "figures.yaml",
        "tiling:\n  figure_snapshot: 0\npotential:\n  figures:\n    fig09_h_max: 3.0\n"
        "rheology:\n  pdf_phi: [0.8]\n  pdf_phi_fallback: error\n",
    )
    jobs = scheduled(tiny, figures)
    # the figures whose choices changed, and the list of the snapshots they draw (figure_runs)
    assert {rule for rule, _ in jobs} == {
        "figure_force_tiling",
        "figure_potential",
        "figure_shear_rate_pdf",
        "figure_runs",
    }
    resources = _edit(
        tiny,
        "resources.yaml",
        "simulate:\n  mem_mb: 3000\n  runtime_minutes: 90\ntiling:\n  mem_mb: 3000\n"
        "potential:\n  runtime_minutes: 30\n",
    )
    assert scheduled(tiny, resources) == set()
    # run control: flags of simulate, but they change no output (workflow/scripts/_common.py)
    control = _edit(tiny, "control.yaml", "simulate:\n  checkpoint_minutes: 7\n  max_wall_minutes: 45\n")
    assert scheduled(tiny, control) == set()


@pytest.mark.workflow
@pytest.mark.slow
def test_a_new_md_density_or_temperature_schedules_its_runs_and_dependants_only(tiny):
    """The md grid is rule md's, not the input lammps_input writes: a new density (N = 150) and a new
    temperature (0.8) schedule the new runs, md_state and claims, never lammps_input."""
    grid = "md:\n  n_particles: [200, 150]\n  temperatures: [0.4, 1.5, 0.8]\n"
    jobs = scheduled(tiny, _edit(tiny, "md_grid.yaml", grid))
    compute = {(rule, out) for rule, out in jobs if rule in COMPUTE}
    assert {rule for rule, _ in compute} == {"md", "md_state", "claims"}
    key = "results/md/phi0.8_sigma5"
    new = {f"rho{n / 900:g}_T{t:g}" for n in (200, 150) for t in (0.4, 1.5, 0.8)} - {
        f"rho{200 / 900:g}_T{t:g}" for t in (0.4, 1.5)
    }
    runs = {f"{key}/seed{seed}/{run}.nc" for seed in (1, 3) for run in new}  # the smoke sweep's seeds
    assert {out for rule, out in compute if rule == "md"} == runs


@pytest.mark.workflow
@pytest.mark.parametrize(
    "text, key",
    [
        ("simulate:\n  kn_per_sigmaa: 250.0\n", "kn_per_sigmaa"),
        ("potential:\n  fit:\n    h_mni: 1.0\n", "h_mni"),
        ("tilling:\n  figure_snapshot: 0\n", "tilling"),
    ],
)
def test_an_unknown_key_is_refused_before_any_job(tmp_path, text, key):
    wd = copy_workflow(tmp_path)
    (wd / "bad.yaml").write_text(text)
    result = snakemake(wd, "--cores", "1", "--configfile", "sweeps/smoke.yaml", "bad.yaml")
    assert result.returncode != 0
    assert key in result.stdout + result.stderr
    assert not (wd / "results").exists(), "a job ran before the config was refused"
