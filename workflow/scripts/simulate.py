"""Rule `simulate`: one state point; resumes from its checkpoint when one exists."""

from _common import logged, run_stage

sim = snakemake.params.sim
with logged(snakemake):
    run_stage(
        [
            "simulate",
            "--phi", snakemake.wildcards.phi,
            "--sigma", snakemake.wildcards.sigma,
            "--n", sim["n_particles"],
            "--strain", sim["strain"],
            "--transient-strain", sim["transient_strain"],
            "--sample-interval", sim["sample_interval"],
            "--snapshot-interval", sim["snapshot_interval"],
            "--seed", sim["seed"],
            "--max-wall-minutes", sim["max_wall_minutes"],
            "--checkpoint", snakemake.params.checkpoint,
            "--resume",
            "--out", snakemake.output[0],
        ]
    )  # fmt: skip
