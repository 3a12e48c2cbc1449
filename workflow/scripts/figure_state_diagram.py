"""Rule `figure_state_diagram` (Fig. 2): the flow-state diagram from meanfield.nc."""

from _common import logged

from forcespace.rheology.dataset import read_meanfield
from forcespace.rheology.plot import plot_flow_state_diagram

with logged(snakemake):
    plot_flow_state_diagram(read_meanfield(snakemake.input.meanfield), snakemake.output)
