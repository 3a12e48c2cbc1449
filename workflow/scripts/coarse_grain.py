"""Rule `coarse_grain`: one strain segment of a state point at every l_bin, coarse-grained and
counted for g*(h) with the potential stage's bins and null model (coarse-segment)."""

from _common import logged, run_stage, stage_args

g = snakemake.params.g_counts
with logged(snakemake):
    run_stage(
        [
            "coarse-segment", snakemake.input.tiles,
            "--l-bin", *snakemake.params.l_bins,
            *stage_args("coarse_grain", snakemake.params.stage),
            "--dh", g["dh"], "--h-max", g["h_max"],
            "--null-seed", g["null_seed"], "--null-realizations", g["null_realizations"],
            "--out", snakemake.output[0],
        ]
    )  # fmt: skip
