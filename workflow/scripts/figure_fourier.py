"""Rule `figure_fourier` (Fig. 11): transforms, q^2 coefficients against stress, shifted transforms."""

from _common import logged

from forcespace.plotstyle import save
from forcespace.potential.dataset import read_potential
from forcespace.potential.plot import figure_fourier, jammed_states
from forcespace.rheology.dataset import read_flowcurve

with logged(snakemake):
    fig = figure_fourier(
        [read_potential(p) for p in snakemake.input.potentials],
        q_show=snakemake.params.q_show,
        q_low=snakemake.params.q_low,
        jammed=jammed_states(read_flowcurve(snakemake.input.flowcurve)),
    )
    for path in save(fig, list(snakemake.output)):
        print(f"figure_fourier: wrote {path}")
