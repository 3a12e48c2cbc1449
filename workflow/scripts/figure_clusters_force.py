"""Rule `figure_clusters_force`: Fig. 7, N_c(s*) and dN_c/ds* of the height vertices, four panels."""

from _common import logged

from forcespace.clusters.plot import plot_clusters_force
from forcespace.potential.plot import jammed_states
from forcespace.rheology.dataset import read_flowcurve

with logged(snakemake):
    jammed = jammed_states(read_flowcurve(snakemake.input.flowcurve))
    clusters = list(snakemake.input.clusters)
    for path in plot_clusters_force(clusters, list(snakemake.output), snakemake.params.phis, jammed):
        print(f"figure_clusters_force: wrote {path}")
