"""Rule `simulate`: one strain segment of one state point (docs/design.md "Strain segments").
Segment k runs from segment k-1's end state (the rule's input `previous`) to its end strain and keeps
its own end state; a run that jammed or was truncated before is carried, not continued. It resumes
from its checkpoint when one of this segment exists. With start step_up, the run starts from the
state of the next lower stress of its phi that flowed, after its first segment (strain
segment_strain; the rule's input `lower`, those stresses' segment-0 end states), else from a random
configuration; a tuned stiffness then starts from that state's kn scaled with the stress. The
run's total strain is read from the config: it is no rerun trigger of a segment."""

from _common import logged, run_stage, stage_args

from forcespace.simulate.dataset import segment_ends

w = snakemake.wildcards
sim = snakemake.config["simulate"]
k = int(w.segment)
with logged(snakemake):
    initial, step_up = [], {}
    if snakemake.params.start == "step_up":  # the rule's input: the lower stresses' segment-0 end states
        from forcespace.simulate.initial_file import step_up_kn_per_sigma, step_up_source

        source = step_up_source(snakemake.input.lower)
        print(f"step-up start: {source or 'no lower stress flowed, random configuration'}", flush=True)
        if source is not None:
            initial = ["--initial", source]  # an end state: the state at its end
            if snakemake.params.stage["contact_stiffness"] == "tuned":  # the source's kn, the one flag
                step_up = {"kn_per_sigma": step_up_kn_per_sigma(source)}
    stage = {
        **snakemake.params.stage,
        "strain": sim["strain"],
        **step_up,
    }
    run_stage(
        [
            "simulate", "--phi", w.phi, "--sigma", w.sigma,
            *stage_args("simulate", stage, snakemake.config),
            "--checkpoint", snakemake.params.checkpoint, "--resume",
            "--segment-end", segment_ends(sim["strain"], sim["segment_strain"])[k],
            *(["--extend", snakemake.input.previous] if k else []),
            "--end-state", snakemake.output.end,
            "--out", snakemake.output[0],  # the segment file (output `segment`)
            *initial,
        ]
    )  # fmt: skip
