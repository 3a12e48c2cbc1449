# Default sweep: every figure of the paper at laptop size (`snakemake --cores 2`).
# Every key is documented in workflow/schemas/config.schema.yaml and in the README.

simulate:
  # with ab2, disp_max 0.02 and strain 8 (commit a7ce2c7, AMD EPYC, load 2-3): 660 CPU s for the
  # 20 runs, 418 for the 28 MD runs, 18.6 min for `make run` on a fresh clone (install included);
  # strain 6 and the MD at N = 1000 and 2000 only (the N = 4000 runs were 60 % of the MD's CPU)
  # for a make run of about 12 minutes (benchmarks/make_run.py); phi 0.8 at sigma >= 5 jams
  phi: [0.76, 0.77, 0.78, 0.8]
  sigma: [0.5, 1, 2, 5, 10]
  n_particles: 500
  strain: 6.0
  transient_strain: 1.0
  sample_interval: 0.01
  snapshot_interval: 0.5
  seed: 1
  max_wall_minutes: 30  # a safety net only: a run that reaches it is truncated, not jammed
  checkpoint_minutes: 3
  method: ab2
  disp_max: 0.02  # the default step: docs/physics.md "Time stepping", benchmarks/README.md "Step error"
  solver: auto
  lubrication_model: tangential
  repulsion_scaled: true
  jam_viscosity: 100000
  mem_mb: 2000
  runtime_minutes: 60

rheology:
  transient_strain: 1.0
  weighting: time
  block_tau_factor: 5.0
  min_blocks: 3
  thickening_sigma_min: 0.5
  thickening_sigma_max: 10.0
  dst_sigmas: 2.0
  fit_error_scaling: birge
  fit_on_failure: note
  paper_sigma_star: 0.78
  paper_alpha_0: 0.102
  paper_alpha_mu: 0.173
  pdf_phi: [0.77, 0.8]
  pdf_phi_fallback: nearest
  pdf_weighting: sample
  pdf_bins: 40
  pdf_range: 5.0
  pdf_min_samples: 20
  bootstrap_samples: 1000
  bootstrap_seed: 1

tiling:
  max_unplaced_force_fraction: 0.05
  figure_phi: 0.78
  figure_sigma: 2
  figure_snapshot: -1
  mem_mb: 2000
  runtime_minutes: 20

clusters:
  s_real: {min: 0.0, max: 4.0, count: 401}
  s_force: {min: 0.0, max: 3.0, count: 601}
  smoothing_real: 0.03
  smoothing_force: 0.05
  figure_phi: [0.76, 0.8]
  mem_mb: 2000
  runtime_minutes: 20

md:
  potentials:
    - {phi: 0.8, sigma: 2}
    - {phi: 0.76, sigma: 2}
  box: [100.0, 100.0]
  n_particles: [1000, 2000]  # the paper's 1000-8000: sweeps/paper.yaml
  temperatures: [0.25, 0.4, 0.6, 1.0]
  t_start: 2.0
  anneal_rate: 0.01
  production_steps: 10000
  timestep: 0.005
  tdamp: 0.5
  dump_interval: 1000
  thermo_interval: 200
  # one replica (claim (g) needs two or more, sweeps/paper.yaml): measured (2-core machine, loaded),
  # one potential's 12 runs + 2 anneal checks take 233 CPU s (3.4 s at N = 1000, T* = 1 to 40 s at
  # N = 4000, T* = 0.25), so each seed adds about 8 CPU min for the two potentials (4 min of make run)
  seeds: [1]
  cutoff: 4.0
  cutoff_tail: 0.01
  fit_statuses: [ok, at_bound, unresolved]
  table_points: 4000
  table_r_min: 0.6
  table_spacing: r
  skin: 0.3
  classifier:
    cutoff: first_minimum
    size_ratio_threshold: 2.0
    s_q_threshold: 2.0
    n_sigmas: 2.0
    null_frames: 20
    null_seed: 1
    q_max: 3.0
    q_bin: 0.25
    spanning_threshold: 0.5
    n_blocks: 5
  snapshots:
    - {n_particles: 2000, temperature: 0.25}
    - {n_particles: 2000, temperature: 1.0}
  anneal_check:
    - {n_particles: 2000, temperature: 0.25}
    - {n_particles: 2000, temperature: 0.6}
  anneal_check_factor: 0.5
  # where the temperatures are: grid (md.temperatures at every density) or bisect (md.bisect)
  t_placement: grid
  bisect:
    coarse: [0.2, 0.4, 0.8, 1.5]
    ladder_step: 0.025
    resolution: 0.05
    block_steps: 12500
    min_steps: 25000
    max_steps: 100000
    settle_n_sigmas: 2.0
  threads: 1
  mem_mb: 1000
  runtime_minutes: 30

coarse:
  # the first is primary (the paper's); 0.2 is where the l_bin rule (claims.l_bin) falls on the quick
  # run; more form the claims l_bin table (sweeps/paper.yaml, sweeps/claims.yaml: 0.2-1.5); each adds
  # a coarse and a potential job per state
  l_bin: [1.1, 0.2]
  seed: 1
  mem_mb: 1000
  runtime_minutes: 10

potential:
  dh: 0.05
  h_max: 5.0
  bootstrap_samples: 200
  bootstrap_seed: 1
  null_seed: 1
  null_realizations: 20
  fit:
    h_min: null
    h_max: 4.0
    initial: {eps: null, s: null, A: 0.5, h0: null, w: null}
    lower: {eps: 0.001, s: null, A: -20.0, h0: null, w: null}  # null: a multiple of l_bin
    upper: {eps: 50.0, s: 5.0, A: 20.0, h0: 8.0, w: 3.0}
    max_evaluations: 2000
    h0_starts: 4
    bump_delta_chi2_min: 11.34
    on_failure: note
  q_max: 10.0
  n_q: 401
  fourier_cut: null
  lowq_q_max: 0.5
  lowq_stability_q_max: [0.3, 0.4, 0.5, 0.6, 0.8]
  figures:
    fig08_phi: null
    fig08_sigma: null
    fig08_snapshot: 0
    fig09_h_max: null
    fig11_q_max: 6.0
    fig11_q_low_max: 1.0
  mem_mb: 2000
  runtime_minutes: 20

claims:
  # thresholds fixed before a study runs (docs/claims.md, statistics version 3); the
  # default grid is the quick tier, so most claims come out "not resolved" or name what they lack
  tier: quick
  n_sigmas: 2.0
  phi_cst: 0.76
  phi_dst: 0.8
  phi_pdf_cst: 0.77
  paper_phi_c: 0.785
  phi_tolerance: 0.01
  beta_slope_min: 1.0
  dst_sigma_min: 2.0
  pdf_min_difference: 0.5
  real_space_max_dilation: 1.0
  force_space_min_excess: 0.02
  bootstrap_samples: 200
  bootstrap_block: 2
  bootstrap_seed: 1
  hump_s_min: 0.05
  hump_s_max: 2.5
  hump_tail_fraction: 0.01
  hump_min_depth: 0.5
  hump_min_contrast: 0.1
  hump_min_shift: 0.05
  shoulder_x_min: 1.55  # h*/l_bin: the window follows the coarse-graining scale
  shoulder_x_max: 2.1
  shoulder_min_excess: 0.1
  l_bin: rule  # the plateau bottom of N_c(s*), nearest coarse.l_bin; 1.1 for the paper's own
  c2_relative_change: 0.1
  md_min_shift: 0.05
  min_snapshots: 5
