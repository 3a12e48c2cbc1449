# CI grid: 2 x 2 state points, small N, short strain. Merged over config.yaml:
#   snakemake --cores 2 --configfile sweeps/smoke.yaml   (or `make smoke`)
# It runs in its own working directory, never in the default run's results/.
workdir: .test/smoke
simulate:
  phi: [0.76, 0.8]
  sigma: [0.5, 5]
  n_particles: 64
  strain: 0.6
  transient_strain: 0.2
  snapshot_interval: 0.2
  max_wall_minutes: 10
rheology:
  transient_strain: 0.2
md:
  potentials:
    - {phi: 0.8, sigma: 5}
    - {phi: 0.76, sigma: 5}
  box: [30.0, 30.0]
  n_particles: [200]
  temperatures: [0.4, 1.5]
  anneal_rate: 0.1
  production_steps: 2000
  dump_interval: 500
  thermo_interval: 50
  seeds: [1, 3]  # two replicas, so CI runs claim (g)'s error between seeds (6 more tiny runs)
  snapshots:
    - {n_particles: 200, temperature: 0.4}
  anneal_check:
    - {n_particles: 200, temperature: 0.4}
coarse:
  l_bin: [1.1, 0.2]  # two: the claims l_bin table's path (0.2 where the l_bin rule falls), at a fraction of the cost
claims:
  tier: smoke
