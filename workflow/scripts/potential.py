"""Rule `potential`: g*(h), V*(h), the LJ + Gaussian fit and its Fourier analysis of one state point at
every l_bin, from its strain segments' counts (potential-run), and its coarse.nc files."""

from _common import logged, run_stage, stage_args

with logged(snakemake):
    run_stage(
        [
            "potential-run", *snakemake.input.segments,
            "--l-bin", *snakemake.params.l_bins,
            *stage_args("coarse_grain", snakemake.params.coarse),
            *stage_args("potential", snakemake.params.stage),
            "--out", *snakemake.output.potentials,
            "--out-coarse", *snakemake.output.coarse,
        ]
    )  # fmt: skip
