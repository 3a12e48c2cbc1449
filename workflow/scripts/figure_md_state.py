"""Rule `figure_md_state`: Fig. 10, MD state diagrams of the chosen potentials with snapshots; each
potential's seed replicas are combined in its diagram (forcespace.md.plot.figure_md_state)."""

from _common import logged

from forcespace.md.dataset import read_md_state, read_run
from forcespace.md.plot import figure_md_state
from forcespace.plotstyle import save

n, n_seeds = snakemake.params.n_snapshots, snakemake.params.n_seeds
states = list(snakemake.input.states)
snapshots = list(snakemake.input.snapshots)
if snakemake.params.snapshot_files:  # bisect: each snapshot's run inside its bisection's folder
    names = snakemake.params.snapshot_files * (len(snapshots) // max(n, 1))
    snapshots = [f"{folder}/{name}" for folder, name in zip(snapshots, names, strict=True)]
with logged(snakemake):
    # states are listed potential by potential, n_seeds per potential (the first seed first);
    # snapshots n per potential, of the first seed
    replicas = [[read_md_state(p) for p in states[k : k + n_seeds]] for k in range(0, len(states), n_seeds)]
    runs = [[read_run(p) for p in snapshots[k * n : (k + 1) * n]] for k in range(len(replicas))]
    for path in save(figure_md_state(replicas, runs), list(snakemake.output)):
        print(f"figure_md_state: wrote {path}")
