"""The paper's claims tested on the workflow's own files: a statistic, its error, a fixed test and a
verdict per claim (docs/claims.md).

- `statistics`: the claim statistics as small functions on arrays (non-Gaussianity, weighted lines,
  curve distances, the force-space plateau, the V* shoulder, MD label changes);
- `verdict`: rows, the interval test against a threshold and the three verdicts;
- `inputs`: reading and validating the workflow's files, grouped by state point;
- `paper`: the claims (a)-(g) of the paper, each from its files, with its thresholds;
- `report`: claims.nc, claims.md and the HTML table of the Snakemake report;
- `cli`: the stage `python -m forcespace claims`.
"""
