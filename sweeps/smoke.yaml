# CI grid: 2 x 2 state points, small N, short strain. Merged over config.yaml:
#   snakemake --cores 2 --configfile sweeps/smoke.yaml
simulate:
  phi: [0.76, 0.8]
  sigma: [0.5, 5]
  n_particles: 64
  strain: 0.6
  transient_strain: 0.2
  snapshot_interval: 0.2
  max_wall_minutes: 3
rheology:
  transient_strain: 0.2
