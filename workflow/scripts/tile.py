"""Rule `tile`: force tilings of every snapshot of one state point."""

from _common import logged, run_stage

tiling = snakemake.params.tiling
with logged(snakemake):
    run_stage(
        [
            "tile", snakemake.input[0],
            "--max-unplaced-force-fraction", tiling["max_unplaced_force_fraction"],
            "--out", snakemake.output[0],
        ]
    )  # fmt: skip
