"""Rule `figure_coarse_graining` (Fig. 8): one snapshot of two packing fractions at one stress where
both runs flow, before and after coarse-graining, g*(h) and V* - V*_null of both."""

from _common import logged

from forcespace.plotstyle import save
from forcespace.potential.dataset import read_coarse, read_points, read_potential
from forcespace.potential.plot import fig08_states, figure_coarse_graining, jammed_states
from forcespace.rheology.dataset import read_flowcurve
from forcespace.store.segments import matching_snapshot

with logged(snakemake):
    k = int(snakemake.params.snapshot)
    files = list(zip(snakemake.input.tiles, snakemake.input.coarse, snakemake.input.potentials, strict=True))
    pots = [read_potential(p) for _, _, p in files]
    jammed = jammed_states(read_flowcurve(snakemake.input.flowcurve))
    chosen = fig08_states(pots, [float(p) for p in snakemake.params.phis], snakemake.params.sigma, jammed)
    states, strains = [], []
    for i in chosen:
        tiles, coarse, _ = files[i]
        tiling, raw, lattices = read_points(tiles)
        coarsened, kept, _ = read_coarse(coarse)
        if not -len(raw) <= k < len(raw):
            raise SystemExit(f"{tiles}: fig08 snapshot {k} out of range ({len(raw)} snapshots)")
        # the same snapshot in both: a store may hold other snapshots of the run in each
        states.append((raw[k], kept[matching_snapshot(tiling, k, coarsened, coarse)], lattices[k], pots[i]))
        strains.append(float(tiling["snapshot_strain"].values[k]))
    fig = figure_coarse_graining(states, strains=strains, window=snakemake.params.window)
    for path in save(fig, list(snakemake.output)):
        print(f"figure_coarse_graining: wrote {path}")
