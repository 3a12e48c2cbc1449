"""Fit the Wyart-Cates mean-field model to flowcurve.nc; thickening exponents, DST verdicts, state diagram.

All flowing state points are fitted at once (sigma*, alpha^0, alpha^mu, phi_J^0, phi_J^mu), weighted by
their errors, in ln eta_r. Flagged points are excluded and listed. The paper's constants (sigma* = 0.78
sigma0, alpha^0 = 0.102, alpha^mu = 0.173) are fitted beside, with only the jamming fractions free.
beta of eta_r ~ sigma^beta is fitted on each phi's thickening branch; DST where beta >= 1 within
--dst-sigmas errors. Units: stresses in sigma0.
"""

from __future__ import annotations

from forcespace.cli import UserError
from forcespace.io import check_writable, write_dataset
from forcespace.rheology.flowcurve import read_flowcurve
from forcespace.rheology.statediagram import build_meanfield_dataset


def add_arguments(parser) -> None:
    parser.add_argument("flowcurve", help="flowcurve.nc")
    parser.add_argument("--thickening-sigma-min", type=float, default=0.3, help="sigma/sigma0 (default 0.3)")
    parser.add_argument("--thickening-sigma-max", type=float, default=10.0, help="sigma/sigma0 (default 10)")
    parser.add_argument("--thickening-mode", choices=["rising", "range"], default="rising")
    parser.add_argument("--dst-sigmas", type=float, default=2.0, help="errors allowed in beta >= 1")
    parser.add_argument("--error-scaling", choices=["birge", "absolute"], default="birge")
    parser.add_argument("--on-failure", choices=["note", "error"], default="note")
    parser.add_argument("--paper-sigma-star", type=float, default=0.78, help="sigma0 (default 0.78)")
    parser.add_argument("--paper-alpha-0", type=float, default=0.102)
    parser.add_argument("--paper-alpha-mu", type=float, default=0.173)
    parser.add_argument("--out", required=True, help="output meanfield.nc")


def run(args) -> int:
    if not 0 < args.thickening_sigma_min < args.thickening_sigma_max:
        raise UserError(
            f"need 0 < --thickening-sigma-min < --thickening-sigma-max, got "
            f"{args.thickening_sigma_min} and {args.thickening_sigma_max}"
        )
    if not args.dst_sigmas >= 0:
        raise UserError(f"--dst-sigmas must be >= 0, got {args.dst_sigmas}")
    for name in ("paper_sigma_star", "paper_alpha_0", "paper_alpha_mu"):
        if not getattr(args, name) > 0:
            raise UserError(f"--{name.replace('_', '-')} must be > 0, got {getattr(args, name)}")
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
        args.thickening_mode,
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
    print(f"excluded: {ds.attrs['excluded_points']}")
    names = dict(zip([-1, 0, 1, 2], ds.dst_verdict.attrs["flag_meanings"].split(), strict=True))
    for k, phi in enumerate(ds["phi_level"].values):
        print(
            f"phi={phi:g}: beta = {float(ds.beta[k]):.3g} +- {float(ds.beta_err[k]):.2g} "
            f"({int(ds.thickening_points[k])} points): {names[int(ds.dst_verdict[k])]}"
        )
    print(f"wrote {args.out}")
    return 0
