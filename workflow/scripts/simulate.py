"""Rule `simulate`: one state point; resumes from its checkpoint when one exists."""

from _common import logged, run_stage

sim = snakemake.params.sim
extra = []
for key, flag in (
    ("checkpoint_minutes", "--checkpoint-minutes"),
    ("method", "--method"),
    ("disp_max", "--disp-max"),
    ("solver", "--solver"),
    ("lubrication_model", "--lubrication-model"),
    ("jam_viscosity", "--jam-viscosity"),
    ("contact_stiffness", "--contact-stiffness"),
    ("kn_per_sigma", "--kn-per-sigma"),
    ("overlap_target", "--overlap-target"),
    ("overlap_tolerance", "--overlap-tolerance"),
    ("kn", "--kn"),
    ("kt_ratio", "--kt-ratio"),
    ("mu", "--mu"),
    ("max_overlap", "--max-overlap"),
):
    if key in sim:
        extra += [flag, sim[key]]
if sim.get("repulsion_scaled", True) is False:
    extra.append("--repulsion-unscaled")
with logged(snakemake):
    if sim.get("start") == "step_up":  # the rule's input: the runs at the lower stresses of this phi
        from forcespace.simulate.initial_file import step_up_source

        source = step_up_source(snakemake.input.lower)
        print(f"step-up start: {source or 'no lower stress flowed, random configuration'}", flush=True)
        if source is not None:
            extra += ["--initial", source, "--initial-snapshot", -1]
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
            *extra,
        ]
    )  # fmt: skip
