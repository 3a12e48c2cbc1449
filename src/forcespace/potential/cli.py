"""Command line of the potential stage: coarse-grain and potential (paper Sec. V, Figs. 8, 9, 11)."""

from __future__ import annotations

import argparse
from dataclasses import fields

import numpy as np

from forcespace.errors import UserError
from forcespace.io import check_writable, write_dataset
from forcespace.potential.coarse import coarse_grain_tiles
from forcespace.potential.model import MODEL
from forcespace.potential.pipeline import PotentialSettings, potential_from_coarse
from forcespace.schema import check, default, default_text

#: argparse defaults of --lower and --upper (their text is part of the parameters attribute)
DEFAULT_LOWER = default_text("potential.fit.lower", MODEL.names)
DEFAULT_UPPER = default_text("potential.fit.upper", MODEL.names)
NAMES = ",".join(MODEL.names)
AUTO_LOWER = ", ".join(
    f"{n} {r:.3g} l_bin" for n, r in zip(MODEL.names, MODEL.lower_over_l_bin, strict=True) if r is not None
)


def _five(text, name, allow_none=False):
    """'a,b,c,d,e' -> five floats (or None for 'auto' when allowed), in `MODEL.names` order."""

    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) != len(MODEL.names):
        raise UserError(f"{name} needs {len(MODEL.names)} comma-separated values ({NAMES}), got {text!r}")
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
    add_g_arguments(parser)


def add_g_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of g*(h), the null, the fit and the transform (potential and potential-run)."""
    parser.add_argument("--dh", type=float, default=default("potential.dh"), help="bin width of g*(h) (h*)")
    parser.add_argument(
        "--h-max", type=float, default=default("potential.h_max"), help="largest h of g*(h) (h*)"
    )
    parser.add_argument(
        "--bootstrap",
        type=int,
        default=default("potential.bootstrap_samples"),
        help="bootstrap resamplings of the snapshots",
    )
    parser.add_argument(
        "--bootstrap-seed",
        type=int,
        default=default("potential.bootstrap_seed"),
        help="seed of the bootstrap",
    )
    parser.add_argument(
        "--null-seed",
        type=int,
        default=default("potential.null_seed"),
        help="seed of the null model (per snapshot, the kept count of uniform points in the same cell at "
        "distances >= l_bin, by random sequential addition)",
    )
    parser.add_argument(
        "--null-realizations",
        type=int,
        default=default("potential.null_realizations"),
        help="realizations of the null model per snapshot (its noise in V* - V*_null falls as 1/sqrt(this))",
    )
    parser.add_argument(
        "--fit-h-min",
        type=float,
        default=default("potential.fit.h_min"),
        help="lower end of the fit range (h*; default l_bin)",
    )
    parser.add_argument(
        "--fit-h-max",
        type=float,
        default=default("potential.fit.h_max"),
        help="upper end of the fit range (h*)",
    )
    parser.add_argument(
        "--p0",
        default=default_text("potential.fit.initial", MODEL.names),
        help=f"initial {NAMES} ('auto': from the data, see potential.initial_guess)",
    )
    parser.add_argument(
        "--lower",
        default=DEFAULT_LOWER,
        help=f"lower bounds {NAMES} ('auto' for s, h0 and w: {AUTO_LOWER})",
    )
    parser.add_argument("--upper", default=DEFAULT_UPPER, help=f"upper bounds {NAMES}")
    parser.add_argument(
        "--max-evaluations",
        type=int,
        default=default("potential.fit.max_evaluations"),
        help="optimiser budget of the fit",
    )
    parser.add_argument(
        "--bump-delta-chi2-min",
        type=float,
        default=default("potential.fit.bump_delta_chi2_min"),
        help="the Gaussian bump is kept only when its Delta chi^2 (over the well alone, divided by the "
        "full fit's reduced chi^2 when above 1) reaches this; 11.34 = chi^2_3 at p = 0.01",
    )
    parser.add_argument(
        "--h0-starts",
        type=int,
        default=default("potential.fit.h0_starts"),
        help="extra starts of the fit with h0 spread evenly over the fit range (0: p0 only)",
    )
    parser.add_argument(
        "--on-fit-failure",
        choices=("error", "note"),
        default=default("potential.fit.on_failure"),
        help="a fit that fails: stop with an error naming the state point, or write NaN fit values "
        "with attribute fit_status saying why (g* and V* are kept)",
    )
    parser.add_argument(
        "--q-max", type=float, default=default("potential.q_max"), help="largest q of the transform (1/h*)"
    )
    parser.add_argument("--n-q", type=int, default=default("potential.n_q"), help="q values from 0 to q-max")
    parser.add_argument(
        "--cut",
        type=float,
        default=default("potential.fourier_cut"),
        help="cut of the transformed potential (h*; default fit-h-max)",
    )
    parser.add_argument(
        "--q-fit-max",
        type=float,
        default=default("potential.lowq_q_max"),
        help="upper q of the low-q quartic fit (1/h*)",
    )
    parser.add_argument(
        "--q-fit-stability",
        default=default_text("potential.lowq_stability_q_max"),
        help="other upper q of the low-q fit, to show its stability (1/h*)",
    )


def _settings(args) -> PotentialSettings:
    """The checked options of `add_g_arguments` as the stage's settings: every number within the
    schema's range of its key (a field's `key`), h_max a whole number of bins."""
    for f in fields(PotentialSettings):
        value = getattr(args, f.name)  # each field is the option of the same name
        if isinstance(value, (int, float)):
            check(f.metadata["key"], value, "--" + f.name.replace("_", "-"))
    n_bins = int(round(args.h_max / args.dh))
    if n_bins < 4 or not np.isclose(n_bins * args.dh, args.h_max):
        raise UserError(f"--h-max ({args.h_max}) must be a multiple (>= 4) of --dh ({args.dh})")
    lower = _five(args.lower, "--lower", allow_none=True)
    if any(lo is None and MODEL.lower_over_l_bin[k] is None for k, lo in enumerate(lower)):
        raise UserError(f"--lower {args.lower}: only the bounds of s, h0 and w may be 'auto'")
    parsed = {
        "p0": tuple(_five(args.p0, "--p0", allow_none=True)),
        "lower": tuple(lower),
        "upper": tuple(_five(args.upper, "--upper")),
        "q_fit_stability": tuple(float(x) for x in str(args.q_fit_stability).split(",") if x.strip()),
    }
    return PotentialSettings(
        **{f.name: parsed.get(f.name, getattr(args, f.name)) for f in fields(PotentialSettings)}
    )


def run_potential(args) -> int:
    """g*(h), V*(h) = -ln g*, LJ + Gaussian fit and its Fourier transform for one state point.

    Reads coarse.nc (and the tiles.nc it came from, for g* of all vertices), writes potential.nc.
    All lengths in h* = h / (F0 sigma_xy/sigma0), wave numbers in 1/h*. g* is the pooled ratio over
    snapshots (pairs / ideal-gas pairs in the periodic lattice cell) with bootstrap errors over
    snapshots; the fit is weighted by the errors of V*; the transform's errors are propagated from
    the fit covariance.

    Variables and dimensions: docs/contracts.md "potential.nc".
    """
    settings = _settings(args)
    check_writable(args.out)
    result = potential_from_coarse(
        args.coarse, args.tiles, settings, parameters={k: v for k, v in vars(args).items() if k != "func"},
        history=f"python -m forcespace potential {args.coarse} --out {args.out}", log=print,
    )  # fmt: skip
    _report(result)
    write_dataset(result.dataset, args.out)
    return 0


def _report(result) -> None:
    ds = result.dataset
    fit = dict(zip(MODEL.names, np.round(ds["fit_parameters"].values, 4), strict=True))
    c2, c2_err, m3 = (ds[k].values[1] for k in ("lowq_coefficients", "lowq_coefficients_err", "lowq_moments"))
    print(
        f"potential {result.state}: {ds.attrs['n_snapshots']} snapshots, "
        f"{ds.attrs['mean_points']:.1f} points each; g in {result.g_seconds:.2f} s; fit {fit} "
        f"chi2_red {ds.attrs['fit_chi2_reduced']:.2f}; c2 = {c2:.4g} +- {c2_err:.2g} "
        f"(moment -(pi/2) M3 = {m3:.4g}); q_min = {float(ds['q_min']):.3g}"
    )


def add_potential_run_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("segments", nargs="+", help="coarse_segment.nc of a run's strain segments, in order")
    parser.add_argument(
        "--l-bin", type=float, nargs="+", required=True, help="the l_bin values, in order (h*)"
    )
    parser.add_argument(
        "--seed", type=int, required=True, help="seed of the coarse-graining the segments used"
    )
    parser.add_argument("--out", nargs="+", required=True, help="potential.nc to write, one per l_bin")
    parser.add_argument("--out-coarse", nargs="+", required=True, help="coarse.nc to write, one per l_bin")
    add_g_arguments(parser)


def run_potential_run(args) -> int:
    """`potential` of one run at every l_bin from its segments' reductions (`coarse-segment`):
    g*, the null, V*, the fit and its transform of all its snapshots, and its coarse.nc files;
    no snapshot is coarse-grained or counted again (forcespace.potential.segments).

    Writes potential.nc (docs/contracts.md "potential.nc") and coarse.nc (docs/contracts.md "coarse.nc") per
    l_bin (h*).
    """
    from forcespace.potential.pipeline import potential_from_counts
    from forcespace.potential.segments import join_segments, run_coarse, run_counts

    settings = _settings(args)
    n_l = len(args.l_bin)
    if len(args.out) != n_l or len(args.out_coarse) != n_l:
        raise UserError(f"--out and --out-coarse need one file per --l-bin value ({n_l}), got "
                        f"{len(args.out)} and {len(args.out_coarse)}")  # fmt: skip
    for path in (*args.out, *args.out_coarse):
        check_writable(path)
    counted_with = dict(
        seed=args.seed, h_max=settings.h_max, n_bins=settings.n_bins, null_seed=settings.null_seed,
        null_realizations=settings.null_realizations,
    )  # fmt: skip
    run = join_segments(args.segments, counted_with)
    l_bins = run["l_bin"].values
    if len(l_bins) != n_l or not np.allclose(l_bins, args.l_bin):
        raise UserError(
            f"--l-bin {args.l_bin}: the segments ({args.segments[0]}) hold l_bin {l_bins.tolist()}"
        )
    parameters = {k: v for k, v in vars(args).items() if k != "func"}
    for j, (out, coarse) in enumerate(zip(args.out, args.out_coarse, strict=True)):
        params = {**parameters, "l_bin": float(l_bins[j])}
        coarse_params = {"l_bin": float(l_bins[j]), "seed": args.seed, "segments": args.segments}
        history = f"python -m forcespace potential-run --out-coarse {coarse}"
        coarse_ds = run_coarse(run, j, coarse_params, history)
        result = potential_from_counts(
            run_counts(run, j), run.attrs, settings, source=coarse, tiles=" ".join(args.segments),
            parameters=params, history=f"python -m forcespace potential-run --out {out}", log=print,
        )  # fmt: skip
        _report(result)
        write_dataset(coarse_ds, coarse)
        write_dataset(result.dataset, out)
    return 0


def add_coarse_segment_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("tiles", help="tiles.nc of one strain segment of a run (heights in h*)")
    parser.add_argument("--l-bin", type=float, nargs="+", required=True, help="the l_bin values (h*)")
    parser.add_argument(
        "--seed", type=int, default=default("coarse.seed"), help="seed of the random visiting order"
    )
    parser.add_argument("--dh", type=float, required=True, help="bin width of g*(h) (h*)")
    parser.add_argument("--h-max", type=float, required=True, help="largest h of g*(h) (h*)")
    parser.add_argument("--null-seed", type=int, required=True, help="seed of the null model")
    parser.add_argument("--null-realizations", type=int, required=True, help="realizations of the null model")
    parser.add_argument("--out", required=True, help="coarse_segment.nc to write")


def run_coarse_segment(args) -> int:
    """A segment's snapshots coarse-grained at every l_bin and counted for g*(h): kept vertices, pairs
    of the kept, all and null-model vertices per bin (forcespace.potential.segments).

    Writes coarse_segment.nc (docs/contracts.md "coarse_segment.nc"); l_bin and h_max in h*.
    """
    from forcespace.io import command_line
    from forcespace.potential.segments import segment_reductions

    if not all(lb > 0 for lb in args.l_bin):
        raise UserError(f"--l-bin values must be > 0 (h* units), got {args.l_bin}")
    for name in ("dh", "h_max", "null_seed", "null_realizations"):
        check(f"potential.{name}", getattr(args, name), "--" + name.replace("_", "-"))
    n_bins = int(round(args.h_max / args.dh))
    if n_bins < 4 or not np.isclose(n_bins * args.dh, args.h_max):
        raise UserError(f"--h-max ({args.h_max}) must be a multiple (>= 4) of --dh ({args.dh})")
    check_writable(args.out)
    import sys

    ds = segment_reductions(
        args.tiles, args.l_bin, args.seed, args.h_max, n_bins, args.null_seed, args.null_realizations,
        command_line("coarse-segment", sys.argv[2:]),
    )  # fmt: skip
    write_dataset(ds, args.out)
    print(f"coarse-segment {args.tiles}: {ds.sizes['snapshot']} snapshots at l_bin {args.l_bin}, "
          f"{ds.attrs['seconds']:.2f} s -> {args.out}")  # fmt: skip
    return 0


def add_coarse_grain_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("tiles", help="tiles.nc of one state point (heights in h*)")
    parser.add_argument(
        "--l-bin",
        type=float,
        default=default("coarse.l_bin")[0],
        help="minimum distance between kept vertices (h*)",
    )
    parser.add_argument(
        "--seed", type=int, default=default("coarse.seed"), help="seed of the random visiting order"
    )
    parser.add_argument("--out", required=True, help="coarse.nc to write")


def run_coarse_grain(args) -> int:
    """Coarse-grain height vertices: random sequential selection at a minimum periodic distance l_bin.

    Method, units and outputs: the docstring of `forcespace.potential.coarse`.

    Writes coarse.nc (docs/contracts.md "coarse.nc").
    """
    if not args.l_bin > 0:
        raise UserError(f"--l-bin must be > 0 (h* units), got {args.l_bin}")
    check_writable(args.out)
    result = coarse_grain_tiles(
        args.tiles,
        args.l_bin,
        args.seed,
        f"python -m forcespace coarse-grain {args.tiles} --l-bin {args.l_bin} "
        f"--seed {args.seed} --out {args.out}",
    )
    n = result.n_snapshots
    print(
        f"coarse-grain {args.tiles}: {n} snapshots, {result.n_in} -> {result.n_out} vertices at l_bin = "
        f"{args.l_bin} h*, {1e3 * result.seconds / max(n, 1):.2f} ms per snapshot"
    )
    write_dataset(result.dataset, args.out)
    return 0


COMMANDS = {
    "coarse-grain": (add_coarse_grain_arguments, run_coarse_grain),
    "coarse-segment": (add_coarse_segment_arguments, run_coarse_segment),
    "potential": (add_potential_arguments, run_potential),
    "potential-run": (add_potential_run_arguments, run_potential_run),
}
