# Shared helpers: the (phi, sigma) grid, file names, the list of final targets, and the per-job
# params of every stage (workflow/scripts/_common.py: the one table from config key to flag).
import itertools
import os
import sys

# beside this file, wherever the including Snakefile lives (a test includes the rules from elsewhere)
sys.path.insert(0, os.path.join(str(workflow.current_basedir), "..", "scripts"))
from _common import check_config, stage_params

# every config key is a stage's flag or a grid, resource or figure key: an unknown one stops here
check_config(config)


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


def lower_stress_runs(wildcards):
    """start step_up: the runs at the same phi (and seed) and every lower stress of the grid; the
    highest of them that flowed starts this one (a dependency, so every scheduler runs the stresses
    of a phi in order). start random: none."""
    if SIM["start"] != "step_up":
        return []
    below = sorted(s for s in SIM["sigma"] if float(s) < float(wildcards.sigma))
    return [f"results/sim/phi{wildcards.phi}_sigma{fmt(s)}.nc" for s in below]


def figure(stem):
    return [f"results/figures/{stem}.png", f"results/figures/{stem}.pdf"]


# stage families append their final outputs here
TARGETS = []


def all_targets():
    return TARGETS
