# SLURM profile (snakemake-executor-plugin-slurm 2.8.0, pinned in requirements.txt):
#   snakemake --workflow-profile workflow/profiles/slurm --configfile sweeps/paper.yaml
# Per-rule threads, mem_mb and runtime come from the rules (simulations from config `simulate`).
executor: slurm
jobs: 100
latency-wait: 30
rerun-incomplete: true
retries: 1
# sacct hangs where a site has no accounting database; squeue works everywhere
slurm-status-command: squeue
slurm-no-account: true
slurm-init-seconds-before-status-checks: 5
default-resources:
  slurm_partition: debug
  mem_mb: 2000
  runtime: 60
  cpus_per_task: 1
set-threads:
  simulate: 1
