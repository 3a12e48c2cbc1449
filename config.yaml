# The default run: every figure of the paper at laptop size (`make run`, or `snakemake --cores 2`).
# This file holds what the run chooses: its grid and its model. Every other key takes its default
# from the schema (workflow/schemas/config.schema.yaml); docs/config.md lists every key with its type,
# range, default and meaning. A sweep given with `--configfile` (sweeps/*.yaml) is merged over it.

simulate:
  # the grid: 4 x 5 state points of N = 500 to strain 6, for a `make run` of about 12 minutes on
  # 2 cores (benchmarks/make_run.py); phi 0.8 at sigma >= 5 jams
  phi: [0.76, 0.77, 0.78, 0.8]
  sigma: [0.5, 1, 2, 5, 10]
  n_particles: 500
  strain: 6.0
  snapshot_interval: 0.5
  # the model: kn scaled with the stress, each run from a random configuration
  # (docs/contact_model.md; sweeps/paper.yaml tunes kn to the paper's 3 % overlap, from step-up starts)
  contact_stiffness: scaled
  kn_per_sigma: 200.0
  start: random
  max_wall_minutes: 30  # a safety net only: a run that reaches it is truncated, not jammed

md:
  # the potentials of phi 0.80 and 0.76 at sigma 2, at N = 1000 and 2000 (the paper's 1000-8000:
  # sweeps/paper.yaml), one seed replica (claim (g) needs two or more: sweeps/paper.yaml)
  potentials:
    - {phi: 0.8, sigma: 2}
    - {phi: 0.76, sigma: 2}
  n_particles: [1000, 2000]
  temperatures: [0.25, 0.4, 0.6, 1.0]
  seeds: [1]

coarse:
  # the first is primary (the paper's); 0.2 is where the l_bin rule (claims.l_bin) falls on this
  # run; more form the claims l_bin table (sweeps/paper.yaml, sweeps/claims.yaml)
  l_bin: [1.1, 0.2]

claims:
  # the quick tier: on this grid most claims come out "not resolved" or name what they lack
  tier: quick
