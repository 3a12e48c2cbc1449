# Shared helpers: the (phi, sigma) grid, file names, and the list of final targets.
import itertools


def fmt(x):
    """Number as it appears in file names: 0.78 -> '0.78', 2.0 -> '2'."""
    return f"{float(x):g}"


SIM = config["simulate"]
STATES = [
    (fmt(phi), fmt(sigma)) for phi, sigma in itertools.product(SIM["phi"], SIM["sigma"])
]
STATE_KEYS = [f"phi{phi}_sigma{sigma}" for phi, sigma in STATES]


wildcard_constraints:
    phi=r"[0-9.]+",
    sigma=r"[0-9.e+-]+",


def figure(stem):
    return [f"results/figures/{stem}.png", f"results/figures/{stem}.pdf"]


# stage families append their final outputs here
TARGETS = []


def all_targets():
    return TARGETS
