"""Rule `figure_force_tiling`: Fig. 4, one snapshot's force network beside its force tiling."""

from _common import logged

from forcespace.plotstyle import save
from forcespace.simulate.dataset import read_sim
from forcespace.tiling.dataset import read_tiles
from forcespace.tiling.plot import figure_force_tiling

with logged(snakemake):
    fig = figure_force_tiling(
        read_sim(snakemake.input.sim), read_tiles(snakemake.input.tiles),
        snapshot=snakemake.params.snapshot, requested=snakemake.params.requested,
    )  # fmt: skip
    for path in save(fig, list(snakemake.output)):
        print(f"figure_force_tiling: wrote {path}")
