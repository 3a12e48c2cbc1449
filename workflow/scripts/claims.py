"""Rule `claims`: the paper's claims (a)-(g) with statistics, errors and verdicts (docs/claims.md)."""

from _common import logged, run_stage, stage_args

i = snakemake.input
argv = [
    "claims",
    "--flowcurve", i.flowcurve, "--meanfield", i.meanfield, "--pdf", i.pdf,
    "--clusters", *i.clusters, "--potentials", *i.potentials, "--md-states", *i.md_states,
    "--out", snakemake.output.nc, "--markdown", snakemake.output.md, "--html", snakemake.output.html,
    *stage_args("claims", snakemake.params.stage),
]  # fmt: skip
with logged(snakemake):
    run_stage(argv)
