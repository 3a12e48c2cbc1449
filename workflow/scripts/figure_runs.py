"""Rule `figure_runs`: the runs whose snapshot Figs. 4 and 8 draw, which snapshot, and from which
stages' files, as JSON (the store keeps those snapshots: forcespace.store.export.figure_snapshots)."""

import json

from _common import logged

from forcespace.io import write_text

with logged(snakemake):
    write_text(json.dumps(snakemake.params.figures, indent=1, sort_keys=True) + "\n", snakemake.output[0])
    print(f"figure_runs: wrote {snakemake.output[0]}")
