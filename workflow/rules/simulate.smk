# Stress-controlled 2D suspension simulations, one per (phi, sigma) state point, each made in strain
# segments of simulate.segment_strain (docs/design.md "Strain segments"): segment k continues from
# segment k-1's kept end state, so raising simulate.strain adds segments to the finished runs; the
# run's sim.nc, which every later stage reads, is its segments joined.
from forcespace.simulate.params import check_overlap_guard

# the simulator's own guard, before any job runs
check_overlap_guard(
    SIM["contact_stiffness"],
    SIM["overlap_target"],
    SIM["max_overlap"],
    where="config simulate.",
)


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
        stage=segment_params,
        # the segment's end strain: its rerun trigger (a last segment that grows reruns, from k-1)
        segment_end=lambda wildcards: SEGMENT_ENDS[int(wildcards.segment)],
        start=SIM["start"],
        # one at a time per run (its segments run in order): survives a kill, not a declared output
        checkpoint="results/checkpoints/phi{phi}_sigma{sigma}.ckpt.nc",
    script:
        "../scripts/simulate.py"


rule join_segments:
    input:
        segments=run_segments,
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
        costs=segment_costs,
    script:
        "../scripts/join_segments.py"


TARGETS.extend(f"results/sim/{key}.nc" for key in STATE_KEYS)
