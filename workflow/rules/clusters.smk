# Force space II, clusters (paper Sec. IV; Figs. 6, 7): cluster counts N_c(s) of particle centres
# and height vertices from one periodic MST per snapshot, made once per strain segment
# (forcespace.clusters; figures from forcespace.clusters.plot).
from _common import figure_report  # each figure once in the report: its PNG

CLUSTERS = config["clusters"]

GRID_PHIS = sorted({p for p, _ in STATES}, key=float)
# the grid phis closest to the requested ones
CLUSTER_PHIS = sorted(
    {
        min(GRID_PHIS, key=lambda p, q=q: abs(float(p) - q))
        for q in CLUSTERS["figure_phi"]
    },
    key=float,
)
SIGMAS = sorted({s for _, s in STATES}, key=float)
CLUSTER_FIGURE_KEYS = [f"phi{p}_sigma{s}" for p in CLUSTER_PHIS for s in SIGMAS]


# the MST lengths of one strain segment's snapshots, then the run's curves from its segments'
rule clusters_segment:
    input:
        sim="results/sim/seg{segment}/phi{phi}_sigma{sigma}.nc",
        tiles="results/tiles/seg{segment}/phi{phi}_sigma{sigma}.nc",
    output:
        "results/clusters/seg{segment}/phi{phi}_sigma{sigma}.nc",
    log:
        "results/logs/clusters/seg{segment}/phi{phi}_sigma{sigma}.log",
    benchmark:
        "results/benchmarks/clusters/seg{segment}/phi{phi}_sigma{sigma}.tsv"
    wildcard_constraints:
        segment=r"\d+",
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=CLUSTERS["mem_mb"],
        runtime=CLUSTERS["runtime_minutes"],
    params:
        stage=stage_params(config, "clusters"),
    script:
        "../scripts/clusters.py"


rule clusters:
    input:
        run_segment_files("clusters"),
    output:
        "results/clusters/phi{phi}_sigma{sigma}.nc",
    log:
        "results/logs/clusters/phi{phi}_sigma{sigma}.log",
    benchmark:
        "results/benchmarks/clusters/phi{phi}_sigma{sigma}.tsv"
    localrule: True
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=CLUSTERS["mem_mb"],
        runtime=10,
    script:
        "../scripts/join_clusters.py"


rule figure_clusters_real:
    input:
        expand("results/clusters/{key}.nc", key=CLUSTER_FIGURE_KEYS),
    output:
        figure_report(
            figure("fig06_clusters_real"),
            caption="../report/fig06_clusters_real.rst",
            category="Force space",
        ),
    log:
        "results/logs/figures/fig06_clusters_real.log",
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        phis=CLUSTER_PHIS,
    script:
        "../scripts/figure_clusters_real.py"


rule figure_clusters_force:
    input:
        clusters=expand("results/clusters/{key}.nc", key=CLUSTER_FIGURE_KEYS),
        flowcurve="results/rheology/flowcurve.nc",
    output:
        figure_report(
            figure("fig07_clusters_force"),
            caption="../report/fig07_clusters_force.rst",
            category="Force space",
        ),
    log:
        "results/logs/figures/fig07_clusters_force.log",
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        phis=CLUSTER_PHIS,
    script:
        "../scripts/figure_clusters_force.py"


TARGETS.extend(f"results/clusters/{key}.nc" for key in STATE_KEYS)
TARGETS.extend([*figure("fig06_clusters_real"), *figure("fig07_clusters_force")])
