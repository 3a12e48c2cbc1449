"""Rule `shear_rate_pdf`: strain-rate PDFs, skewness and excess kurtosis of every run."""

from _common import logged, run_stage

rh = snakemake.params.rheology
argv = [
    "shear-rate-pdf", *snakemake.input.sims,
    "--transient-strain", rh["transient_strain"],
    "--bins", rh["pdf_bins"],
    "--range", rh["pdf_range"],
    "--bootstrap", rh["bootstrap_samples"],
    "--seed", rh["bootstrap_seed"],
    "--block-tau-factor", rh["block_tau_factor"],
    "--weighting", rh["pdf_weighting"],
    "--min-samples", rh["pdf_min_samples"],
    "--out", snakemake.output[0],
]  # fmt: skip
with logged(snakemake):
    run_stage(argv)
