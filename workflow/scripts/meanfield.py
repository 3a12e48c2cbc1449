"""Rule `meanfield`: mean-field fit, thickening exponents, DST verdicts and state-diagram lines."""

from _common import logged, run_stage

rh = snakemake.params.rheology
argv = [
    "meanfield", snakemake.input.flowcurve,
    "--thickening-sigma-min", rh["thickening_sigma_min"],
    "--thickening-sigma-max", rh["thickening_sigma_max"],
    "--thickening-mode", rh["thickening_mode"],
    "--dst-sigmas", rh["dst_sigmas"],
    "--error-scaling", rh["fit_error_scaling"],
    "--on-failure", rh["fit_on_failure"],
    "--paper-sigma-star", rh["paper_sigma_star"],
    "--paper-alpha-0", rh["paper_alpha_0"],
    "--paper-alpha-mu", rh["paper_alpha_mu"],
    "--out", snakemake.output[0],
]  # fmt: skip
with logged(snakemake):
    run_stage(argv)
