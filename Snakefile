# forcespace: from suspension simulations to force-space potentials and MD state diagrams.
# Thin by design: configuration, validation, rule files, and the targets of `rule all`.
import os

from snakemake.utils import min_version, validate

from forcespace.schema import load_yaml

min_version("9.0")

# a config.yaml that is not YAML is named with its line (Snakemake's own refusal names neither)
if os.path.exists("config.yaml"):
    load_yaml("config.yaml")


configfile: "config.yaml"


# md.seed (one MD seed) became md.seeds (the seed replicas): say so, not just "unexpected"
if "seed" in config.get("md", {}):
    raise ValueError(
        "config md.seed is now md.seeds, a list of seed replicas (e.g. seeds: [1])"
    )


validate(config, "workflow/schemas/config.schema.yaml")


# results/ below the config's working directory, a folder of the workflow's (the same for every job
# however it is started): a test config (sweeps/smoke.yaml) has its own
if config["workdir"] != ".":

    workdir: os.path.join(workflow.basedir, config["workdir"])


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/rheology.smk"
include: "workflow/rules/tiling.smk"
include: "workflow/rules/clusters.smk"
include: "workflow/rules/potential.smk"
include: "workflow/rules/md.smk"
include: "workflow/rules/claims.smk"


# figures are seconds of plotting (figure_runs a list of them): on a cluster they run on the
# submitting host, not in the queue
localrules:
    all,
    figure_runs,
    figure_flow_curve,
    figure_state_diagram,
    figure_shear_rate_pdf,
    figure_force_tiling,
    figure_clusters_real,
    figure_clusters_force,
    figure_coarse_graining,
    figure_potential,
    figure_fourier,
    figure_md_state,


rule all:
    default_target: True
    input:
        all_targets(),
