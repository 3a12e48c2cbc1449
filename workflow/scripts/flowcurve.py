"""Rule `flowcurve`: time averages with block errors of every run, into flowcurve.nc."""

from _common import logged, run_stage, stage_args

argv = ["flowcurve", *snakemake.input.sims, *stage_args("flowcurve", snakemake.params.stage)]
with logged(snakemake):
    run_stage([*argv, "--out", snakemake.output[0]])
