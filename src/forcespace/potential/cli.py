"""Command line of the potential stage: coarse-grain and potential (paper Sec. V, Figs. 8, 9, 11)."""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

from forcespace import fitstatus
from forcespace.errors import UserError
from forcespace.io import check_writable, write_dataset
from forcespace.potential import fourier
from forcespace.potential.coarse import (
    build_coarse_dataset,
    coarse_grain,
    read_coarse,
    read_points,
    snapshot_rng,
)
from forcespace.potential.correlation import cell_widths, g_of_snapshots
from forcespace.potential.fit import (
    MODEL_FULL,
    PARAMETERS,
    FitError,
    failed_fit,
    fit_lj_gauss,
    initial_guess,
    select_model,
    v_from_g,
)

DEFAULT_LOWER = ["0.001", "auto", "-20", "0.5", "0.05"]
#: 'auto' lower bound of s, in units of l_bin: g* = 0 below l_bin, so the LJ wall there is not
#: seen by the data; this keeps the wall (V = 0 at s) below l_bin but on its scale
S_LOWER_OVER_L_BIN = 0.75
DEFAULT_UPPER = [50.0, 5.0, 20.0, 8.0, 3.0]


def _five(text, name, allow_none=False):
    """'a,b,c,d,e' -> five floats (or None for 'auto' when allowed), in PARAMETERS order."""

    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) != len(PARAMETERS):
        raise UserError(
            f"{name} needs {len(PARAMETERS)} comma-separated values ({','.join(PARAMETERS)}), got {text!r}"
        )
    out = []
    for p in parts:
        if allow_none and p.lower() in ("auto", "none", "null"):
            out.append(None)
            continue
        try:
            out.append(float(p))
        except ValueError:
            raise UserError(f"{name}: {p!r} is not a number") from None
    return out


def add_potential_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("coarse", help="coarse.nc of one state point")
    parser.add_argument("--tiles", help="tiles.nc with all vertices, for g_raw (default: coarse.nc's source)")
    parser.add_argument("--out", required=True, help="potential.nc to write")
    parser.add_argument("--dh", type=float, default=0.05, help="bin width of g*(h) (h*)")
    parser.add_argument("--h-max", type=float, default=5.0, help="largest h of g*(h) (h*)")
    parser.add_argument("--bootstrap", type=int, default=200, help="bootstrap resamplings of the snapshots")
    parser.add_argument("--bootstrap-seed", type=int, default=1, help="seed of the bootstrap")
    parser.add_argument(
        "--fit-h-min", type=float, default=None, help="lower end of the fit range (h*; default l_bin)"
    )
    parser.add_argument("--fit-h-max", type=float, default=4.0, help="upper end of the fit range (h*)")
    parser.add_argument(
        "--p0",
        default="auto,auto,0.5,auto,auto",
        help="initial eps,s,A,h0,w ('auto': from the data, see potential.initial_guess)",
    )
    parser.add_argument(
        "--lower",
        default=",".join(DEFAULT_LOWER),
        help=f"lower bounds eps,s,A,h0,w ('auto' for s: {S_LOWER_OVER_L_BIN} l_bin)",
    )
    parser.add_argument(
        "--upper", default=",".join(map(str, DEFAULT_UPPER)), help="upper bounds eps,s,A,h0,w"
    )
    parser.add_argument("--max-evaluations", type=int, default=2000, help="optimiser budget of the fit")
    parser.add_argument(
        "--bump-delta-chi2-min",
        type=float,
        default=11.34,
        help="the Gaussian bump is kept only when its Delta chi^2 (over the well alone, divided by the "
        "full fit's reduced chi^2 when above 1) reaches this; 11.34 = chi^2_3 at p = 0.01",
    )
    parser.add_argument(
        "--h0-starts",
        type=int,
        default=4,
        help="extra starts of the fit with h0 spread evenly over the fit range (0: p0 only)",
    )
    parser.add_argument(
        "--on-fit-failure",
        choices=("error", "note"),
        default="note",
        help="a fit that fails: stop with an error naming the state point, or write NaN fit values "
        "with attribute fit_status saying why (g* and V* are kept)",
    )
    parser.add_argument("--q-max", type=float, default=10.0, help="largest q of the transform (1/h*)")
    parser.add_argument("--n-q", type=int, default=401, help="q values from 0 to q-max")
    parser.add_argument(
        "--cut", type=float, default=None, help="cut of the transformed potential (h*; default fit-h-max)"
    )
    parser.add_argument(
        "--q-fit-max", type=float, default=0.5, help="upper q of the low-q quartic fit (1/h*)"
    )
    parser.add_argument(
        "--q-fit-stability",
        default="0.3,0.4,0.5,0.6,0.8",
        help="other upper q of the low-q fit, to show its stability (1/h*)",
    )


def run_potential(args) -> int:
    """g*(h), V*(h) = -ln g*, LJ + Gaussian fit and its Fourier transform for one state point.

    Reads coarse.nc (and the tiles.nc it came from, for g* of all vertices), writes potential.nc.
    All lengths in h* = h / (F0 sigma_xy/sigma0), wave numbers in 1/h*. g* is the pooled ratio over
    snapshots (pairs / ideal-gas pairs in the periodic lattice cell) with bootstrap errors over
    snapshots; the fit is weighted by the errors of V*; the transform's errors are propagated from
    the fit covariance.
    """
    from forcespace.potential.fit import build_potential_dataset

    for name in ("dh", "h_max", "fit_h_max", "q_max", "q_fit_max"):
        if not getattr(args, name) > 0:
            raise UserError(f"--{name.replace('_', '-')} must be > 0, got {getattr(args, name)}")
    if not args.bump_delta_chi2_min >= 0:
        raise UserError(f"--bump-delta-chi2-min must be >= 0, got {args.bump_delta_chi2_min}")
    if args.h0_starts < 0:
        raise UserError(f"--h0-starts must be >= 0, got {args.h0_starts}")
    if args.n_q < 8:
        raise UserError(f"--n-q must be >= 8, got {args.n_q}")
    n_bins = int(round(args.h_max / args.dh))
    if n_bins < 4 or not np.isclose(n_bins * args.dh, args.h_max):
        raise UserError(f"--h-max ({args.h_max}) must be a multiple (>= 4) of --dh ({args.dh})")
    p0 = _five(args.p0, "--p0", allow_none=True)
    lower, upper = _five(args.lower, "--lower", allow_none=True), _five(args.upper, "--upper")
    if any(lo is None for k, lo in enumerate(lower) if k != 1):
        raise UserError(f"--lower {args.lower}: only the bound of s may be 'auto'")
    stability = [float(x) for x in str(args.q_fit_stability).split(",") if x.strip()]
    check_writable(args.out)

    ds, points, lattices = read_coarse(args.coarse)
    if len(points) == 0:
        raise UserError(f"{args.coarse}: no snapshots")
    l_bin = float(ds.attrs["l_bin"])
    if lower[1] is None:
        lower[1] = S_LOWER_OVER_L_BIN * l_bin
    if any(lo >= up for lo, up in zip(lower, upper, strict=True)):
        raise UserError(f"--lower {lower} must be below --upper {upper} for every parameter")
    tiles_path = args.tiles or ds.attrs.get("source")
    if not tiles_path:
        raise UserError(f"{args.coarse}: no --tiles given and no 'source' attribute to find the raw vertices")
    _, raw_points, raw_lattices = read_points(tiles_path)
    if len(raw_points) != len(points):
        raise UserError(f"{tiles_path} has {len(raw_points)} snapshots but {args.coarse} has {len(points)}")
    state = f"phi={ds.attrs['phi']:g} sigma={ds.attrs['sigma']:g} ({args.coarse})"

    t0 = time.perf_counter()
    cg = g_of_snapshots(points, lattices, args.h_max, n_bins, args.bootstrap, args.bootstrap_seed)
    raw = g_of_snapshots(raw_points, raw_lattices, args.h_max, n_bins, args.bootstrap, args.bootstrap_seed)
    t_g = time.perf_counter() - t0
    h = cg["r"]
    V, V_err = v_from_g(cg["g"], cg["g_err"])
    h_min = l_bin if args.fit_h_min is None else args.fit_h_min
    cut = args.fit_h_max if args.cut is None else args.cut
    q = np.linspace(0.0, args.q_max, args.n_q)
    status, reason, model, significance, full = fitstatus.FAILED, "", MODEL_FULL, math.nan, None
    try:
        full = fit_lj_gauss(
            h,
            V,
            V_err,
            initial_guess(h, V, p0, h_min, args.fit_h_max),
            (lower, upper),
            h_min,
            args.fit_h_max,
            state=state,
            max_nfev=args.max_evaluations,
            h0_starts=h_min
            + (args.fit_h_max - h_min) * (np.arange(args.h0_starts) + 0.5) / max(args.h0_starts, 1),
        )
    except FitError as err:
        if args.on_fit_failure == "error":
            raise
        # keep g* and V* of this state point; the fit and everything from it is NaN, and says why
        print(f"potential {state}: WARNING: {err}; writing NaN fit (--on-fit-failure note)")
        reason = str(err)
        fit = failed_fit(h_min, args.fit_h_max)
    if full is not None:
        fit, model, status, reason, significance = select_model(full, args.bump_delta_chi2_min)
        if status != fitstatus.OK:
            print(f"potential {state}: WARNING: fit_status {status}: {reason}")
    if status != fitstatus.FAILED:
        try:
            ft = fourier.analyse(fit.params, fit.covariance, q, cut, args.q_fit_max, stability)
        except ValueError as err:
            raise UserError(f"{state}: Fourier analysis: {err}") from err
    else:
        ft = fourier.failed(q, cut, args.q_fit_max, stability)
    lowq_status, lowq_reason = fourier.lowq_status(ft, status)
    print(
        f"potential {state}: {len(points)} snapshots, {np.mean([len(p) for p in points]):.1f} points each; "
        f"g in {t_g:.2f} s; fit {dict(zip(PARAMETERS, np.round(fit.params, 4), strict=True))} "
        f"chi2_red {fit.chi2_reduced:.2f}; c2 = {ft['lowq'][1]:.4g} +- {ft['lowq_err'][1]:.2g} "
        f"(moment -(pi/2) M3 = {ft['moments'][1]:.4g}); q_min = {ft['q_min']:.3g}"
    )

    half_width = float(min(cell_widths(lat).min() for lat in lattices)) / 2
    attrs = {key: ds.attrs[key] for key in ("phi", "sigma", "N") if key in ds.attrs}
    attrs.update(
        l_bin=l_bin,
        n_snapshots=len(points),
        mean_points=float(np.mean([len(p) for p in points])),
        mean_vertices=float(np.mean([len(p) for p in raw_points])),
        g_error_method=cg["error_method"],
        h_single_image_max=half_width,
        source=str(args.coarse),
        tiles=str(tiles_path),
        g_definition="pairs over all periodic images (i != j) / ideal-gas pairs, pooled over snapshots; "
        "equals minimum-image counting for h < h_single_image_max",
        fit_p0=json.dumps(
            dict(zip(PARAMETERS, initial_guess(h, V, p0, h_min, args.fit_h_max).tolist(), strict=True))
        ),
        fourier_h_m=float(ft["h_m"]),
        fit_status=status,
        fit_status_reason=reason or "none",
        fit_model=model,
        fit_model_rule=f"Gaussian bump kept when bump_significance >= {args.bump_delta_chi2_min:g}",
        bump_significance=significance,
        lowq_status=lowq_status,
        lowq_status_reason=lowq_reason or "none",
    )
    params = {k: v for k, v in vars(args).items() if k != "func"}
    out = build_potential_dataset(
        h,
        cg["g"],
        cg["g_err"],
        raw["g"],
        raw["g_err"],
        fit,
        ft,
        attrs,
        params,
        args.bootstrap_seed,
        f"python -m forcespace potential {args.coarse} --out {args.out}",
        pair_counts=cg["counts"].sum(0),
        pair_counts_raw=raw["counts"].sum(0),
        full_fit=full,
    )
    write_dataset(out, args.out)
    return 0


def add_coarse_grain_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("tiles", help="tiles.nc of one state point (heights in h*)")
    parser.add_argument(
        "--l-bin", type=float, default=1.1, help="minimum distance between kept vertices (h*)"
    )
    parser.add_argument("--seed", type=int, default=1, help="seed of the random visiting order")
    parser.add_argument("--out", required=True, help="coarse.nc to write")


def run_coarse_grain(args) -> int:
    """Coarse-grain height vertices: random sequential selection at a minimum periodic distance l_bin.

    Per snapshot (paper Sec. V): visit the vertices in a seeded random order and keep one when its
    periodic distance (all images of the tiling's lattice cell) to every vertex already kept is at
    least l_bin (h* units); everything else is dropped. A cell list with cells at least l_bin wide
    makes it O(n). Reads tiles.nc (contract of `forcespace.tiling.tiles`), writes coarse.nc.
    """

    if not args.l_bin > 0:
        raise UserError(f"--l-bin must be > 0 (h* units), got {args.l_bin}")
    check_writable(args.out)
    ds, points, lattices = read_points(args.tiles)
    coarse_grain(np.zeros((1, 2)), np.eye(2), 0.5, np.random.default_rng(0))  # load the compiled code
    t0 = time.perf_counter()
    kept = [
        coarse_grain(p, lat, args.l_bin, snapshot_rng(args.seed, k))
        for k, (p, lat) in enumerate(zip(points, lattices, strict=True))
    ]
    elapsed = time.perf_counter() - t0
    n_in = sum(len(p) for p in points)
    n_out = sum(len(k) for k in kept)
    print(
        f"coarse-grain {args.tiles}: {len(points)} snapshots, {n_in} -> {n_out} vertices at l_bin = "
        f"{args.l_bin} h*, {1e3 * elapsed / max(len(points), 1):.2f} ms per snapshot"
    )
    attrs = {key: ds.attrs[key] for key in ("phi", "sigma", "N", "height_scale") if key in ds.attrs}
    attrs["source"] = str(args.tiles)
    attrs["kept_fraction"] = n_out / n_in if n_in else 0.0
    params = {"l_bin": args.l_bin, "seed": args.seed, "tiles": str(args.tiles)}
    out = build_coarse_dataset(
        kept,
        points,
        lattices,
        ds["snapshot_strain"].values,
        args.l_bin,
        attrs,
        params,
        args.seed,
        f"python -m forcespace coarse-grain {args.tiles} --l-bin {args.l_bin} "
        f"--seed {args.seed} --out {args.out}",
    )
    write_dataset(out, args.out)
    return 0


COMMANDS = {
    "coarse-grain": (add_coarse_grain_arguments, run_coarse_grain),
    "potential": (add_potential_arguments, run_potential),
}
