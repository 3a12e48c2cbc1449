# Force space I (paper Sec. III, IV; Figs. 4, 6, 7): force tilings with body forces, and cluster
# counts N_c(s) of particle centres and height vertices from one periodic MST per snapshot.
import math

TILING = config["tiling"]
CLUSTERS = config["clusters"]


# the grid states closest to the requested ones: phi first, then log sigma (figures say so)
FIG4_PHI, FIG4_SIGMA = min(
    STATES,
    key=lambda s: (
        round(abs(float(s[0]) - TILING["figure_phi"]), 9),
        abs(math.log(float(s[1]) / TILING["figure_sigma"])),
    ),
)
GRID_PHIS = sorted({p for p, _ in STATES}, key=float)
CLUSTER_PHIS = sorted(
    {
        min(GRID_PHIS, key=lambda p, q=q: abs(float(p) - q))
        for q in CLUSTERS["figure_phi"]
    },
    key=float,
)
SIGMAS = sorted({s for _, s in STATES}, key=float)
CLUSTER_FIGURE_KEYS = [f"phi{p}_sigma{s}" for p in CLUSTER_PHIS for s in SIGMAS]


rule tile:
    input:
        "results/sim/phi{phi}_sigma{sigma}.nc",
    output:
        "results/tiles/phi{phi}_sigma{sigma}.nc",
    log:
        "results/logs/tile/phi{phi}_sigma{sigma}.log",
    benchmark:
        "results/benchmarks/tile/phi{phi}_sigma{sigma}.tsv"
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=TILING["mem_mb"],
        runtime=TILING["runtime_minutes"],
    params:
        tiling=TILING,
    script:
        "../scripts/tile.py"


rule clusters:
    input:
        sim="results/sim/phi{phi}_sigma{sigma}.nc",
        tiles="results/tiles/phi{phi}_sigma{sigma}.nc",
    output:
        "results/clusters/phi{phi}_sigma{sigma}.nc",
    log:
        "results/logs/clusters/phi{phi}_sigma{sigma}.log",
    benchmark:
        "results/benchmarks/clusters/phi{phi}_sigma{sigma}.tsv"
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=CLUSTERS["mem_mb"],
        runtime=CLUSTERS["runtime_minutes"],
    params:
        clusters=CLUSTERS,
    script:
        "../scripts/clusters.py"


rule figure_force_tiling:
    input:
        sim=f"results/sim/phi{FIG4_PHI}_sigma{FIG4_SIGMA}.nc",
        tiles=f"results/tiles/phi{FIG4_PHI}_sigma{FIG4_SIGMA}.nc",
    output:
        report(
            figure("fig04_force_tiling"),
            caption="../report/fig04_force_tiling.rst",
            category="Force space",
        ),
    log:
        "results/logs/figures/fig04_force_tiling.log",
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        snapshot=TILING["figure_snapshot"],
        requested=(TILING["figure_phi"], TILING["figure_sigma"]),
    script:
        "../scripts/figure_force_tiling.py"


rule figure_clusters_real:
    input:
        expand("results/clusters/{key}.nc", key=CLUSTER_FIGURE_KEYS),
    output:
        report(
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
        expand("results/clusters/{key}.nc", key=CLUSTER_FIGURE_KEYS),
    output:
        report(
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


TARGETS.extend(f"results/tiles/{key}.nc" for key in STATE_KEYS)
TARGETS.extend(f"results/clusters/{key}.nc" for key in STATE_KEYS)
TARGETS.extend(
    [
        *figure("fig04_force_tiling"),
        *figure("fig06_clusters_real"),
        *figure("fig07_clusters_force"),
    ]
)
