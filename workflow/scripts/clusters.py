"""Rule `clusters`: N_c(s) of particle centres and height vertices for one state point."""

from _common import logged, run_stage, stage_args

with logged(snakemake):
    run_stage(
        [
            "clusters", snakemake.input.sim, snakemake.input.tiles,
            *stage_args("clusters", snakemake.params.stage),
            "--out", snakemake.output[0],
        ]
    )  # fmt: skip
