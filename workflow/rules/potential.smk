# Force space II: coarse-graining, g*(h), V*(h) and its fit, Fourier analysis (paper Figs. 8, 9, 11).
# The first l_bin of config["coarse"]["l_bin"] is the primary one: results/coarse/ and
# results/potential/ (what figures and MD read); every other l_bin goes to .../lbin{l}/.
COARSE = config["coarse"]
POT = config["potential"]
L_BINS = [fmt(l) for l in COARSE["l_bin"]]


def lbin_dir(stage, l):
    return stage if l == L_BINS[0] else f"{stage}/lbin{l}"


def lbin_of(directory):
    return L_BINS[0] if "/lbin" not in directory else directory.split("/lbin", 1)[1]


def potential_files():
    return expand("results/potential/{key}.nc", key=STATE_KEYS)


def fig08_state():
    """(phi, sigma) of Fig. 8: as configured, else the highest phi and sigma of the grid."""
    fig = POT["figures"]
    phi = (
        fmt(fig["fig08_phi"]) if fig["fig08_phi"] is not None else fmt(max(SIM["phi"]))
    )
    sigma = (
        fmt(fig["fig08_sigma"])
        if fig["fig08_sigma"] is not None
        else fmt(max(SIM["sigma"]))
    )
    if (phi, sigma) not in STATES:
        raise ValueError(
            f"config potential.figures: fig08 state phi={phi}, sigma={sigma} is not in the simulate grid"
        )
    return f"phi{phi}_sigma{sigma}"


rule coarse_grain:
    input:
        tiles="results/tiles/phi{phi}_sigma{sigma}.nc",
    output:
        "results/{cdir}/phi{phi}_sigma{sigma}.nc",
    log:
        "results/logs/{cdir}/phi{phi}_sigma{sigma}.log",
    benchmark:
        "results/benchmarks/{cdir}/phi{phi}_sigma{sigma}.tsv"
    wildcard_constraints:
        cdir=r"coarse(/lbin[0-9.]+)?",
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=COARSE["mem_mb"],
        runtime=COARSE["runtime_minutes"],
    params:
        l_bin=lambda wildcards: lbin_of(wildcards.cdir),
        seed=COARSE["seed"],
    script:
        "../scripts/coarse_grain.py"


rule potential:
    input:
        coarse=lambda wildcards: "results/{}/phi{}_sigma{}.nc".format(
            wildcards.pdir.replace("potential", "coarse", 1),
            wildcards.phi,
            wildcards.sigma,
        ),
        tiles="results/tiles/phi{phi}_sigma{sigma}.nc",
    output:
        "results/{pdir}/phi{phi}_sigma{sigma}.nc",
    log:
        "results/logs/{pdir}/phi{phi}_sigma{sigma}.log",
    benchmark:
        "results/benchmarks/{pdir}/phi{phi}_sigma{sigma}.tsv"
    wildcard_constraints:
        pdir=r"potential(/lbin[0-9.]+)?",
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=POT["mem_mb"],
        runtime=POT["runtime_minutes"],
    params:
        potential=POT,
    script:
        "../scripts/potential.py"


rule figure_coarse_graining:
    input:
        tiles=f"results/tiles/{fig08_state()}.nc",
        coarse=f"results/coarse/{fig08_state()}.nc",
        potential=f"results/potential/{fig08_state()}.nc",
    output:
        report(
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
        snapshot=POT["figures"]["fig08_snapshot"],
    script:
        "../scripts/figure_coarse_graining.py"


rule figure_potential:
    input:
        potentials=potential_files(),
    output:
        report(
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
    script:
        "../scripts/figure_potential.py"


rule figure_fourier:
    input:
        potentials=potential_files(),
    output:
        report(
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


TARGETS.extend(
    [
        *(
            f"results/{lbin_dir('coarse', l)}/{key}.nc"
            for l in L_BINS
            for key in STATE_KEYS
        ),
        *(
            f"results/{lbin_dir('potential', l)}/{key}.nc"
            for l in L_BINS
            for key in STATE_KEYS
        ),
        *figure("fig08_coarse_graining"),
        *figure("fig09_potential"),
        *figure("fig11_fourier"),
    ]
)
