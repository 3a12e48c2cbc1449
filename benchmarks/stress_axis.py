"""The paper's stress axis: sigma* of every fit variant, and the axis factor c.

On the claims study's flow curves (N = 500, strain 20, seed 1; eta_r over strain 1-20 with block
errors, from that study's rheology/flowcurve.nc (sweeps/claims.yaml) at phi = 0.76, 0.77 and
0.80, which flow at every stress there; 0.78 and 0.79 are left out), the Wyart-Cates fit
(forcespace.rheology.meanfield.fit_meanfield) is made in several ways: all five parameters free; the
paper's procedure (phi = 0.76 alone, alpha^0 = 0.102 and alpha^mu = 0.173 held, sigma* and the
jamming fractions fitted); the paper's alphas over every phi; and the data with every particle
stress divided by c (sigma -> sigma / c, eta_r - 1 -> (eta_r - 1) / c: the monolayer counted as a
3D slab of thickness c a, docs/physics.md "The paper's stress axis"). Seconds; --quick is the same.

    .venv/bin/python benchmarks/stress_axis.py
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

import numpy as np

from forcespace.rheology.meanfield import PAPER, PARAMETERS, fit_meanfield

ROOT = Path(__file__).resolve().parents[1]


#: phi, sigma/sigma0, eta_r, block error (the claims study's flowcurve.nc, strain 1-20)
STUDY = np.array(
    [
        [0.76, 0.5, 41.8, 0.9], [0.76, 1, 52.8, 0.96], [0.76, 2, 96.4, 2.7], [0.76, 5, 204, 5.6],
        [0.76, 10, 344, 11], [0.76, 20, 446, 17], [0.77, 0.5, 50.5, 0.68], [0.77, 1, 67.9, 1.4],
        [0.77, 2, 129, 3.4], [0.77, 5, 315, 10], [0.77, 10, 537, 17], [0.77, 20, 797, 28],
        [0.8, 0.5, 128, 2.5], [0.8, 1, 195, 4.3], [0.8, 2, 633, 19],
    ]
)  # fmt: skip
PAPER_ALPHAS = {"alpha_0": PAPER["alpha_0"], "alpha_mu": PAPER["alpha_mu"]}


def row(label, phi, sigma, eta, err, fixed=None):
    fit = fit_meanfield(phi, sigma, eta, err, fixed=fixed)
    cells = [
        f"{v:.4g} ± {e:.2g}" if e > 0 else f"{v:.4g} (held)"
        for v, e in zip(fit.parameters, fit.err, strict=True)
    ]
    return f"| {label} | " + " | ".join(cells) + f" | {fit.chi2_reduced:.3g} |"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="the same (the fits take seconds)")
    ap.parse_args(argv)
    warnings.simplefilter("ignore", RuntimeWarning)
    phi, sigma, eta, err = STUDY.T
    at = phi == 0.76
    lines = ["| fit | " + " | ".join(PARAMETERS) + " | chi2_red |", "|---" * (len(PARAMETERS) + 2) + "|"]
    lines.append(row("all free, phi 0.76, 0.77, 0.80", phi, sigma, eta, err))
    lines.append(
        row("paper's procedure: phi 0.76, paper's alphas", phi[at], sigma[at], eta[at], err[at], PAPER_ALPHAS)
    )
    lines.append(row("paper's alphas, every phi", phi, sigma, eta, err, PAPER_ALPHAS))
    for c in (2.0, 2.27, 2.5, 2.8, 3.0):
        s, e, de = sigma / c, 1 + (eta - 1) / c, err / c
        lines.append(row(f"particle stress / {c}: all free", phi, s, e, de))
        lines.append(
            row(f"particle stress / {c}: paper's procedure", phi[at], s[at], e[at], de[at], PAPER_ALPHAS)
        )
        lines.append(row(f"particle stress / {c}: paper's alphas, every phi", phi, s, e, de, PAPER_ALPHAS))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
