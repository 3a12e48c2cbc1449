# Shared helpers: the (phi, sigma) grid, file names, the list of final targets, and the per-job
# params of every stage (workflow/scripts/_common.py: the one table from config key to flag).
import itertools
import os
import sys

# beside this file, wherever the including Snakefile lives (a test includes the rules from elsewhere)
sys.path.insert(0, os.path.join(str(workflow.current_basedir), "..", "scripts"))
from _common import check_config, stage_params

from forcespace.simulate.dataset import rerun_blocker, segment_ends

# every config key is a stage's flag or a grid, resource or figure key: an unknown one stops here
check_config(config)


def fmt(x):
    """Number as it appears in file names: 0.78 -> '0.78', 2.0 -> '2'."""
    return f"{float(x):g}"


SIM = config["simulate"]
STATES = [
    (fmt(phi), fmt(sigma)) for phi, sigma in itertools.product(SIM["phi"], SIM["sigma"])
]
STATE_KEYS = [f"phi{phi}_sigma{sigma}" for phi, sigma in STATES]


wildcard_constraints:
    phi=r"[0-9.]+",
    sigma=r"[0-9.e+-]+",


def lower_stress_runs(wildcards):
    """start step_up: the end states of the first segments (strain segment_strain) of the runs at
    the same phi (and seed) and every lower stress of the grid; the highest of them that flowed in
    it starts this run. A dependency on segment 0 only: the stresses of a phi start in order, and a
    raised strain, which moves no first segment, moves no start. start random: none."""
    if SIM["start"] != "step_up":
        return []
    below = sorted(s for s in SIM["sigma"] if float(s) < float(wildcards.sigma))
    return [f"results/sim/seg0/phi{wildcards.phi}_sigma{fmt(s)}.end.nc" for s in below]


# strain segments (docs/design.md "Strain segments"): the end strain of each segment of a run
SEGMENT_ENDS = segment_ends(SIM["strain"], SIM["segment_strain"])
# each segment is a job: a strain far beyond the segment length would be a DAG of countless jobs
if len(SEGMENT_ENDS) > 1000:
    raise ValueError(
        f"config simulate.strain = {SIM['strain']} is {len(SEGMENT_ENDS)} segments of "
        f"simulate.segment_strain = {SIM['segment_strain']} per run (one job each): raise segment_strain"
    )
# a segment that would rerun or run from an end state the store kept reduced fails in its job, and
# Snakemake then deletes the stored segments it would have replaced: refuse it here, by name
for _key in STATE_KEYS:
    _blocker = rerun_blocker("results", _key, SEGMENT_ENDS)
    if _blocker:
        raise ValueError(
            f"config simulate.strain = {SIM['strain']}, segment_strain = "
            f"{SIM['segment_strain']}: {_blocker}"
        )
# the outputs of a simulate job, one segment: its own samples and snapshots (kind "nc") and its
# end state ("end.nc")
SEGMENT = "results/sim/seg{k}/phi{phi}_sigma{sigma}.{kind}"


def near_jamming(phi, sigma):
    """Whether the state point (file-name numbers) is one of simulate.near_jamming's states."""
    return any(
        (fmt(state["phi"]), fmt(state["sigma"])) == (phi, sigma)
        for state in SIM["near_jamming"]["states"]
    )


def segment_params(wildcards):
    """simulate's params of the run's segments, without the run's total strain, which changes no
    segment's output (each stops at its own end, a rerun trigger of its own): raising the strain
    reruns no segment. A tuned stiffness adapts in the transient towards the production, the run's
    own unless overlap_production_strain fixes it: only then does the strain stay. A state near
    jamming takes its own step bound (simulate.near_jamming).
    """
    stage = stage_params(config, "simulate")
    if (
        SIM["contact_stiffness"] != "tuned"
        or SIM["overlap_production_strain"] is not None
    ):
        del stage["strain"]
    near = SIM["near_jamming"]
    if near["tau_fraction"] is not None and near_jamming(
        wildcards.phi, wildcards.sigma
    ):
        stage["tau_fraction"] = near["tau_fraction"]
    # unset, they are no trigger: the segments made before the keys existed stay
    for key in ("overlap_production_strain", "tau_fraction"):
        if stage[key] is None:
            del stage[key]
    return stage


def segment_input(wildcards):
    """Segment k > 0: segment k-1's end state. The step-up start (lower_stress_runs) at every k: it
    sets the run's parameters (N, phi, a tuned kn), which each segment checks against its end state;
    it is the lower stresses' segment 0, so segment k waits for no more of their runs.
    """
    k = int(wildcards.segment)
    inputs = {"lower": lower_stress_runs(wildcards)}
    if k:
        inputs["previous"] = SEGMENT.format(k=k - 1, **wildcards, kind="end.nc")
    return inputs


def run_segments(wildcards):
    """Every segment file of a run, in order (what join_segments joins)."""
    return [
        SEGMENT.format(k=k, **wildcards, kind="nc") for k in range(len(SEGMENT_ENDS))
    ]


def run_segment_files(stage):
    """Input function: the per-segment files of a stage (tiles, clusters, coarse) of a run, in order
    (what the run's job joins: docs/design.md "A growing run")."""

    def files(wildcards):
        key = f"phi{wildcards.phi}_sigma{wildcards.sigma}"
        return [f"results/{stage}/seg{k}/{key}.nc" for k in range(len(SEGMENT_ENDS))]

    return files


def segment_costs(wildcards):
    """The benchmark files of a run's segments, which join_segments sums."""
    key = f"phi{wildcards.phi}_sigma{wildcards.sigma}"
    return [
        f"results/benchmarks/simulate/seg{k}/{key}.tsv"
        for k in range(len(SEGMENT_ENDS))
    ]


def figure(stem):
    return [f"results/figures/{stem}.png", f"results/figures/{stem}.pdf"]


# stage families append their final outputs here
TARGETS = []


def all_targets():
    return TARGETS
