# Force space II: coarse-graining, g*(h), V*(h) and its fit, Fourier analysis (paper Figs. 8, 9, 11).
# The first l_bin of config["coarse"]["l_bin"] is the primary one: results/coarse/ and
# results/potential/ (what figures and MD read); every other l_bin goes to .../lbin{l}/.
from _common import figure_report  # each figure once in the report: its PNG

import os

COARSE = config["coarse"]
POT = config["potential"]
L_BINS = [fmt(l) for l in COARSE["l_bin"]]


# every l_bin's output directory under results/{coarse,potential} ("" for the primary one)
L_BIN_DIRS = {l: "" if k == 0 else f"lbin{l}" for k, l in enumerate(L_BINS)}
POTENTIAL_FILES = expand("results/potential/{key}.nc", key=STATE_KEYS)
# Fig. 8: two packing fractions (default claims.phi_cst and phi_dst when on the grid, else the
# grid's lowest and highest) at one stress where both flow; the script picks the stress from the
# flow curve, so every stress of the two is an input
_fig = POT["figures"]
_grid_phis = sorted({q for q, _ in STATES}, key=float)
_claims_pair = [fmt(config["claims"]["phi_cst"]), fmt(config["claims"]["phi_dst"])]
if _fig["fig08_phi"] is not None:
    FIG08_PHIS = [fmt(p) for p in _fig["fig08_phi"]]
elif all(p in _grid_phis for p in _claims_pair):
    FIG08_PHIS = _claims_pair
else:
    FIG08_PHIS = sorted({_grid_phis[0], _grid_phis[-1]}, key=float)
if any(p not in _grid_phis for p in FIG08_PHIS):
    raise ValueError(
        f"config potential.figures.fig08_phi: {_fig['fig08_phi']} are not packing fractions of the simulate grid"
    )
FIG08_KEYS = [f"phi{p}_sigma{s}" for p in FIG08_PHIS for q, s in STATES if q == p]
# the runs Fig. 8 may draw: those at fig08_sigma, or with none every stress (the script picks one)
_at = None if _fig["fig08_sigma"] is None else f"_sigma{fmt(_fig['fig08_sigma'])}"
FIG08_DRAWN = [k for k in FIG08_KEYS if _at is None or k.endswith(_at)]


# one job per strain segment for every l_bin: its snapshots coarse-grained and counted for g*(h)
# (with potential's bins and null model, rerun triggers here)
rule coarse_grain:
    input:
        tiles="results/tiles/seg{segment}/phi{phi}_sigma{sigma}.nc",
    output:
        "results/coarse/seg{segment}/phi{phi}_sigma{sigma}.nc",
    log:
        "results/logs/coarse/seg{segment}/phi{phi}_sigma{sigma}.log",
    benchmark:
        "results/benchmarks/coarse/seg{segment}/phi{phi}_sigma{sigma}.tsv"
    wildcard_constraints:
        segment=r"\d+",
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=COARSE["mem_mb"],
        runtime=COARSE["runtime_minutes"],
    params:
        l_bins=L_BINS,
        stage=stage_params(config, "coarse_grain"),
        g_counts={
            key: POT[key] for key in ("dh", "h_max", "null_seed", "null_realizations")
        },
    script:
        "../scripts/coarse_grain.py"


# one job per run for every l_bin: g*, V*, the fit and its transform from the segments' counts, and
# the run's coarse.nc files
rule potential:
    input:
        segments=run_segment_files("coarse"),
    output:
        potentials=[
            os.path.join(
                "results", "potential", L_BIN_DIRS[l], "phi{phi}_sigma{sigma}.nc"
            )
            for l in L_BINS
        ],
        coarse=[
            os.path.join(
                "results", "coarse", L_BIN_DIRS[l], "phi{phi}_sigma{sigma}.nc"
            )
            for l in L_BINS
        ],
    log:
        "results/logs/potential/phi{phi}_sigma{sigma}.log",
    benchmark:
        "results/benchmarks/potential/phi{phi}_sigma{sigma}.tsv"
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=POT["mem_mb"],
        runtime=POT["runtime_minutes"],
    params:
        l_bins=L_BINS,
        coarse=stage_params(config, "coarse_grain"),
        stage=stage_params(config, "potential"),
    script:
        "../scripts/potential.py"


rule figure_coarse_graining:
    input:
        tiles=expand("results/tiles/{key}.nc", key=FIG08_KEYS),
        coarse=expand("results/coarse/{key}.nc", key=FIG08_KEYS),
        potentials=expand("results/potential/{key}.nc", key=FIG08_KEYS),
        flowcurve="results/rheology/flowcurve.nc",
    output:
        figure_report(
            figure("fig08_coarse_graining"),
            caption="../report/fig08_coarse_graining.rst",
            category="Force space",
        ),
    log:
        "results/logs/figures/fig08_coarse_graining.log",
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        phis=FIG08_PHIS,
        sigma=_fig["fig08_sigma"],
        snapshot=POT["figures"]["fig08_snapshot"],
        window=[config["claims"]["shoulder_x_min"], config["claims"]["shoulder_x_max"]],
    script:
        "../scripts/figure_coarse_graining.py"


rule figure_potential:
    input:
        potentials=POTENTIAL_FILES,
        flowcurve="results/rheology/flowcurve.nc",
    output:
        figure_report(
            figure("fig09_potential"),
            caption="../report/fig09_potential.rst",
            category="Force space",
        ),
    log:
        "results/logs/figures/fig09_potential.log",
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        h_max=POT["figures"]["fig09_h_max"],
        window=[config["claims"]["shoulder_x_min"], config["claims"]["shoulder_x_max"]],
    script:
        "../scripts/figure_potential.py"


rule figure_fourier:
    input:
        potentials=POTENTIAL_FILES,
        flowcurve="results/rheology/flowcurve.nc",
    output:
        figure_report(
            figure("fig11_fourier"),
            caption="../report/fig11_fourier.rst",
            category="Force space",
        ),
    log:
        "results/logs/figures/fig11_fourier.log",
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        q_show=POT["figures"]["fig11_q_max"],
        q_low=POT["figures"]["fig11_q_low_max"],
    script:
        "../scripts/figure_fourier.py"


# the runs whose snapshot Figs. 4 and 8 draw, the snapshot and the stages' files they read it from
# (`pick`: the figure picks the stress from the runs): the store keeps those snapshots
# (forcespace.store.export) before the figures are made
rule figure_runs:
    output:
        "results/figure_runs.json",
    log:
        "results/logs/figures/figure_runs.log",
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        figures={
            "fig04_force_tiling": {
                "runs": [f"phi{FIG4_PHI}_sigma{FIG4_SIGMA}"],
                "snapshot": TILING["figure_snapshot"],
                "reads": ["sim", "tiles"],
            },
            "fig08_coarse_graining": {
                "runs": FIG08_DRAWN,
                "pick": _fig["fig08_sigma"] is None,
                "snapshot": POT["figures"]["fig08_snapshot"],
                "reads": ["tiles", "coarse"],
            },
        },
    script:
        "../scripts/figure_runs.py"


TARGETS.extend(
    [
        "results/figure_runs.json",
        *(
            os.path.join("results", stage, L_BIN_DIRS[l], f"{key}.nc")
            for stage in ("coarse", "potential")
            for l in L_BINS
            for key in STATE_KEYS
        ),
        *figure("fig08_coarse_graining"),
        *figure("fig09_potential"),
        *figure("fig11_fourier"),
    ]
)
