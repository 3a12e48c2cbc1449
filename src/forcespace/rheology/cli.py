"""Command line of the rheology stage: flowcurve, meanfield and shear-rate-pdf (paper Sec. II, Figs. 1-3)."""

from __future__ import annotations

import numpy as np

from forcespace import schema
from forcespace.errors import UserError
from forcespace.io import check_writable, write_dataset
from forcespace.rheology.dataset import build_flowcurve_dataset, build_pdf_dataset, read_flowcurve
from forcespace.schema import default


def add_flowcurve_arguments(parser) -> None:
    parser.add_argument("sims", nargs="+", help="sim.nc files, one per state point")
    parser.add_argument(
        "--transient-strain",
        type=float,
        default=default("rheology.transient_strain"),
        help="strain discarded (default %(default)s)",
    )
    parser.add_argument(
        "--min-blocks",
        type=int,
        default=default("rheology.min_blocks"),
        help="fewer blocks flag the run (default %(default)s)",
    )
    parser.add_argument(
        "--block-tau-factor",
        type=float,
        default=default("rheology.block_tau_factor"),
        help="block length in units of tau_int (default %(default)s)",
    )
    parser.add_argument(
        "--weighting",
        choices=["time", "sample"],
        default=default("rheology.weighting"),
        help="average weights",
    )
    parser.add_argument("--out", required=True, help="output flowcurve.nc")


def _check_ranges(args, *names) -> None:
    """Each option `--name` within the schema's range of rheology.<name> (an error naming both)."""
    for name in names:
        schema.check(f"rheology.{name}", getattr(args, name), "--" + name.replace("_", "-"))


def run_flowcurve(args) -> int:
    """Collect sim.nc runs into flowcurve.nc: time-averaged eta_r, N1, frictional fraction with block errors.

    Each run's samples after --transient-strain are averaged (time-weighted by default); the error of each
    mean comes from block averaging with blocks of ceil(--block-tau-factor * tau_int) samples. Jammed runs,
    runs with fewer than --min-blocks blocks and runs with non-finite samples are kept but flagged.
    Units: stresses in sigma0, shear rates in gammadot0, viscosities in eta0.

    Writes flowcurve.nc (docs/contracts.md "flowcurve.nc").
    """
    _check_ranges(args, "min_blocks", "block_tau_factor", "transient_strain")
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


def add_meanfield_arguments(parser) -> None:
    parser.add_argument("flowcurve", help="flowcurve.nc")
    parser.add_argument(
        "--thickening-sigma-min",
        type=float,
        default=default("rheology.thickening_sigma_min"),
        help="beta's window, sigma/sigma0 (default %(default)s)",
    )
    parser.add_argument(
        "--thickening-sigma-max",
        type=float,
        default=default("rheology.thickening_sigma_max"),
        help="beta's window, sigma/sigma0 (default %(default)s)",
    )
    parser.add_argument(
        "--dst-sigmas",
        type=float,
        default=default("rheology.dst_sigmas"),
        help="errors allowed in slope >= 1",
    )
    parser.add_argument(
        "--error-scaling", choices=["birge", "absolute"], default=default("rheology.fit_error_scaling")
    )
    parser.add_argument("--on-failure", choices=["note", "error"], default=default("rheology.fit_on_failure"))
    parser.add_argument(
        "--paper-sigma-star",
        type=float,
        default=default("rheology.paper_sigma_star"),
        help="sigma0 (default %(default)s)",
    )
    parser.add_argument("--paper-alpha-0", type=float, default=default("rheology.paper_alpha_0"))
    parser.add_argument("--paper-alpha-mu", type=float, default=default("rheology.paper_alpha_mu"))
    parser.add_argument("--out", required=True, help="output meanfield.nc")


def run_meanfield(args) -> int:
    """Fit the Wyart-Cates mean-field model to flowcurve.nc: thickening exponents, DST verdicts, diagram.

    All flowing state points are fitted at once (sigma*, alpha^0, alpha^mu, phi_J^0, phi_J^mu), weighted by
    their errors, in ln eta_r. Flagged points are excluded and listed. The paper's constants (sigma* = 0.78
    sigma0, alpha^0 = 0.102, alpha^mu = 0.173) are fitted beside, with only the jamming fractions free.
    beta of eta_r ~ sigma^beta is fitted on every flowing point of the one declared window
    [--thickening-sigma-min, --thickening-sigma-max] (grid stresses), error Birge-scaled; a level
    that does not cover the window is flagged. Each point is DST where its own local slope d ln eta_r
    / d ln sigma reaches 1 within --dst-sigmas errors. Units: stresses in sigma0 (our axis).

    Writes meanfield.nc (docs/contracts.md "meanfield.nc").
    """
    # the mean-field fit's scipy.optimize here only: flowcurve and shear-rate-pdf fit nothing
    from forcespace.rheology.statediagram import build_meanfield_dataset

    _check_ranges(
        args, "thickening_sigma_min", "thickening_sigma_max", "dst_sigmas", "paper_sigma_star",
        "paper_alpha_0", "paper_alpha_mu",
    )  # fmt: skip
    if not args.thickening_sigma_min < args.thickening_sigma_max:
        raise UserError(
            f"need 0 < --thickening-sigma-min < --thickening-sigma-max, got "
            f"{args.thickening_sigma_min} and {args.thickening_sigma_max}"
        )
    check_writable(args.out)
    fc = read_flowcurve(args.flowcurve)
    paper = {
        "sigma_star": args.paper_sigma_star,
        "alpha_0": args.paper_alpha_0,
        "alpha_mu": args.paper_alpha_mu,
    }
    ds = build_meanfield_dataset(
        fc,
        paper,
        args.thickening_sigma_min,
        args.thickening_sigma_max,
        args.dst_sigmas,
        args.error_scaling,
        args.on_failure,
        history=f"forcespace meanfield {args.flowcurve}",
    )
    write_dataset(ds, args.out)
    print(f"fit: {ds.attrs['fit_status']}; chi2_reduced = {ds.attrs['fit_chi2_reduced']:.3g}")
    for name, v, e in zip(
        ds["parameter"].values, ds["fit_parameters"].values, ds["fit_parameters_err"].values, strict=True
    ):
        print(f"  {name} = {v:.5g} +- {e:.2g}")
    print(f"state diagram from: {ds.attrs['diagram_source']}")
    print(f"  phi_C = {float(ds.phi_C):.5g} +- {float(ds.phi_C_err):.2g}")
    print(f"DST onset (beta = 1): phi = {float(ds.phi_dst_onset):.4g} +- {float(ds.phi_dst_onset_err):.2g}")
    print(
        f"  the fit read the same way: phi = {float(ds.phi_dst_onset_model):.4g} "
        f"+- {float(ds.phi_dst_onset_model_err):.2g}"
    )
    print(f"excluded: {ds.attrs['excluded_points']}")
    names = dict(zip([-1, 0, 1, 2], ds.dst_verdict.attrs["flag_meanings"].split(), strict=True))
    for k, phi in enumerate(ds["phi_level"].values):
        print(
            f"phi={phi:g}: beta = {float(ds.beta[k]):.3g} +- {float(ds.beta_err[k]):.2g} "
            f"(formal {float(ds.beta_err_formal[k]):.2g}, chi2_red {float(ds.beta_chi2_reduced[k]):.3g}, "
            f"{int(ds.thickening_points[k])} points, {ds.beta_status.values[k]}): "
            f"{names[int(ds.dst_verdict[k])]} {ds.beta_status_reason.values[k]}".rstrip()
        )
    print(f"wrote {args.out}")
    return 0


def add_shear_rate_pdf_arguments(parser) -> None:
    parser.add_argument("sims", nargs="+", help="sim.nc files, one per state point")
    parser.add_argument(
        "--transient-strain",
        type=float,
        default=default("rheology.transient_strain"),
        help="strain discarded (default %(default)s)",
    )
    parser.add_argument(
        "--bins", type=int, default=default("rheology.pdf_bins"), help="number of bins (default %(default)s)"
    )
    parser.add_argument(
        "--range",
        type=float,
        default=default("rheology.pdf_range"),
        help="bins span [-range, range] in std units",
    )
    parser.add_argument(
        "--bootstrap",
        type=int,
        default=default("rheology.bootstrap_samples"),
        help="bootstrap replicates (default %(default)s)",
    )
    parser.add_argument("--seed", type=int, default=default("rheology.bootstrap_seed"), help="bootstrap seed")
    parser.add_argument(
        "--block-tau-factor",
        type=float,
        default=default("rheology.block_tau_factor"),
        help="block length / tau_int",
    )
    parser.add_argument(
        "--weighting",
        choices=["time", "sample"],
        default=default("rheology.pdf_weighting"),
        help="PDF over samples or time",
    )
    parser.add_argument(
        "--min-samples",
        type=int,
        default=default("rheology.pdf_min_samples"),
        help="fewer samples flag the run",
    )
    parser.add_argument("--out", required=True, help="output shear_rate_pdf.nc")


def run_shear_rate_pdf(args) -> int:
    """Strain-rate distributions: PDFs of (gammadot - <gammadot>)/std, skewness and excess kurtosis.

    Per run, the samples after --transient-strain give the PDF on --bins equal bins over [-range, range]
    with counting errors (effective sample count n / (2 tau_int)), and skewness and excess kurtosis with
    moving-block bootstrap errors (--bootstrap replicates, seeded). Writes shear_rate_pdf.nc.

    Its variables: docs/contracts.md "shear_rate_pdf.nc".
    """
    for flag, key in (("bins", "pdf_bins"), ("range", "pdf_range"), ("bootstrap", "bootstrap_samples")):
        schema.check(f"rheology.{key}", getattr(args, flag), f"--{flag}")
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


COMMANDS = {
    "flowcurve": (add_flowcurve_arguments, run_flowcurve),
    "meanfield": (add_meanfield_arguments, run_meanfield),
    "shear-rate-pdf": (add_shear_rate_pdf_arguments, run_shear_rate_pdf),
}
