# Stress-controlled 2D suspension simulations, one per (phi, sigma) state point.


rule simulate:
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
        sim=SIM,
        checkpoint="results/checkpoints/phi{phi}_sigma{sigma}.ckpt.nc",
    script:
        "../scripts/simulate.py"


TARGETS.extend(f"results/sim/{key}.nc" for key in STATE_KEYS)
