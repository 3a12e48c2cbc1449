# Claims (issue 12): the paper's claims (a)-(g) tested on the workflow's own files, each with a
# statistic, its error, a test against a threshold fixed in config["claims"] and a verdict
# (docs/claims.md). Reads the rheology, cluster, potential and MD outputs of the whole grid.
CLAIMS = config["claims"]


rule claims:
    input:
        flowcurve="results/rheology/flowcurve.nc",
        meanfield="results/rheology/meanfield.nc",
        pdf="results/rheology/shear_rate_pdf.nc",
        clusters=expand("results/clusters/{key}.nc", key=STATE_KEYS),
        potentials=POTENTIAL_FILES,
        md_states=expand("results/md/{key}/state.nc", key=MD_KEYS),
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
        claims=CLAIMS,
    script:
        "../scripts/claims.py"


TARGETS.extend(["results/claims.md", "results/claims.nc", "results/claims.html"])
