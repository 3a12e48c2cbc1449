# Rheology: flow curves from all state points.


rule flowcurve:
    input:
        sims=expand("results/sim/{key}.nc", key=STATE_KEYS),
    output:
        "results/rheology/flowcurve.nc",
    log:
        "results/logs/flowcurve.log",
    params:
        rheology=config["rheology"],
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../../envs/forcespace.yaml"
    script:
        "../scripts/flowcurve.py"


rule figure_flow_curve:
    input:
        flowcurve="results/rheology/flowcurve.nc",
    output:
        report(
            figure("fig01_flow_curve"),
            caption="../report/fig01_flow_curve.rst",
            category="Rheology",
        ),
    log:
        "results/logs/figures/fig01_flow_curve.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../../envs/forcespace.yaml"
    script:
        "../scripts/figure_flow_curve.py"


TARGETS.extend(["results/rheology/flowcurve.nc", *figure("fig01_flow_curve")])
