"""Rule `figure_potential` (Fig. 9): V* with the LJ + Gaussian fits, and the scaled fits."""

from _common import logged

from forcespace.potential.dataset import read_potential
from forcespace.potential.plot import jammed_states, plot_potential
from forcespace.rheology.dataset import read_flowcurve

with logged(snakemake):
    plot_potential(
        [read_potential(p) for p in snakemake.input.potentials],
        snakemake.output,
        h_max=snakemake.params.h_max,
        window=snakemake.params.window,
        jammed=jammed_states(read_flowcurve(snakemake.input.flowcurve)),
    )
