# A study that grows (studies/paper/README.md, sweeps/paper_study.py): `snakemake --profile
# profiles/study`, on top of the workflow profile profiles/default. A study's runs are rerun for
# what changes their numbers, not for new modification times of the code: a fresh clone, a merge or
# an edit of workflow/scripts/simulate.py gives the scripts new times, which Snakemake's default
# "code" trigger takes for a change, rerunning every segment of every run. The store's fingerprint
# of the simulator's numerics guards what that trigger would (store-import refuses a store this
# simulator would not reproduce, by run); params (every config value a job's output depends on),
# input (a changed input set) and mtime (a newer input) still rerun what they change.
rerun-triggers: [mtime, params, input]
