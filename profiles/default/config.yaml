# Default workflow profile: Snakemake applies it to every `snakemake` run started here (it looks
# for profiles/default/ beside the Snakefile and in the working directory; `--workflow-profile
# none` skips it, another `--workflow-profile` such as workflow/profiles/slurm replaces it).
cores: 2
rerun-incomplete: true
printshellcmds: true
keep-going: false
default-resources:
  mem_mb: 2000
  runtime: 60
# Snakemake's default, 100/1s, wakes the scheduler every second, and each wake stats the inputs of
# every ready job: in the 621-job paper study (sweeps/paper.yaml) that took 42 % of one of the two
# cores while jobs waited for cores. A finished job still wakes it at once.
max-jobs-per-timespan: 1000/60s
