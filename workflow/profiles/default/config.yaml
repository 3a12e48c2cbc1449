# Default local profile: `snakemake --workflow-profile workflow/profiles/default`
cores: 2
rerun-incomplete: true
printshellcmds: true
keep-going: false
default-resources:
  mem_mb: 2000
  runtime: 60
