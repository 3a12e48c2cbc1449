# The paper's grid (Sec. II): N = 2000, phi 0.76-0.80, sigma/sigma0 0.5-100, long strains.
# Sized for a cluster: snakemake --workflow-profile workflow/profiles/slurm --configfile sweeps/paper.yaml
simulate:
  phi: [0.76, 0.77, 0.78, 0.8]
  sigma: [0.5, 1, 2, 5, 10, 20, 100]
  n_particles: 2000
  strain: 30.0
  transient_strain: 5.0
  snapshot_interval: 0.5
  max_wall_minutes: 600
  mem_mb: 4000
  runtime_minutes: 720
rheology:
  transient_strain: 5.0
md:
  potentials:
    - {phi: 0.8, sigma: 2}
    - {phi: 0.76, sigma: 2}
  # three replicas for the error of claim (g) between seeds (from two it is uncertain by 71 %, from
  # three by 50 %), seeds 2 apart (the schema); scaled from the default grid's runs (0.09-0.9 ms per
  # step at N = 1000-4000), about 4 CPU hours per potential and seed, 23 for the three, the longest
  # run (N = 8000, T* = 0.2) about 15 min
  seeds: [1, 3, 5]
  n_particles: [1000, 2000, 3000, 4000, 6000, 8000]
  temperatures: [0.2, 0.25, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.5]
  anneal_rate: 0.002
  production_steps: 100000
  dump_interval: 5000
  runtime_minutes: 240
coarse:
  l_bin: [1.1, 0.3, 0.5, 0.8, 1.5]  # the claims l_bin table (e, f); the first is primary
claims:
  tier: paper
