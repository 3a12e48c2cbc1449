# The paper's protocol (Sec. II): N = 2000, the paper's contact rule (kn tuned in
# the transient so that the largest overlap approaches 3 % of a, then frozen), phi 0.76-0.80,
# sigma/sigma0 0.5-100, step-up: each stress starts from the state of the next lower flowing
# stress after its first segment (strain L = segment_strain), which a raised strain does not move
# (docs/design.md "Strain segments"). Why step-up (docs/finite_size.md): at phi 0.80, sigma 5 it flowed in 1 of 3 seeds at
# N = 500 where the random start flowed in none, and in both seeds at N = 2000; it also orders the
# stresses of a phi as a Snakemake dependency (one chain per phi on a cluster).
#   snakemake --workflow-profile workflow/profiles/slurm --configfile sweeps/paper.yaml
# One seed per run of the workflow (simulate.seed); sweeps/paper_study.py runs it for several seeds.
# Cost, measured in the finite-size study (docs/finite_size.md; CPU s per unit strain at N = 2000, tuned kn, step-up, on a
# shared 2-core AMD EPYC VM at load 3-13): phi 0.80 at sigma 2: 55, at sigma 5: 215 (both seeds flow
# to strain 3); at phi 0.78, sigma 2: 24 (benchmarks/README.md, LF_DEM side by side). Budget per
# seed: the 24 runs at phi 0.76-0.78 at about 50 CPU s per strain, the 16 at 0.79-0.80 at 55-215
# (those that jam stop within about 0.1-1 strain), so (10 + 1) strain x 40 runs is about 7
# CPU-hours per seed, 14 for two: about 7 hours of a 2-core machine, one core per run.
simulate:
  phi: [0.76, 0.77, 0.78, 0.79, 0.8]
  sigma: [0.5, 1, 2, 5, 10, 20, 50, 100]
  n_particles: 2000
  strain: 11.0
  transient_strain: 1.0
  contact_stiffness: tuned
  overlap_target: 0.03
  # the target refers to the paper's production (strain 11 - transient 1), not the run's strain:
  # a raised strain extends the runs instead of rerunning them
  overlap_production_strain: 10.0
  start: step_up
  # the force-space inputs of claims (d)-(f) decorrelate in 0.04-0.06 strain at N = 2000, so a
  # snapshot every 0.1 halves their error per CPU-hour against 0.5; samples every 0.01 (the
  # default) already resolve the time series (benchmarks/README.md "decorrelation.py")
  snapshot_interval: 0.1
  # near jamming the default step bound (ab2: dt <= 0.5 tau_n) gave eta_r up to 11 % above a step
  # half as long in a new user's trial at (0.80, 5): these states run at the smaller step, which
  # costs 1.7x on them (docs/jam_protocol.md "The step near jamming")
  near_jamming:
    tau_fraction: 0.25
    states:
      - {phi: 0.79, sigma: 10}
      - {phi: 0.79, sigma: 20}
      - {phi: 0.79, sigma: 50}
      - {phi: 0.79, sigma: 100}
      - {phi: 0.8, sigma: 5}
      - {phi: 0.8, sigma: 10}
      - {phi: 0.8, sigma: 20}
      - {phi: 0.8, sigma: 50}
      - {phi: 0.8, sigma: 100}
  max_wall_minutes: 600
  mem_mb: 4000
  runtime_minutes: 720
rheology:
  transient_strain: 1.0
md:
  potentials:
    - {phi: 0.8, sigma: 2}
    - {phi: 0.76, sigma: 2}
  # three replicas for the error of claim (g) between seeds (from two it is uncertain by 71 %, from
  # three by 50 %), seeds 2 apart (the schema). The paper's six densities 0.1-0.8 (N 1000-8000 in
  # the 100 x 100 box). T_cl by bisection (md.t_placement bisect, docs/design.md "MD by
  # bisection"): one anneal per (potential, density, seed), productions at the coarse temperatures
  # and the bracket's halvings, as long as each label needs; the auto cutoff. On the first cut's
  # grid it gives the fixed grid's T_cl within errors at 0.17 (N 1000) and 0.13 (N 2000) of its
  # CPU seconds (benchmarks/README.md "md_cost.py", which prices the paper's six densities x 3
  # seeds x 2 potentials; the fixed grid's about 35 CPU-hours).
  # The fixed grid (t_placement grid) runs md.temperatures at every density.
  seeds: [1, 3, 5]
  n_particles: [1000, 2000, 3000, 4000, 6000, 8000]
  temperatures: [0.2, 0.25, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.5]
  anneal_rate: 0.002
  production_steps: 100000
  dump_interval: 2500
  cutoff: auto
  t_placement: bisect
  bisect:
    coarse: [0.2, 0.4, 0.8, 1.5]
    ladder_step: 0.025
    resolution: 0.05
    block_steps: 12500
    min_steps: 25000
    max_steps: 100000
  # Fig. 10's snapshots and the slow-anneal check (the bracket's ends at N 2000) on the coarse grid
  snapshots:
    - {n_particles: 2000, temperature: 0.2}
    - {n_particles: 2000, temperature: 1.5}
  anneal_check:
    - {n_particles: 2000, temperature: 0.2}
  runtime_minutes: 240
coarse:
  l_bin: [1.1, 0.2, 0.3, 0.5, 0.8, 1.5]  # the claims l_bin table (e, f); the first is primary
claims:
  tier: paper
  # statistics v3's block of 1 strain (2 snapshots at the interval of 0.5 it was frozen with), the
  # real-space N_c's 0.2 decorrelation strain five times over
  bootstrap_block: 10
