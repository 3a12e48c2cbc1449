"""Rule `figure_force_tiling`: Fig. 4, one snapshot's force network beside its force tiling."""

from _common import logged

from forcespace.tiling.plot import plot_force_tiling

with logged(snakemake):
    for path in plot_force_tiling(
        snakemake.input.sim, snakemake.input.tiles, list(snakemake.output),
        snapshot=snakemake.params.snapshot, requested=snakemake.params.requested,
    ):  # fmt: skip
        print(f"figure_force_tiling: wrote {path}")
