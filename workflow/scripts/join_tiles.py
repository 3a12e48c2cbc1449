"""Rule `join_tiles`: a run's tiles.nc from its strain segments' (the figures' input)."""

from _common import logged, run_stage

with logged(snakemake):
    run_stage(["join-tiles", *snakemake.input, "--out", snakemake.output[0]])
