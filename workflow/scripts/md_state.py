"""Rule `md_state`: order parameters and cluster-state labels of one potential's MD runs."""

from _common import logged, run_stage, stage_args

with logged(snakemake):
    run_stage(
        [
            "md-state", *snakemake.input.runs,
            "--slow-anneal", *snakemake.input.slow,
            "--boundaries", *[f"{folder}/boundary.nc" for folder in snakemake.input.bisections],
            "--out", snakemake.output[0],
            *stage_args("md_state", snakemake.params.stage),
        ]
    )  # fmt: skip
