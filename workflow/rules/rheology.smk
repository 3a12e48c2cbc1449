# Rheology (paper Sec. II A, B; Figs. 1-3): flow curves, the mean-field fit and flow-state diagram,
# strain-rate distributions. Every number comes from the simulations' time series.
from _common import figure_report  # each figure once in the report: its PNG


rule flowcurve:
    input:
        sims=expand("results/sim/{key}.nc", key=STATE_KEYS),
    output:
        "results/rheology/flowcurve.nc",
    log:
        "results/logs/flowcurve.log",
    benchmark:
        "results/benchmarks/flowcurve.tsv"
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        stage=stage_params(config, "flowcurve"),
    script:
        "../scripts/flowcurve.py"


rule meanfield:
    input:
        flowcurve="results/rheology/flowcurve.nc",
    output:
        "results/rheology/meanfield.nc",
    log:
        "results/logs/meanfield.log",
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        stage=stage_params(config, "meanfield"),
    script:
        "../scripts/meanfield.py"


rule shear_rate_pdf:
    input:
        sims=expand("results/sim/{key}.nc", key=STATE_KEYS),
    output:
        "results/rheology/shear_rate_pdf.nc",
    log:
        "results/logs/shear_rate_pdf.log",
    benchmark:
        "results/benchmarks/shear_rate_pdf.tsv"
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        stage=stage_params(config, "shear_rate_pdf"),
    script:
        "../scripts/shear_rate_pdf.py"


rule figure_flow_curve:
    input:
        flowcurve="results/rheology/flowcurve.nc",
        meanfield="results/rheology/meanfield.nc",
    output:
        figure_report(
            figure("fig01_flow_curve"),
            caption="../report/fig01_flow_curve.rst",
            category="Rheology",
        ),
    log:
        "results/logs/figures/fig01_flow_curve.log",
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    script:
        "../scripts/figure_flow_curve.py"


rule figure_state_diagram:
    input:
        meanfield="results/rheology/meanfield.nc",
    output:
        figure_report(
            figure("fig02_state_diagram"),
            caption="../report/fig02_state_diagram.rst",
            category="Rheology",
        ),
    log:
        "results/logs/figures/fig02_state_diagram.log",
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    script:
        "../scripts/figure_state_diagram.py"


rule figure_shear_rate_pdf:
    input:
        pdf="results/rheology/shear_rate_pdf.nc",
    output:
        figure_report(
            figure("fig03_shear_rate_pdf"),
            caption="../report/fig03_shear_rate_pdf.rst",
            category="Rheology",
        ),
    log:
        "results/logs/figures/fig03_shear_rate_pdf.log",
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        pdf_phi=config["rheology"]["pdf_phi"],
        pdf_phi_fallback=config["rheology"]["pdf_phi_fallback"],
    script:
        "../scripts/figure_shear_rate_pdf.py"


TARGETS.extend(
    [
        "results/rheology/flowcurve.nc",
        "results/rheology/meanfield.nc",
        "results/rheology/shear_rate_pdf.nc",
        *figure("fig01_flow_curve"),
        *figure("fig02_state_diagram"),
        *figure("fig03_shear_rate_pdf"),
    ]
)
