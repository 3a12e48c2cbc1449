"""Rule `figure_clusters_real`: Fig. 6, N_c(s) of the particle centres for two phi."""

from _common import logged

from forcespace.clusters.plot import plot_clusters_real

with logged(snakemake):
    for path in plot_clusters_real(list(snakemake.input), list(snakemake.output), snakemake.params.phis):
        print(f"figure_clusters_real: wrote {path}")
