"""Rule `figure_state_diagram` (Fig. 2): the flow-state diagram from meanfield.nc."""

from _common import logged

from forcespace.plotstyle import save
from forcespace.rheology.dataset import read_meanfield
from forcespace.rheology.plot import plot_flow_state_diagram

with logged(snakemake):
    ax = plot_flow_state_diagram(read_meanfield(snakemake.input.meanfield))
    for path in save(ax.figure, list(snakemake.output)):
        print(f"figure_state_diagram: wrote {path}")
