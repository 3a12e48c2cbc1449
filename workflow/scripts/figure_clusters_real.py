"""Rule `figure_clusters_real`: Fig. 6, N_c(s) of the particle centres for two phi."""

from _common import logged

from forcespace.clusters.dataset import read_clusters
from forcespace.clusters.plot import figure_clusters_real
from forcespace.plotstyle import save

with logged(snakemake):
    fig = figure_clusters_real([read_clusters(p) for p in snakemake.input], snakemake.params.phis)
    for path in save(fig, list(snakemake.output)):
        print(f"figure_clusters_real: wrote {path}")
