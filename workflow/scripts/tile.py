"""Rule `tile`: force tilings of every snapshot of one state point."""

from _common import logged, run_stage

tiling = snakemake.params.tiling
# run_stage prints the argv joined: pass strings
with logged(snakemake):
    run_stage(
        [str(a) for a in [
            "tile", snakemake.input[0],
            "--max-unplaced-force-fraction", tiling["max_unplaced_force_fraction"],
            "--out", snakemake.output[0],
        ]]
    )  # fmt: skip
