# The claims study (record in docs/reproduction/): every claim of the paper tested on this
# workflow's own simulations, sized to about 3 hours on a 2-core machine. Merged over config.yaml:
#   snakemake --cores 2 --configfile sweeps/claims.yaml
# N = 500 and strain 20 (the paper: N = 2000): the statistics of a state point grow with N x strain
# (vertices per snapshot ~ 2N, independent snapshots ~ strain) while the cost grows as N^1.4 x strain,
# so a smaller, longer run buys the same statistics for less; measured here, a first try at
# N = 1000 ran at 50 CPU s per unit strain (loaded machine), 5 core-hours for this grid. A larger N
# costs more per unit of error: errors fall as N^-1/2 (self-averaging) while the cost per step grows
# as N^1.4 (benchmarks/simulator.py, table "scaling"), but it shifts the PDF measure of claim (b).
# Contact model: today's (kn = 200 sigma/sigma0, kt = kn/2, mu = 1), whose largest overlaps stay
# below the paper's 3 % of a (docs/contact_model.md); phi = 0.79 added between the paper's 0.78 and
# 0.80 because this model's frictional jamming point phi_J^mu is near 0.79.
simulate:
  phi: [0.76, 0.77, 0.78, 0.79, 0.8]
  sigma: [0.5, 1, 2, 5, 10, 20]
  n_particles: 500
  strain: 20.0
  transient_strain: 1.0
  snapshot_interval: 0.25
  max_wall_minutes: 120  # a safety net only
  checkpoint_minutes: 3
  runtime_minutes: 180
rheology:
  transient_strain: 1.0
  pdf_phi: [0.77, 0.8]
clusters:
  figure_phi: [0.76, 0.8]
md:
  potentials:
    - {phi: 0.8, sigma: 2}
    - {phi: 0.76, sigma: 2}
  n_particles: [1000, 2000, 4000]
  temperatures: [0.25, 0.4, 0.6, 1.0]
  production_steps: 20000
  dump_interval: 2000
coarse:
  l_bin: [1.1, 0.2, 0.3, 0.5, 0.8, 1.5]  # the claims l_bin table (e, f); the first is primary
claims:
  tier: study v2 (N = 500, strain 20)  # statistics version 2; v1 is the record in docs/reproduction
