"""Rule `meanfield`: mean-field fit, thickening exponents, DST verdicts and state-diagram lines."""

from _common import logged, run_stage, stage_args

argv = ["meanfield", snakemake.input.flowcurve, *stage_args("meanfield", snakemake.params.stage)]
with logged(snakemake):
    run_stage([*argv, "--out", snakemake.output[0]])
