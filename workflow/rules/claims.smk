# Claims: the paper's claims (a)-(g) tested on the workflow's own files, each with a
# statistic, its error, a test against a threshold fixed in config["claims"] and a verdict
# (docs/claims.md). Reads the rheology, cluster, potential and MD outputs of the whole grid.
CLAIMS = config["claims"]
# claims (e) and (f) decide on the potentials at claims.l_bin (or the coarse.l_bin nearest the
# l_bin rule's value, "rule"); every coarse.l_bin forms the l_bin table
if CLAIMS["l_bin"] != "rule" and fmt(CLAIMS["l_bin"]) not in L_BINS:
    raise ValueError(
        f"config claims.l_bin = {CLAIMS['l_bin']} is not one of coarse.l_bin {COARSE['l_bin']}"
    )
CLAIMS_POTENTIALS = [
    os.path.join("results", "potential", L_BIN_DIRS[l], f"{key}.nc")
    for l in L_BINS
    for key in STATE_KEYS
]


rule claims:
    input:
        flowcurve="results/rheology/flowcurve.nc",
        meanfield="results/rheology/meanfield.nc",
        pdf="results/rheology/shear_rate_pdf.nc",
        clusters=expand("results/clusters/{key}.nc", key=STATE_KEYS),
        potentials=CLAIMS_POTENTIALS,
        md_states=expand(
            "results/md/{key}/seed{seed}/state.nc", key=MD_KEYS, seed=MD_SEEDS
        ),
    output:
        nc="results/claims.nc",
        md=report(
            "results/claims.md",
            caption="../report/claims.rst",
            category="Claims",
        ),
        html=report(
            "results/claims.html",
            caption="../report/claims.rst",
            category="Claims",
        ),
    log:
        "results/logs/claims.log",
    benchmark:
        "results/benchmarks/claims.tsv"
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        stage=stage_params(config, "claims"),
    script:
        "../scripts/claims.py"


TARGETS.extend(["results/claims.md", "results/claims.nc", "results/claims.html"])
