"""The paper's claims tested on the workflow's own files: a statistic, its error, a fixed test and a
verdict per claim (docs/claims.md).

- `statistics`: the claim statistics as small functions on arrays (non-Gaussianity, weighted lines,
  relative differences, window means of V* - V*_null, systematic errors, clustering temperatures);
- `curves`: claims c and d from each snapshot's MST lengths, with block-bootstrap errors over
  snapshots (integrated distance over its noise floor, the dip and hump of -d ln N_c/ds*);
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
