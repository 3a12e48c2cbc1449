"""Rule `figure_flow_curve` (Fig. 1): eta_r against sigma per phi with the mean-field curves."""

from _common import logged

from forcespace.plotstyle import save
from forcespace.rheology.dataset import read_flowcurve, read_meanfield
from forcespace.rheology.plot import plot_flow_curve

with logged(snakemake):
    ax = plot_flow_curve(read_flowcurve(snakemake.input.flowcurve), read_meanfield(snakemake.input.meanfield))
    for path in save(ax.figure, list(snakemake.output)):
        print(f"figure_flow_curve: wrote {path}")
