"""Force-space molecular dynamics (paper Sec. V, Fig. 10) with LAMMPS.

`table` writes the fitted potential as a `pair_style table` file, `inputs` the LAMMPS input
(command `lammps-input`), `runner` finds and runs `lmp` (`md-run`), `trajectory` turns a dump and
log into netCDF (`md-trajectory`), `state` classifies runs as clustered, non-clustered or
percolated (`md-state`); `cli` holds those commands and `plot` Fig. 10. LAMMPS units are `lj`
with lengths in h* and energies in the units of V*; temperatures and times are set from the well
depth eps_well of the potential.
"""
