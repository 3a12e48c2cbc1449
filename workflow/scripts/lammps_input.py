"""Rule `lammps_input`: in.lmp and pair.table from one fitted potential.nc."""

from pathlib import Path

from _common import logged, run_stage, stage_args

with logged(snakemake):
    run_stage(
        [
            "lammps-input", snakemake.input[0],
            "--out-dir", str(Path(snakemake.output.lammps_in).parent),
            *stage_args("lammps_input", snakemake.params.stage),
        ]
    )  # fmt: skip
