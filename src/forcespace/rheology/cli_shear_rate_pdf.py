"""Strain-rate distributions: PDFs of (gammadot - <gammadot>)/std, skewness and excess kurtosis.

Per run, the samples after --transient-strain give the PDF on --bins equal bins over [-range, range]
with counting errors (effective sample count n / (2 tau_int)), and skewness and excess kurtosis with
moving-block bootstrap errors (--bootstrap replicates, seeded). Writes shear_rate_pdf.nc.
"""

from __future__ import annotations

import numpy as np

from forcespace.cli import UserError
from forcespace.io import check_writable, write_dataset
from forcespace.rheology.pdf import build_pdf_dataset


def add_arguments(parser) -> None:
    parser.add_argument("sims", nargs="+", help="sim.nc files, one per state point")
    parser.add_argument("--transient-strain", type=float, default=1.0, help="strain discarded (default 1)")
    parser.add_argument("--bins", type=int, default=40, help="number of bins (default 40)")
    parser.add_argument("--range", type=float, default=5.0, help="bins span [-range, range] in std units")
    parser.add_argument("--bootstrap", type=int, default=1000, help="bootstrap replicates (default 1000)")
    parser.add_argument("--seed", type=int, default=1, help="bootstrap seed")
    parser.add_argument("--block-tau-factor", type=float, default=5.0, help="block length / tau_int")
    parser.add_argument(
        "--weighting", choices=["time", "sample"], default="sample", help="PDF over samples (default) or time"
    )
    parser.add_argument("--min-samples", type=int, default=20, help="fewer samples flag the run")
    parser.add_argument("--out", required=True, help="output shear_rate_pdf.nc")


def run(args) -> int:
    if args.bins < 1 or not args.range > 0:
        raise UserError(f"--bins must be >= 1 and --range > 0, got {args.bins} and {args.range}")
    if args.bootstrap < 2:
        raise UserError(f"--bootstrap must be >= 2, got {args.bootstrap}")
    check_writable(args.out)
    edges = np.linspace(-args.range, args.range, args.bins + 1)
    ds = build_pdf_dataset(
        args.sims,
        args.transient_strain,
        edges,
        args.bootstrap,
        args.seed,
        args.block_tau_factor,
        args.weighting,
        args.min_samples,
        history="forcespace shear-rate-pdf " + " ".join(map(str, args.sims)),
    )
    write_dataset(ds, args.out)
    for k in range(ds.sizes["state"]):
        r = ds.isel(state=k)
        print(
            f"phi={float(r.phi):g} sigma={float(r.sigma):g}: skewness {float(r.skewness):.3g} "
            f"+- {float(r.skewness_err):.2g}, excess kurtosis {float(r.excess_kurtosis):.3g} "
            f"+- {float(r.excess_kurtosis_err):.2g} (status {int(r.status)})"
        )
    print(f"wrote {args.out}")
    return 0
