"""Rule `shear_rate_pdf`: strain-rate PDFs, skewness and excess kurtosis of every run."""

from _common import logged, run_stage, stage_args

argv = ["shear-rate-pdf", *snakemake.input.sims, *stage_args("shear_rate_pdf", snakemake.params.stage)]
with logged(snakemake):
    run_stage([*argv, "--out", snakemake.output[0]])
