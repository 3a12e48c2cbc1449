"""Rule `flowcurve`: time averages with block errors of every run, into flowcurve.nc."""

from _common import logged, run_stage

rh = snakemake.params.rheology
argv = [
    "flowcurve", *snakemake.input.sims,
    "--transient-strain", rh["transient_strain"],
    "--min-blocks", rh["min_blocks"],
    "--block-tau-factor", rh["block_tau_factor"],
    "--weighting", rh["weighting"],
    "--out", snakemake.output[0],
]  # fmt: skip
with logged(snakemake):
    run_stage(argv)
