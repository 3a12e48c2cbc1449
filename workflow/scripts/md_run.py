"""Rules `md` and `md_slow_anneal`: one NVT run under LAMMPS (`lmp` found at run time, in this
job's environment), seeded by the seed replica of its path, its dump and log turned into the run's
netCDF file."""

from _common import logged, run_stage

p = snakemake.params
with logged(snakemake):  # the rule's first log (screen); LAMMPS writes its own log
    run_stage(
        [
            "md-run", snakemake.input.lammps_in,
            "--table", snakemake.input.table,
            "--n-particles", p.n,
            "--temperature", snakemake.wildcards.T,
            "--seed", snakemake.wildcards.seed,
            *(["--anneal-rate", p.anneal_rate] if p.anneal_rate is not None else []),
            "--log", snakemake.log.lammps,
            "--work", p.work,
            "--out", snakemake.output[0],
        ]
    )  # fmt: skip
