"""Rule `simulate`: one state point; resumes from its checkpoint when one exists. With start step_up,
it starts from the final snapshot of the highest lower stress of its phi that flowed (the rule's
input `lower`), else from a random configuration; a tuned stiffness then starts from that run's kn
scaled with the stress."""

from _common import logged, run_stage, stage_args

w = snakemake.wildcards
with logged(snakemake):
    initial = []
    if snakemake.params.start == "step_up":  # the rule's input: the runs at the lower stresses of this phi
        from forcespace.simulate.initial_file import step_up_kn_per_sigma, step_up_source

        source = step_up_source(snakemake.input.lower)
        print(f"step-up start: {source or 'no lower stress flowed, random configuration'}", flush=True)
        if source is not None:
            initial = ["--initial", source, "--initial-snapshot", -1]
            if snakemake.params.stage["contact_stiffness"] == "tuned":  # after stage_args: it wins
                initial += ["--kn-per-sigma", step_up_kn_per_sigma(source)]
    run_stage(
        [
            "simulate", "--phi", w.phi, "--sigma", w.sigma,
            *stage_args("simulate", snakemake.params.stage, snakemake.config),
            "--checkpoint", snakemake.params.checkpoint, "--resume",
            "--out", snakemake.output[0],
            *initial,
        ]
    )  # fmt: skip
