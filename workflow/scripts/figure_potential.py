"""Rule `figure_potential` (Fig. 9): V* with the LJ + Gaussian fits, and the scaled fits."""

from _common import logged

from forcespace.plotting.potential import plot_potential
from forcespace.potential import read_potential

with logged(snakemake):
    plot_potential(
        [read_potential(p) for p in snakemake.input.potentials],
        snakemake.output,
        h_max=snakemake.params.h_max,
    )
