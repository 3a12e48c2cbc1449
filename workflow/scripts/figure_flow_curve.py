"""Rule `figure_flow_curve` (Fig. 1): eta_r against sigma per phi with the mean-field curves."""

from _common import logged

from forcespace.rheology.flowcurve import read_flowcurve
from forcespace.rheology.plot import plot_flow_curve
from forcespace.rheology.statediagram import read_meanfield

with logged(snakemake):
    flowcurve = read_flowcurve(snakemake.input.flowcurve)
    plot_flow_curve(flowcurve, read_meanfield(snakemake.input.meanfield), snakemake.output)
