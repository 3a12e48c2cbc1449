# conda environment of the LAMMPS rules (md, md_slow_anneal; `--sdm conda`): forcespace, whose
# `python -m forcespace md-run` the rules run, plus LAMMPS; md-run finds conda-forge's executable
# (`lmp_serial`, or `lmp_mpi` in an MPI build) on the environment's PATH at run time.
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11
  - numpy=2.4.6
  - scipy=1.17.1
  - numba=0.68.1
  - xarray=2026.9.0
  - netcdf4=1.7.5
  - pandas=3.1.2
  - matplotlib-base=3.11.2
  - jsonschema=4.26.0
  - pyyaml=6.0.4
  - scikit-sparse=0.4.16  # CHOLMOD for the simulator
  - lammps=2024.08.29
  - pip
  - pip:
      - -e ../
