"""Rule `md_bisect`: T_cl of one potential, density and seed replica by bisection on a shared
anneal (`python -m forcespace md-bisect`), its runs and boundary.nc in the rule's output folder."""

import json

from _common import logged, run_stage, stage_args

p = snakemake.params
with logged(snakemake):
    run_stage(
        [
            "md-bisect", snakemake.input.lammps_in,
            "--table", snakemake.input.table,
            "--n-particles", p.n,
            "--seed", snakemake.wildcards.seed,
            "--classifier", json.dumps(dict(p.classifier)),
            *(["--anneal-check-factor", p.anneal_check_factor] if p.anneal_check_factor is not None else []),
            "--out-dir", snakemake.output[0],
            *stage_args("md_bisect", p.stage, snakemake.config),
        ]
    )  # fmt: skip
