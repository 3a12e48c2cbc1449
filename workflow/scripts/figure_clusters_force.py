"""Rule `figure_clusters_force`: Fig. 7, N_c(s*) and dN_c/ds* of the height vertices, four panels."""

from _common import logged

from forcespace.clusters.plot import plot_clusters_force

with logged(snakemake):
    for path in plot_clusters_force(list(snakemake.input), list(snakemake.output), snakemake.params.phis):
        print(f"figure_clusters_force: wrote {path}")
