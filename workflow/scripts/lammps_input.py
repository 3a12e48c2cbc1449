"""Rule `lammps_input`: in.lmp and pair.table from one fitted potential.nc."""

from pathlib import Path

from _common import logged, run_stage

md = snakemake.params.md
with logged(snakemake):
    run_stage(
        [
            "lammps-input", snakemake.input[0],
            "--out-dir", str(Path(snakemake.output.lammps_in).parent),
            "--box", *md["box"],
            "--n-particles", *md["n_particles"],
            "--temperatures", *md["temperatures"],
            "--t-start", md["t_start"],
            "--anneal-rate", md["anneal_rate"],
            "--production-steps", md["production_steps"],
            "--timestep", md["timestep"],
            "--tdamp", md["tdamp"],
            "--dump-interval", md["dump_interval"],
            "--thermo-interval", md["thermo_interval"],
            "--seed", md["seed"],
            "--cutoff", md["cutoff"],
            "--table-points", md["table_points"],
            "--table-r-min", md["table_r_min"],
            "--table-spacing", md["table_spacing"],
            "--skin", md["skin"],
        ]
    )  # fmt: skip
