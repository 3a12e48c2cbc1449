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
