# Stress-controlled 2D suspension simulations, one per (phi, sigma) state point.


if SIM["contact_stiffness"] == "tuned" and SIM["overlap_target"] >= SIM["max_overlap"]:
    raise ValueError(
        f"config simulate.overlap_target = {SIM['overlap_target']} must lie below "
        f"simulate.max_overlap = {SIM['max_overlap']} (a): the overlap guard stops a run first"
    )


rule simulate:
    input:
        lower=lower_stress_runs,
    output:
        "results/sim/phi{phi}_sigma{sigma}.nc",
    log:
        "results/logs/simulate/phi{phi}_sigma{sigma}.log",
    benchmark:
        "results/benchmarks/simulate/phi{phi}_sigma{sigma}.tsv"
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=SIM["mem_mb"],
        runtime=SIM["runtime_minutes"],
    params:
        stage=stage_params(config, "simulate"),
        start=SIM["start"],
        checkpoint="results/checkpoints/phi{phi}_sigma{sigma}.ckpt.nc",
    script:
        "../scripts/simulate.py"


TARGETS.extend(f"results/sim/{key}.nc" for key in STATE_KEYS)
