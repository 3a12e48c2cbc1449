"""Rheology (paper Sec. II A, B; Figs. 1-3): time averages with errors, flow curves, the mean-field model
and flow-state diagram, strain-rate distributions.

- `averages`: autocorrelation time, block averages with errors, time weights of samples;
- `flowcurve`: per-run averages after the transient into flowcurve.nc (jammed / short runs flagged);
- `meanfield`: the Wyart-Cates model, DST envelope (closed form), shear jamming, phi_C, the weighted fit,
  the thickening exponent beta and the DST verdict;
- `statediagram`: meanfield.nc (fit, paper-constrained fit, verdicts, diagram lines, exclusions);
- `pdf`: strain-rate PDFs with counting errors, skewness and kurtosis with block-bootstrap errors;
- `synthetic`: sim.nc runs with known statistics for tests and demonstrations;
- `cli`: the commands `flowcurve`, `meanfield`, `shear-rate-pdf` of `python -m forcespace`;
- `plot`: Figs. 1, 2, 3.
"""
