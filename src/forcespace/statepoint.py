"""The key of a state point (phi, sigma), shared by every stage that groups or matches runs.

A step-up run's phi comes from the radii and box of the run below it and carries round-off
(0.7899999999999999 for 0.79), and file names use %g, so runs are matched on phi and sigma rounded
to DECIMALS, never on the floats themselves.
"""

DECIMALS = 6


def state_key(phi, sigma) -> tuple[float, float]:
    """(phi, sigma) rounded to DECIMALS: equal for the runs of one state point. phi dimensionless, sigma in
    sigma0."""
    return round(float(phi), DECIMALS), round(float(sigma), DECIMALS)
