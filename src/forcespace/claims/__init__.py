"""The paper's claims tested on the workflow's own files: a statistic, its error, a fixed test and a
verdict per claim (docs/claims.md).

- `statistics`: the claim statistics as small functions on arrays (non-Gaussianity, weighted lines,
  curve distances, the force-space plateau, the V* shoulder, MD label changes);
- `verdict`: rows, the interval test against a threshold and the three verdicts;
- `inputs`: reading and validating the workflow's files, grouped by state point;
- `settings`: the tests' thresholds (the config's `claims` section);
- `states`: which state points a claim uses, and the not-resolved row naming what is missing;
- `claim_rheology` (a, b), `claim_clusters` (c, d), `claim_potential` (e, f), `claim_md` (g): the
  paper's claims, each from its files;
- `paper`: the claims in order, their statements, `evaluate`;
- `report`: claims.nc, claims.md and the HTML table of the Snakemake report;
- `cli`: the stage `python -m forcespace claims`.
"""
