"""The study store (docs/design.md "The study store", docs/contracts.md "store"): a compact,
versioned copy of a study that git can hold and a fresh clone continues from.

One idea per module: `layout` (the format: directory tree, index, what each results file becomes),
`fingerprint` (the simulator's numerics as a short reference trajectory), `segments` (a stored strain
segment: its samples, its snapshots held as reductions), `export` and `importing` (results <-> store,
with Snakemake's provenance records), `cli` (store-export, store-import, store-size).
"""
