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
