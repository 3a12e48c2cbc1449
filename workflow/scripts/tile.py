"""Rule `tile`: force tilings of every snapshot of one strain segment of a state point."""

from _common import logged, run_stage, stage_args

with logged(snakemake):
    run_stage(
        [
            "tile",
            snakemake.input[0],
            *stage_args("tile", snakemake.params.stage),
            "--out",
            snakemake.output[0],
        ]
    )
