"""Rule `clusters_segment`: N_c(s) of particle centres and height vertices for the snapshots of one
strain segment of a state point (their MST lengths, which the run's `clusters` job joins)."""

from _common import logged, run_stage, stage_args

with logged(snakemake):
    run_stage(
        [
            "clusters", snakemake.input.sim, snakemake.input.tiles,
            *stage_args("clusters", snakemake.params.stage),
            "--out", snakemake.output[0],
        ]
    )  # fmt: skip
