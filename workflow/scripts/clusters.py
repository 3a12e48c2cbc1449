"""Rule `clusters`: N_c(s) of particle centres and height vertices for one state point."""

from _common import logged, run_stage

c = snakemake.params.clusters
with logged(snakemake):
    run_stage(
        [
            "clusters", snakemake.input.sim, snakemake.input.tiles,
            "--s-real", c["s_real"]["min"], c["s_real"]["max"], c["s_real"]["count"],
            "--s-force", c["s_force"]["min"], c["s_force"]["max"], c["s_force"]["count"],
            "--smoothing-real", c["smoothing_real"],
            "--smoothing-force", c["smoothing_force"],
            "--out", snakemake.output[0],
        ]
    )  # fmt: skip
