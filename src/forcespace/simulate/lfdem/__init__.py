"""LF_DEM interop: its runs and configurations read into our files, and our stress in its groups.

The engine (`forcespace.simulate`) knows nothing of LF_DEM's files; this package depends on the
engine, never the other way round.

- `files`: LF_DEM's text files as written (data_, par_, int_, st_, the parameter file).
- `importer`: an LF_DEM run -> a sim.nc (`import_lfdem`, the `import-lfdem` command).
- `conf`: an LF_DEM initial configuration -> a configuration file (`import-lfdem --conf`).
- `balance`: an imported snapshot's force balance against LF_DEM's one-body drag.
- `stress`: LF_DEM's stress groups (contact, dashpot, hydro, repulsion) of any snapshot.
"""
