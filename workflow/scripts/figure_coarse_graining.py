"""Rule `figure_coarse_graining` (Fig. 8): one snapshot before and after coarse-graining, g*(h) of both."""

from _common import logged

from forcespace.potential.coarse import read_coarse, read_points
from forcespace.potential.fit import read_potential
from forcespace.potential.plot import jammed_states, plot_coarse_graining
from forcespace.rheology.flowcurve import read_flowcurve

with logged(snakemake):
    k = int(snakemake.params.snapshot)
    _, raw, lattices = read_points(snakemake.input.tiles)
    _, coarse, _ = read_coarse(snakemake.input.coarse)
    if not -len(raw) <= k < len(raw):
        raise SystemExit(f"{snakemake.input.tiles}: fig08 snapshot {k} out of range ({len(raw)} snapshots)")
    plot_coarse_graining(
        raw[k],
        coarse[k],
        lattices[k],
        read_potential(snakemake.input.potential),
        snakemake.output,
        snapshot=k % len(raw),
        jammed=jammed_states(read_flowcurve(snakemake.input.flowcurve)),
    )
