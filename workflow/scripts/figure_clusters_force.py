"""Rule `figure_clusters_force`: Fig. 7, N_c(s*) and dN_c/ds* of the height vertices, four panels."""

from _common import logged

from forcespace.clusters.dataset import read_clusters
from forcespace.clusters.plot import figure_clusters_force
from forcespace.plotstyle import save
from forcespace.potential.plot import jammed_states
from forcespace.rheology.dataset import read_flowcurve

with logged(snakemake):
    jammed = jammed_states(read_flowcurve(snakemake.input.flowcurve))
    clusters = [read_clusters(p) for p in snakemake.input.clusters]
    fig = figure_clusters_force(clusters, snakemake.params.phis, jammed)
    for path in save(fig, list(snakemake.output)):
        print(f"figure_clusters_force: wrote {path}")
