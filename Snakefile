# forcespace: from suspension simulations to force-space potentials and MD state diagrams.
# Thin by design: configuration, validation, rule files, and the targets of `rule all`.
from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config.yaml"


validate(config, "workflow/schemas/config.schema.yaml")


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/rheology.smk"
include: "workflow/rules/tiling.smk"
include: "workflow/rules/clusters.smk"
include: "workflow/rules/potential.smk"
include: "workflow/rules/md.smk"
include: "workflow/rules/claims.smk"


rule all:
    default_target: True
    input:
        all_targets(),
