# Force space I, tilings (paper Sec. III; Fig. 4): force tilings with body forces, one tiles.nc per
# strain segment of a state point (forcespace.tiling; figure from forcespace.tiling.plot).
from _common import figure_report  # each figure once in the report: its PNG

import math

TILING = config["tiling"]


# the grid state closest to the requested one: phi first, then log sigma (the figure says so)
FIG4_PHI, FIG4_SIGMA = min(
    STATES,
    key=lambda s: (
        round(abs(float(s[0]) - TILING["figure_phi"]), 9),
        abs(math.log(float(s[1]) / TILING["figure_sigma"])),
    ),
)


# one job per strain segment: a grown run tiles its new segment's snapshots only
rule tile:
    input:
        "results/sim/seg{segment}/phi{phi}_sigma{sigma}.nc",
    output:
        "results/tiles/seg{segment}/phi{phi}_sigma{sigma}.nc",
    log:
        "results/logs/tile/seg{segment}/phi{phi}_sigma{sigma}.log",
    benchmark:
        "results/benchmarks/tile/seg{segment}/phi{phi}_sigma{sigma}.tsv"
    wildcard_constraints:
        segment=r"\d+",
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=TILING["mem_mb"],
        runtime=TILING["runtime_minutes"],
    params:
        stage=stage_params(config, "tile"),
    script:
        "../scripts/tile.py"


# a run's tilings, for the figures that draw one (Figs. 4 and 8): its segments' joined
rule join_tiles:
    input:
        run_segment_files("tiles"),
    output:
        "results/tiles/phi{phi}_sigma{sigma}.nc",
    log:
        "results/logs/tile/phi{phi}_sigma{sigma}.log",
    localrule: True
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=TILING["mem_mb"],
        runtime=10,
    script:
        "../scripts/join_tiles.py"


rule figure_force_tiling:
    input:
        sim=f"results/sim/phi{FIG4_PHI}_sigma{FIG4_SIGMA}.nc",
        tiles=f"results/tiles/phi{FIG4_PHI}_sigma{FIG4_SIGMA}.nc",
    output:
        figure_report(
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


TARGETS.extend(figure("fig04_force_tiling"))
