"""Rule `md_state`: order parameters and cluster-state labels of one potential's MD runs."""

from _common import logged, run_stage

c = snakemake.params.classifier
with logged(snakemake):
    run_stage(
        [
            "md-state", *snakemake.input.runs,
            "--slow-anneal", *snakemake.input.slow,
            "--out", snakemake.output[0],
            "--cutoff", c["cutoff"],
            "--mass-threshold", c["mass_threshold"],
            "--s-q-threshold", c["s_q_threshold"],
            "--q-max", c["q_max"],
            "--q-bin", c["q_bin"],
            "--spanning-threshold", c["spanning_threshold"],
            "--n-blocks", c["n_blocks"],
        ]
    )  # fmt: skip
