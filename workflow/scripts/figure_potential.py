"""Rule `figure_potential` (Fig. 9): V* with the LJ + Gaussian fits, and the scaled fits."""

from _common import logged

from forcespace.plotstyle import save
from forcespace.potential.dataset import read_potential
from forcespace.potential.plot import figure_potential, jammed_states
from forcespace.rheology.dataset import read_flowcurve

with logged(snakemake):
    fig = figure_potential(
        [read_potential(p) for p in snakemake.input.potentials],
        h_max=snakemake.params.h_max,
        window=snakemake.params.window,
        jammed=jammed_states(read_flowcurve(snakemake.input.flowcurve)),
    )
    for path in save(fig, list(snakemake.output)):
        print(f"figure_potential: wrote {path}")
