"""Rule `figure_flow_curve` (Fig. 1): eta_r against sigma per phi with the mean-field curves."""

from _common import logged

from forcespace.rheology.dataset import read_flowcurve, read_meanfield
from forcespace.rheology.plot import plot_flow_curve

with logged(snakemake):
    flowcurve = read_flowcurve(snakemake.input.flowcurve)
    plot_flow_curve(flowcurve, read_meanfield(snakemake.input.meanfield), snakemake.output)
