"""Rule `clusters`: a run's clusters.nc from its strain segments' MST lengths (join-clusters)."""

from _common import logged, run_stage

with logged(snakemake):
    run_stage(["join-clusters", *snakemake.input, "--out", snakemake.output[0]])
