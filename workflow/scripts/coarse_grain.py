"""Rule `coarse_grain`: one state point at one l_bin."""

from _common import logged, run_stage

with logged(snakemake):
    run_stage(
        [
            "coarse-grain", snakemake.input.tiles,
            "--l-bin", snakemake.params.l_bin,
            "--seed", snakemake.params.seed,
            "--out", snakemake.output[0],
        ]
    )  # fmt: skip
