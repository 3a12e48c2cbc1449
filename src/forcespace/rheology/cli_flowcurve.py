"""Collect sim.nc runs into flowcurve.nc: time-averaged eta_r, N1, frictional fraction with block errors.

Each run's samples after --transient-strain are averaged (time-weighted by default); the error of each
mean comes from block averaging with blocks of ceil(--block-tau-factor * tau_int) samples. Jammed runs,
runs with fewer than --min-blocks blocks and runs with non-finite samples are kept but flagged.
Units: stresses in sigma0, shear rates in gammadot0, viscosities in eta0.
"""

from __future__ import annotations

from forcespace.cli import UserError
from forcespace.io import check_writable, write_dataset
from forcespace.rheology.flowcurve import build_flowcurve_dataset


def add_arguments(parser) -> None:
    parser.add_argument("sims", nargs="+", help="sim.nc files, one per state point")
    parser.add_argument("--transient-strain", type=float, default=1.0, help="strain discarded (default 1)")
    parser.add_argument("--min-blocks", type=int, default=3, help="fewer blocks flag the run (default 3)")
    parser.add_argument(
        "--block-tau-factor", type=float, default=5.0, help="block length in units of tau_int (default 5)"
    )
    parser.add_argument("--weighting", choices=["time", "sample"], default="time", help="average weights")
    parser.add_argument("--out", required=True, help="output flowcurve.nc")


def run(args) -> int:
    if args.min_blocks < 2:
        raise UserError(f"--min-blocks must be >= 2 (an error needs two blocks), got {args.min_blocks}")
    if not args.block_tau_factor >= 2:
        raise UserError(f"--block-tau-factor must be >= 2, got {args.block_tau_factor}")
    if not args.transient_strain >= 0:
        raise UserError(f"--transient-strain must be >= 0, got {args.transient_strain}")
    check_writable(args.out)
    command = "forcespace flowcurve " + " ".join(map(str, args.sims))
    ds = build_flowcurve_dataset(
        args.sims, args.transient_strain, args.min_blocks, args.block_tau_factor, args.weighting, command
    )
    write_dataset(ds, args.out)
    for k in range(ds.sizes["state"]):
        r = ds.isel(state=k)
        print(
            f"phi={float(r.phi):g} sigma={float(r.sigma):g}: eta_r = {float(r.viscosity):.4g} "
            f"+- {float(r.viscosity_err):.2g} ({int(r.n_samples)} samples, tau_int = {float(r.tau_int):.3g}, "
            f"block {int(r.block_length)}, {int(r.n_blocks)} blocks, status {int(r.status)})"
        )
    print(f"wrote {args.out}")
    return 0
