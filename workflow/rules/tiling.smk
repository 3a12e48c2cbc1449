# Force space I, tilings (paper Sec. III; Fig. 4): force tilings with body forces, one tiles.nc per
# state point (forcespace.tiling; figure from forcespace.tiling.plot).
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
        stage=stage_params(config, "tile"),
    script:
        "../scripts/tile.py"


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


TARGETS.extend(f"results/tiles/{key}.nc" for key in STATE_KEYS)
TARGETS.extend(figure("fig04_force_tiling"))
