# Stress-controlled 2D suspension simulations, one per (phi, sigma) state point, each made in strain
# segments of simulate.segment_strain (docs/design.md "Strain segments"): segment k continues from
# segment k-1's kept end state, so raising simulate.strain adds segments to the finished runs; the
# run's sim.nc, which every later stage reads, is its segments joined.
from forcespace.simulate.simfile import segment_ends

if SIM["contact_stiffness"] == "tuned" and SIM["overlap_target"] >= SIM["max_overlap"]:
    raise ValueError(
        f"config simulate.overlap_target = {SIM['overlap_target']} must lie below "
        f"simulate.max_overlap = {SIM['max_overlap']} (a): the overlap guard stops a run first"
    )

SEGMENT_ENDS = segment_ends(SIM["strain"], SIM["segment_strain"])
SEGMENT = "results/sim/seg{k}/phi{phi}_sigma{sigma}"


def segment_params():
    """simulate's params without the run's total strain, which changes no segment's output (each
    stops at its own end, a rerun trigger of its own): raising the strain reruns no segment. A tuned
    stiffness adapts in the transient towards the whole production, so there it stays.
    """
    stage = stage_params(config, "simulate")
    if SIM["contact_stiffness"] != "tuned":
        del stage["strain"]
    return stage


def segment_input(wildcards):
    """Segment k > 0: segment k-1's end state. The step-up start (lower_stress_runs) at every k: it
    sets the run's parameters (N, phi, a tuned kn), which each segment checks against its end state.
    """
    k = int(wildcards.segment)
    inputs = {"lower": lower_stress_runs(wildcards)}
    if k:
        inputs["previous"] = SEGMENT.format(k=k - 1, **wildcards) + ".end.nc"
    return inputs


rule simulate:
    input:
        unpack(segment_input),
    output:
        segment="results/sim/seg{segment}/phi{phi}_sigma{sigma}.nc",
        end="results/sim/seg{segment}/phi{phi}_sigma{sigma}.end.nc",
    log:
        "results/logs/simulate/seg{segment}/phi{phi}_sigma{sigma}.log",
    benchmark:
        "results/benchmarks/simulate/seg{segment}/phi{phi}_sigma{sigma}.tsv"
    wildcard_constraints:
        segment=r"\d+",
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=SIM["mem_mb"],
        runtime=SIM["runtime_minutes"],
    params:
        stage=segment_params(),
        # the segment's end strain: its rerun trigger (a last segment that grows reruns, from k-1)
        segment_end=lambda wildcards: SEGMENT_ENDS[int(wildcards.segment)],
        start=SIM["start"],
        # one at a time per run (its segments run in order): survives a kill, not a declared output
        checkpoint="results/checkpoints/phi{phi}_sigma{sigma}.ckpt.nc",
    script:
        "../scripts/simulate.py"


rule join_segments:
    input:
        segments=expand(SEGMENT + ".nc", k=range(len(SEGMENT_ENDS)), allow_missing=True),
    output:
        sim="results/sim/phi{phi}_sigma{sigma}.nc",
        # the run's cost, the sum of its segments' (what results/benchmarks/simulate/ held per run)
        cost="results/benchmarks/simulate/phi{phi}_sigma{sigma}.tsv",
    log:
        "results/logs/simulate/phi{phi}_sigma{sigma}.log",
    localrule: True
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=SIM["mem_mb"],
        runtime=10,
    params:
        costs=lambda wildcards: [
            f"results/benchmarks/simulate/seg{k}/phi{wildcards.phi}_sigma{wildcards.sigma}.tsv"
            for k in range(len(SEGMENT_ENDS))
        ],
    script:
        "../scripts/join_segments.py"


TARGETS.extend(f"results/sim/{key}.nc" for key in STATE_KEYS)
