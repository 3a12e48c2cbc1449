"""Rule `coarse_grain`: one state point at one l_bin."""

from _common import logged, run_stage, stage_args

with logged(snakemake):
    run_stage(
        [
            "coarse-grain", snakemake.input.tiles,
            "--l-bin", snakemake.params.l_bin,
            *stage_args("coarse_grain", snakemake.params.stage),
            "--out", snakemake.output[0],
        ]
    )  # fmt: skip
