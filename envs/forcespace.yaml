# conda environment of every forcespace rule but the LAMMPS ones (used with `--sdm conda`; the default path is pip).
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
  - pip
  - pip:
      - -e ../
