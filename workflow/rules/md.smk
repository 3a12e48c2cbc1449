# Force-space MD (paper Sec. V, Fig. 10): LAMMPS inputs from the fitted potentials, NVT runs over
# the (density, temperature) grid of each potential, once per seed replica (md.seeds), cluster-state
# labels per replica, state diagrams.
from _common import figure_report  # each figure once in the report: its PNG

MD = config["md"]
MD_AREA = MD["box"][0] * MD["box"][1]
MD_POTENTIALS = [(fmt(p["phi"]), fmt(p["sigma"])) for p in MD["potentials"]]
for _phi, _sigma in MD_POTENTIALS:
    if (_phi, _sigma) not in STATES:
        raise ValueError(
            f"config md.potentials: phi={_phi}, sigma={_sigma} is not on the simulate grid {STATES}"
        )
MD_KEYS = [f"phi{phi}_sigma{sigma}" for phi, sigma in MD_POTENTIALS]
# density in file names is N / (Lx Ly), in 1/h*^2
MD_N = {fmt(n / MD_AREA): int(n) for n in MD["n_particles"]}
if len(MD_N) != len(MD["n_particles"]):
    raise ValueError(
        f"config md.n_particles: {MD['n_particles']} give repeated densities"
    )
for _t in MD["temperatures"]:
    if not _t <= MD["t_start"]:
        raise ValueError(
            f"config md.temperatures: {_t} must not exceed md.t_start = {MD['t_start']} "
            "(each run anneals from t_start down to its T*)"
        )
# bisect: one md_bisect job per (potential, density, seed), its runs in results/md/{key}/seed{s}/rho{rho}/
MD_BISECT = MD["t_placement"] == "bisect"
MD_TEMPERATURES = MD["bisect"]["coarse"] if MD_BISECT else MD["temperatures"]
MD_RUNS = [f"rho{rho}_T{fmt(t)}" for rho in MD_N for t in MD_TEMPERATURES]
MD_SNAPSHOTS = [
    f"rho{fmt(s['n_particles'] / MD_AREA)}_T{fmt(s['temperature'])}"
    for s in MD["snapshots"]
]
for _run in MD_SNAPSHOTS:
    if _run not in MD_RUNS:
        raise ValueError(
            f"config md.snapshots: {_run} is not on the md grid {MD_RUNS}"
            + (
                " (md.bisect.coarse: the temperatures every density runs)"
                if MD_BISECT
                else ""
            )
        )
# seed replicas: every run (and slow-anneal rerun) once per seed, in results/md/{key}/seed{seed}/
MD_SEEDS = [str(int(s)) for s in MD["seeds"]]
for _a, _b in itertools.combinations(sorted(int(s) for s in MD_SEEDS), 2):
    if _b - _a < 2:
        raise ValueError(
            f"config md.seeds: {_a} and {_b} differ by 1; the velocities of seed {_a} (LAMMPS seed "
            f"{_a + 1}) would share a random stream with the positions of seed {_b}: take seeds 2 apart"
        )
MD_CHECKS = [
    f"rho{fmt(s['n_particles'] / MD_AREA)}_T{fmt(s['temperature'])}"
    for s in MD["anneal_check"]
]
for _run in [] if MD_BISECT else MD_CHECKS:
    if _run not in MD_RUNS:
        raise ValueError(
            f"config md.anneal_check: {_run} is not on the md grid {MD_RUNS}"
        )


wildcard_constraints:
    rho=r"[0-9.e+-]+",
    T=r"[0-9.e+-]+",
    seed=r"[0-9]+",


# the protocol of every run of one potential (in.lmp, pair.table): no grid in its params, so adding a
# density or a temperature schedules only the new runs and what reads them
rule lammps_input:
    input:
        "results/potential/phi{phi}_sigma{sigma}.nc",
    output:
        lammps_in="results/md/phi{phi}_sigma{sigma}/in.lmp",
        table="results/md/phi{phi}_sigma{sigma}/pair.table",
    log:
        "results/logs/md/phi{phi}_sigma{sigma}/lammps_input.log",
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        stage=stage_params(config, "lammps_input"),
    script:
        "../scripts/lammps_input.py"


# one NVT run: `python -m forcespace md-run` (workflow/scripts/md_run.py) runs lmp on the input (found
# at run time, in the job's environment) with the seed of the path (positions; velocities seed + 1)
# and turns the dump and log into the run's netCDF file; the LAMMPS log is kept, the screen log
# holds md-run's output (and the tail of the LAMMPS log on failure)
rule md:
    input:
        lammps_in="results/md/phi{phi}_sigma{sigma}/in.lmp",
        table="results/md/phi{phi}_sigma{sigma}/pair.table",
    output:
        "results/md/phi{phi}_sigma{sigma}/seed{seed}/rho{rho}_T{T}.nc",
    log:
        screen="results/logs/md/phi{phi}_sigma{sigma}/seed{seed}/rho{rho}_T{T}.log",
        lammps="results/logs/md/phi{phi}_sigma{sigma}/seed{seed}/rho{rho}_T{T}.lammps.log",
    benchmark:
        "results/benchmarks/md/phi{phi}_sigma{sigma}/seed{seed}/rho{rho}_T{T}.tsv"
    conda:
        "../../envs/md.yaml"
    threads: 1
    resources:
        mem_mb=MD["mem_mb"],
        runtime=MD["runtime_minutes"],
    params:
        n=lambda wildcards: MD_N[wildcards.rho],
        work="results/md/phi{phi}_sigma{sigma}/seed{seed}/work_rho{rho}_T{T}",
        anneal_rate=None,
    script:
        "../scripts/md_run.py"


# the same run (same seed) with a slower anneal, for the label-stability check of md_state
rule md_slow_anneal:
    input:
        lammps_in="results/md/phi{phi}_sigma{sigma}/in.lmp",
        table="results/md/phi{phi}_sigma{sigma}/pair.table",
    output:
        "results/md/phi{phi}_sigma{sigma}/seed{seed}/rho{rho}_T{T}_slow_anneal.nc",
    log:
        screen="results/logs/md/phi{phi}_sigma{sigma}/seed{seed}/rho{rho}_T{T}_slow_anneal.log",
        lammps="results/logs/md/phi{phi}_sigma{sigma}/seed{seed}/rho{rho}_T{T}_slow_anneal.lammps.log",
    benchmark:
        "results/benchmarks/md/phi{phi}_sigma{sigma}/seed{seed}/rho{rho}_T{T}_slow_anneal.tsv"
    conda:
        "../../envs/md.yaml"
    threads: 1
    resources:
        mem_mb=MD["mem_mb"],
        runtime=MD["runtime_minutes"],
    params:
        n=lambda wildcards: MD_N[wildcards.rho],
        work="results/md/phi{phi}_sigma{sigma}/seed{seed}/work_rho{rho}_T{T}_slow_anneal",
        anneal_rate=MD["anneal_rate"] * MD["anneal_check_factor"],
    script:
        "../scripts/md_run.py"


# bisect: T_cl of one potential, density and seed by bisection on one shared anneal, its LAMMPS
# runs in sequence (each temperature depends on the labels before it), one run file per production
# and boundary.nc in one folder (docs/design.md "MD by bisection")
MD_CHECK_N = {int(s["n_particles"]) for s in MD["anneal_check"]}


rule md_bisect:
    input:
        lammps_in="results/md/phi{phi}_sigma{sigma}/in.lmp",
        table="results/md/phi{phi}_sigma{sigma}/pair.table",
    output:
        directory("results/md/phi{phi}_sigma{sigma}/seed{seed}/rho{rho}"),
    log:
        "results/logs/md/phi{phi}_sigma{sigma}/seed{seed}/rho{rho}_bisect.log",
    benchmark:
        "results/benchmarks/md/phi{phi}_sigma{sigma}/seed{seed}/rho{rho}_bisect.tsv"
    conda:
        "../../envs/md.yaml"
    threads: MD["threads"]
    resources:
        mem_mb=MD["mem_mb"],
        runtime=MD["runtime_minutes"],
    params:
        n=lambda wildcards: MD_N[wildcards.rho],
        anneal_check_factor=lambda wildcards: (
            MD["anneal_check_factor"] if MD_N[wildcards.rho] in MD_CHECK_N else None
        ),
        classifier=MD["classifier"],
        stage=stage_params(config, "md_bisect"),
    script:
        "../scripts/md_bisect.py"


# one state diagram per potential and seed replica (the claims take the error of (g) between them)
rule md_state:
    input:
        runs=(
            []
            if MD_BISECT
            else expand(
                "results/md/phi{{phi}}_sigma{{sigma}}/seed{{seed}}/{run}.nc",
                run=MD_RUNS,
            )
        ),
        slow=(
            []
            if MD_BISECT
            else expand(
                "results/md/phi{{phi}}_sigma{{sigma}}/seed{{seed}}/{run}_slow_anneal.nc",
                run=MD_CHECKS,
            )
        ),
        bisections=(
            expand(
                "results/md/phi{{phi}}_sigma{{sigma}}/seed{{seed}}/rho{rho}", rho=MD_N
            )
            if MD_BISECT
            else []
        ),
    output:
        "results/md/phi{phi}_sigma{sigma}/seed{seed}/state.nc",
    log:
        "results/logs/md/phi{phi}_sigma{sigma}/seed{seed}/state.log",
    conda:
        "../../envs/forcespace.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        stage=stage_params(config, "md_state"),
    script:
        "../scripts/md_state.py"


TARGETS.extend(
    f"results/md/{key}/seed{seed}/state.nc" for key in MD_KEYS for seed in MD_SEEDS
)


# no MD seeds (md.seeds: []): no MD runs and no Fig. 10
if MD_SEEDS:

    # Fig. 10: per potential the state diagram of the first seed (the replica its snapshots come from),
    # with the points whose label differs in another replica marked and the S(q) peak as the mean
    # over the replicas
    rule figure_md_state:
        input:
            states=expand(
                "results/md/{key}/seed{seed}/state.nc", key=MD_KEYS, seed=MD_SEEDS
            ),
            # bisect: the folders of the snapshots' bisections (the run is T{T}.nc inside)
            snapshots=(
                expand(
                    "results/md/{key}/seed{seed}/{run}",
                    key=MD_KEYS,
                    seed=MD_SEEDS[0],
                    run=[r.split("_T")[0] for r in MD_SNAPSHOTS],
                )
                if MD_BISECT
                else expand(
                    "results/md/{key}/seed{seed}/{run}.nc",
                    key=MD_KEYS,
                    seed=MD_SEEDS[0],
                    run=MD_SNAPSHOTS,
                )
            ),
        output:
            figure_report(
                figure("fig10_md_state"),
                caption="../report/fig10_md_state.rst",
                category="Force-space MD",
            ),
        log:
            "results/logs/figures/fig10_md_state.log",
        conda:
            "../../envs/forcespace.yaml"
        threads: 1
        resources:
            mem_mb=2000,
            runtime=10,
        params:
            n_seeds=len(MD_SEEDS),
            n_snapshots=len(MD_SNAPSHOTS),
            snapshot_files=(
                [f"T{r.split('_T')[1]}.nc" for r in MD_SNAPSHOTS]
                if MD_BISECT
                else None
            ),
        script:
            "../scripts/figure_md_state.py"

    TARGETS.extend(figure("fig10_md_state"))
