"""Rule `figure_state_diagram` (Fig. 2): the flow-state diagram from meanfield.nc."""

from _common import logged

from forcespace.io import open_dataset
from forcespace.rheology.plot import plot_flow_state_diagram

with logged(snakemake):
    plot_flow_state_diagram(open_dataset(snakemake.input.meanfield), snakemake.output)
