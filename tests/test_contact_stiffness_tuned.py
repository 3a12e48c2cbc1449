"""The tuned contact stiffness and the step-up start (docs/contact_model.md
"The tuned rule"). Runs are sized by strain and N, never by wall time."""

import io
import json

import numpy as np
import pytest
import xarray as xr

from forcespace.cli import main
from forcespace.simulate.dataset import read_sim
from forcespace.simulate.params import ModelParameters, RunParameters
from forcespace.simulate.run import simulate
from tests.support.workflow import copy_workflow, snakemake

TARGET = 0.03  # a, the paper's bound and the default target


def _tuned(phi, sigma, model=None, **run):
    model = ModelParameters(contact_stiffness="tuned", overlap_target=TARGET, **(model or {}))
    kw = {"n": 100, "strain": 2.0, "transient_strain": 1.0, "seed": 1} | run
    return RunParameters(phi=phi, sigma=sigma, model=model, **kw)


#: (phi, sigma, seeds, lowest median): the seed ensemble of the rule's test. The production's largest overlap
#: over the target varies from seed to seed, at N = 100, from 0.28 to 1.56 at (0.76, 1) and from 0.26 to 1.16
#: at (0.78, 5) (40 seeds each, median 0.68 at both; docs/contact_model.md "The tuned rule",
#: benchmarks/tuned_rule.py), so one seed proves little. The test takes the median over the seeds that flow to
#: the end (at (0.78, 5) about one run in five jams first) and counts the runs above the target. Resampling
#: the 40 measured seeds, a random set of this size has its median below `lowest` in 0.3 % (0.76, 1) and 0.5 %
#: (0.78, 5) of draws, above 1.0 in 0.3 % and 0.1 %, fewer than 3 runs that flow in 2.4 % at (0.78, 5), and
#: more than a third of its runs above the target in about 2 % at (0.76, 1). The band sits below the
#: first asked [0.6, 1.0] because a third of the seeds end below 0.6 (transients whose largest overlaps the
#: production does not meet again): a 9-seed median falls below 0.6 in 17 % of draws. Seeds 1-9 gave 0.65 at
#: (0.76, 1), seeds 1-6 0.59 at (0.78, 5) (seed 4 jams), with the former default step (implicit,
#: disp_max 5e-3).
ENSEMBLE = [(0.76, 1.0, range(1, 10), 0.45), (0.78, 5.0, range(1, 7), 0.5)]


@pytest.mark.parametrize("phi, sigma, seeds, lowest", ENSEMBLE)
def test_tuned_rule_brings_the_production_largest_overlap_to_the_target(phi, sigma, seeds, lowest):
    """From kn = 200 sigma (largest overlaps near 0.01 a) the rule adapts kn in the transient and
    freezes it. Over a small seed ensemble the median production largest overlap lands in
    [lowest, 1.0] x target, which the starting kn misses by a factor of about 3, and at most a third
    of the runs end above the target (the rule promises one in ten). With the bound
    replaced by the block maxima's mean (z = 0: LF_DEM's aim, the typical largest overlap; run by
    patching stiffness.gumbel_bound) seeds 1-9 at (0.76, 1) gave a median of 1.23 x target and 7 of 9
    above it: the test fails."""
    ratios, above = [], 0
    for seed in seeds:
        ds = simulate(_tuned(phi, sigma, seed=seed), progress=io.StringIO())
        a = ds.attrs
        strain, kn = ds["strain"].values, ds["kn"].values
        assert np.all(kn[strain < 0.2 - 1e-12] == 200 * sigma) and a["kn_initial"] == 200 * sigma
        if a["stop_reason"] != "strain":  # jammed: no production to judge
            continue
        production = strain >= 1.0 - 1e-12
        assert np.all(kn[production] == a["kn"]), "kn is frozen for the production strain"
        assert a["kt"] == 0.5 * a["kn"]
        largest = float(ds["max_overlap"].values[production].max())
        assert largest == a["production_max_overlap"]
        assert a["production_mean_overlap"] == pytest.approx(ds["mean_overlap"].values[production].mean())
        assert a["overlap_above_target"] == int(largest > 1.2 * TARGET)
        ratios.append(largest / TARGET)
        above += largest > TARGET
    assert len(ratios) >= 3, ratios
    assert lowest <= np.median(ratios) <= 1.0, ratios
    assert above <= len(ratios) // 3, ratios


def test_block_maxima_are_taken_over_strain_blocks_whatever_the_sample_interval():
    """The estimate's values are the largest q of each 0.01-strain block: samples every 0.005 give
    the same block maxima as their pairwise maxima, and the bound is monotone in the spread."""
    from forcespace.simulate.stiffness import block_maxima, gumbel_bound

    rng = np.random.default_rng(3)
    fine = np.round(0.4 + 0.005 * np.arange(120), 10)
    q = rng.gumbel(1.0, 0.2, len(fine))
    assert np.array_equal(block_maxima(fine, q), q.reshape(-1, 2).max(axis=1))
    coarse = fine[::2]
    assert np.array_equal(block_maxima(coarse, q[::2]), q[::2])
    x = rng.gumbel(1.0, 0.2, 60)
    assert x.max() < gumbel_bound(x, 100) < gumbel_bound(1 + 2 * (x - 1), 100)
    assert gumbel_bound(x, 200) > gumbel_bound(x, 100)


def test_resumed_tuned_run_keeps_kn_and_equals_an_uninterrupted_run(tmp_path):
    """A checkpoint taken while kn adapts: the resumed run continues from the checkpoint's kn and
    ends equal, value for value, to an uninterrupted run."""

    def params(**kw):
        run = {"strain": 0.4, "transient_strain": 0.2, "sample_interval": 0.005} | kw
        return _tuned(0.76, 1.0, model={"kn_start_strain": 0.02}, **run)

    ref = simulate(params(), progress=io.StringIO())
    ckpt = tmp_path / "c.nc"
    simulate(params(checkpoint_minutes=1e-9), checkpoint=ckpt, stop_after_steps=20, progress=io.StringIO())
    with xr.open_dataset(ckpt) as c:
        at, kn_at = float(c.attrs["ckpt_strain"]), float(c.attrs["ckpt_kn"])
    assert 0.02 < at < 0.2 and kn_at != 200.0, "the checkpoint lies inside the adaptation"
    log = io.StringIO()
    resumed = simulate(params(), checkpoint=ckpt, resume=True, progress=log)
    assert "resuming" in log.getvalue()
    after = ref["strain"].values > at
    assert ref["kn"].values[after][0] != 200.0
    for name in ref.data_vars:
        assert np.array_equal(ref[name].values, resumed[name].values), name
    for key in ("kn", "kt", "production_max_overlap", "production_mean_overlap", "overlap_above_target"):
        assert ref.attrs[key] == resumed.attrs[key], key


@pytest.mark.parametrize("target", ["0", "-0.01", "0.1", "0.2"])
def test_bad_overlap_target_is_refused_naming_the_key(tmp_path, capsys, target):
    """A target <= 0 or >= max_overlap (0.1 a) is refused before any output is written."""
    out = tmp_path / "sim.nc"
    args = ["simulate", "--n", "100", "--phi", "0.76", "--sigma", "1", "--strain", "0.1"]
    args += ["--contact-stiffness", "tuned", "--overlap-target", target, "--out", str(out)]
    args += ["--checkpoint", str(tmp_path / "c.nc")]
    assert main(args) == 2
    assert "overlap_target" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_bad_overlap_target_in_the_config_is_refused_by_the_workflow(tmp_path):
    """The workflow refuses the config before any job runs, naming the key."""
    wd = copy_workflow(tmp_path)
    for value in (0.0, 0.1):
        (wd / "bad.yaml").write_text(
            f"simulate: {{contact_stiffness: tuned, overlap_target: {value}, max_overlap: 0.1}}\n"
        )
        proc = snakemake(wd, "--dry-run", "--configfile", "bad.yaml", timeout=300)
        assert proc.returncode != 0
        assert "overlap_target" in proc.stdout + proc.stderr
    assert not (wd / "results").exists()


STEP_UP = """simulate:
  phi: [0.76]
  sigma: [0.5, 1, 2]
  n_particles: 64
  strain: 0.1
  transient_strain: 0.0
  sample_interval: 0.01
  snapshot_interval: 0.05
  start: step_up
md:
  potentials: [{phi: 0.76, sigma: 1}]
"""


def simulate_command(wd, run):
    """The simulate command of a run's first segment (the joined run's `command` is the join's)."""
    return json.loads(read_sim(wd / run.replace("results/sim/", "results/sim/seg0/")).attrs["command"])


def test_step_up_chain_starts_each_stress_from_the_final_state_of_the_one_below(tmp_path):
    """A tiny step-up sweep: sigma_k starts from the end state of sigma_(k-1)'s first segment at the
    same phi (recorded --initial and initial_file; in one segment, its first positions are the final
    snapshot's of sigma_(k-1)), the lowest stress from the random configuration."""
    wd = copy_workflow(tmp_path)
    (wd / "step_up.yaml").write_text(STEP_UP)
    sims = [f"results/sim/phi0.76_sigma{s}.nc" for s in ("0.5", "1", "2")]
    proc = snakemake(wd, *sims, "--cores", "1", "--configfile", "step_up.yaml", timeout=900)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    runs = [read_sim(wd / path) for path in sims]
    assert "initial_file" not in runs[0].attrs and "--initial" not in simulate_command(wd, sims[0])
    for lower, path, run in zip(sims[:-1], sims[1:], runs[1:], strict=True):
        command = simulate_command(wd, path)
        start = lower.replace("results/sim/", "results/sim/seg0/").replace(".nc", ".end.nc")
        assert command[command.index("--initial") + 1] == start, path
        assert run.attrs["initial_file"] == start and run.attrs["initial_kind"] == "end_state"
        below = runs[sims.index(lower)]
        assert float(run["snapshot_strain"].values[0]) == 0.0
        assert np.array_equal(run["position"].values[0], below["position"].values[-1]), path
        assert float(run["lees_edwards_shift"].values[0]) == float(below["lees_edwards_shift"].values[-1])
        assert not np.array_equal(run["position"].values[0], runs[0]["position"].values[0])


def test_a_tuned_step_up_run_starts_from_the_lower_runs_kn_scaled_with_the_stress(tmp_path):
    """With the tuned rule, sigma_k's kn starts at sigma_(k-1)'s frozen kn times sigma_k/sigma_(k-1)
    (recorded kn_initial and its one --kn-per-sigma), not at kn_per_sigma sigma_k, which a run that jams
    before the adaptation starts would keep; the lowest stress starts from kn_per_sigma."""
    wd = copy_workflow(tmp_path)
    chain = STEP_UP.replace("sigma: [0.5, 1, 2]", "sigma: [1, 2]").replace("strain: 0.1", "strain: 0.3")
    chain = chain.replace("transient_strain: 0.0", "transient_strain: 0.25")
    (wd / "tuned.yaml").write_text(
        chain.replace("  start: step_up\n", "  start: step_up\n  contact_stiffness: tuned\n")
    )
    sims = [f"results/sim/phi0.76_sigma{s}.nc" for s in ("1", "2")]
    proc = snakemake(wd, *sims, "--cores", "1", "--configfile", "tuned.yaml", timeout=900)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    low, high = (read_sim(wd / path) for path in sims)
    kn_per_sigma = json.loads(low.attrs["parameters"])["model"]["kn_per_sigma"]
    assert float(low.attrs["kn_initial"]) == kn_per_sigma * 1.0
    frozen = float(low.attrs["kn"])
    assert abs(frozen / kn_per_sigma - 1) > 0.05  # the rule moved kn, so the test can tell the two starts
    assert float(high.attrs["kn_initial"]) == pytest.approx(2.0 * frozen, rel=1e-12)
    command = simulate_command(wd, sims[1])
    assert command.count("--kn-per-sigma") == 1  # one flag per parameter: no "last one wins"
    assert float(command[command.index("--kn-per-sigma") + 1]) == pytest.approx(frozen)
