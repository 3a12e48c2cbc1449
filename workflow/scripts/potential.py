"""Rule `potential`: g*(h), V*(h), the LJ + Gaussian fit and its Fourier analysis for one state point."""

from _common import logged, run_stage, stage_args

with logged(snakemake):
    run_stage(
        [
            "potential", snakemake.input.coarse,
            "--tiles", snakemake.input.tiles,
            *stage_args("potential", snakemake.params.stage),
            "--out", snakemake.output[0],
        ]
    )  # fmt: skip
