"""Rule `figure_md_state`: Fig. 10, MD state diagrams of the chosen potentials with snapshots."""

from _common import logged

from forcespace.md.plot import plot_md_state

n = snakemake.params.n_snapshots
states = list(snakemake.input.states)
snapshots = list(snakemake.input.snapshots)
with logged(snakemake):
    # snapshots are listed potential by potential, n per potential
    groups = [snapshots[k * n : (k + 1) * n] for k in range(len(states))]
    for path in plot_md_state(states, groups, list(snakemake.output)):
        print(f"figure_md_state: wrote {path}")
