"""Command line of LF_DEM's import: import-lfdem (a run into a sim.nc, a configuration into a
configuration file)."""

from __future__ import annotations

import shlex
import sys

import numpy as np

from forcespace.errors import UserError
from forcespace.io import check_writable, write_dataset
from forcespace.simulate.lfdem.conf import import_conf
from forcespace.simulate.lfdem.importer import import_lfdem


def add_import_lfdem_arguments(parser) -> None:
    parser.add_argument("--data", help="LF_DEM data_*.dat (time series), plain or gzipped")
    parser.add_argument("--par", help="LF_DEM par_*.dat (particle snapshots)")
    parser.add_argument("--int", dest="interactions", help="LF_DEM int_*.dat (interactions)")
    parser.add_argument(
        "--conf",
        default=None,
        help="instead of a run: an LF_DEM initial configuration (# np1 np2 vf lx ly lz ...; x y z radius), "
        "written as a configuration file for simulate --initial",
    )
    parser.add_argument("--st", default=None, help="LF_DEM st_*.dat (stress tensors), optional")
    parser.add_argument(
        "--parameters", default=None, help="LF_DEM parameter file, optional (stored as attrs)"
    )
    parser.add_argument(
        "--infer-missing",
        action="store_true",
        help="add the normal contact forces the int file lacks, inferred from LF_DEM's drag, so that "
        "body forces equal the one-body drag (default: body forces from the forces as printed)",
    )
    parser.add_argument("--out", required=True, help="output sim.nc (with --conf: configuration file)")


def run_import_lfdem(args) -> int:
    """Import an LF_DEM run (data_, par_, int_, optional st_ files) into a sim.nc, or an LF_DEM initial
    configuration (--conf) into a configuration file (docs/contracts.md "configuration.nc").

    Conventions (LF_DEM's x-z plane, units, pair forces, the recomputed drag): the docstring of
    `forcespace.simulate.lfdem.importer`; configurations: `forcespace.simulate.lfdem.conf`.
    """
    run_files = {"--data": args.data, "--par": args.par, "--int": args.interactions}
    if args.conf is not None:
        given = [flag for flag, value in run_files.items() if value is not None]
        if given:
            raise UserError(f"--conf imports a configuration alone; drop {' '.join(given)}")
        check_writable(args.out)
        conf, _ = import_conf(args.conf, args.out, f"forcespace import-lfdem --conf {shlex.quote(args.conf)}")
        print(
            f"import-lfdem: configuration of N = {conf.radius.size}, box {conf.box.tolist()},"
            f" phi = {conf.phi:.6g} -> {args.out}",
            file=sys.stderr,
        )
        return 0
    missing = [flag for flag, value in run_files.items() if value is None]
    if missing:
        raise UserError(f"importing a run needs {' '.join(missing)} (or --conf FILE for a configuration)")
    check_writable(args.out)
    ds = import_lfdem(args.data, args.par, args.interactions, args.st, args.parameters, args.infer_missing)
    write_dataset(ds, args.out)
    at = ds.attrs
    msg = (
        f"import-lfdem: {ds.sizes['snapshot']} snapshots, N = {at['N']}, {ds.sizes['sample']} samples; drag"
        f" check slope {np.round(at['drag_check_slope'], 3).tolist()} correlation"
        f" {np.round(at['drag_check_correlation'], 3).tolist()}; particles off the drag beyond print"
        f" rounding {at['unbalanced_before_inference'].tolist()}"
    )
    if args.infer_missing:
        msg += (
            f"; inferred normal forces on {at['inferred_pairs'].tolist()} contact pairs, then"
            f" {at['unbalanced_after_inference'].tolist()} off (largest |drag - body|"
            f" {np.max(at['drag_residual_after_inference']):.1e} F0)"
        )
    print(f"{msg} -> {args.out}", file=sys.stderr)
    return 0


COMMANDS = {"import-lfdem": (add_import_lfdem_arguments, run_import_lfdem)}
