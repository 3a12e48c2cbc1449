# Default sweep: every figure of the paper at laptop size (`snakemake --cores 2`).
# Every key is documented in workflow/schemas/config.schema.yaml and in the README.

simulate:
  phi: [0.76, 0.78, 0.8]
  sigma: [0.5, 2, 10]
  n_particles: 500
  strain: 4.0
  transient_strain: 1.0
  sample_interval: 0.01
  snapshot_interval: 0.25
  seed: 1
  max_wall_minutes: 20
  mem_mb: 2000
  runtime_minutes: 60

rheology:
  transient_strain: 1.0
  weighting: time
  block_tau_factor: 5.0
  min_blocks: 5
  thickening_sigma_min: 0.3
  thickening_sigma_max: 10.0
  thickening_mode: rising
  dst_sigmas: 2.0
  fit_error_scaling: birge
  fit_on_failure: note
  paper_sigma_star: 0.78
  paper_alpha_0: 0.102
  paper_alpha_mu: 0.173
  pdf_phi: [0.77, 0.8]
  pdf_phi_fallback: nearest
  pdf_bins: 40
  pdf_range: 5.0
  pdf_min_samples: 20
  bootstrap_samples: 1000
  bootstrap_seed: 1
