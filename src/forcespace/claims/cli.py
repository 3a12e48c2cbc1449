"""Command line of the claims stage: claims (docs/claims.md)."""

from __future__ import annotations

import dataclasses


def add_claims_arguments(parser) -> None:
    from forcespace.claims.settings import Settings

    parser.add_argument("--flowcurve", help="rheology/flowcurve.nc (the grid of state points)")
    parser.add_argument("--meanfield", help="rheology/meanfield.nc (claim a)")
    parser.add_argument("--pdf", help="rheology/shear_rate_pdf.nc (claim b)")
    parser.add_argument("--clusters", nargs="*", default=[], help="clusters/*.nc (claims c, d)")
    parser.add_argument(
        "--potentials",
        nargs="*",
        default=[],
        help="potential/*.nc of every l_bin (claims e, f; the l_bin table)",
    )
    parser.add_argument(
        "--md-states", nargs="*", default=[], help="md/*/seed*/state.nc, every seed replica (claim g)"
    )
    parser.add_argument("--out", required=True, help="output claims.nc")
    parser.add_argument("--markdown", required=True, help="output claims.md")
    parser.add_argument("--html", help="output HTML table (for the Snakemake report)")
    for f in dataclasses.fields(Settings):
        parser.add_argument(
            "--" + f.name.replace("_", "-"),
            type=type(f.default),
            default=f.default,
            help=f"{f.metadata['help']} (default {f.default})",
        )


def run_claims(args) -> int:
    """Test the paper's claims (a)-(g) on the workflow's files: claims.nc, claims.md (docs/claims.md).

    Each claim gets a statistic with its error, a test against a threshold fixed beforehand (the options
    below, the config's `claims` section) and a verdict: reproduced, not reproduced or not resolved.
    """
    from forcespace.claims.inputs import read_inputs
    from forcespace.claims.paper import evaluate, lbin_table
    from forcespace.claims.report import claim_verdicts, write_all
    from forcespace.claims.settings import L_BIN_RULE, Settings
    from forcespace.claims.verdict import VERDICTS

    cfg = Settings(**{f.name: getattr(args, f.name) for f in dataclasses.fields(Settings)})
    fixed = None if cfg.l_bin == L_BIN_RULE else cfg.l_bin  # the rule picks among them in claims e, f
    inp = read_inputs(
        args.flowcurve, args.meanfield, args.pdf, args.clusters, args.potentials, args.md_states, fixed
    )
    rows = evaluate(inp, cfg)
    table = lbin_table(inp, cfg)
    write_all(rows, cfg, inp.sources, args.out, args.markdown, args.html, summary=inp.summary(), table=table)
    for row in rows:
        cause = f" ({row.cause})" if row.cause else ""
        print(
            f"claims: {row.part}: {row.value:.4g} ± {row.error:.2g} {row.test} {row.threshold:g}: "
            f"{row.verdict_name}{cause}"
        )
    summary = ", ".join(f"({c}) {VERDICTS[v]}" for c, v in claim_verdicts(rows).items())
    print(f"claims [{cfg.tier} tier]: {summary} -> {args.out}, {args.markdown}")
    return 0


def add_seeds_arguments(parser) -> None:
    parser.add_argument("--claims", nargs="+", required=True, help="claims.nc of each seed's study")
    parser.add_argument("--labels", nargs="*", default=None, help="a label per file (default: seed file k)")
    parser.add_argument("--out", help="output claims.nc over the seeds (not with --compare)")
    parser.add_argument("--markdown", required=True, help="output claims.md over the seeds")
    parser.add_argument(
        "--compare", action="store_true", help="studies side by side (N = 500 and 2000, say), not combined"
    )


def run_claims_seeds(args) -> int:
    """Combine the claims.nc of several seeds of one study, part by part (docs/claims.md "Seeds").

    Each part's value is the mean over the seeds, its error the larger of the within-run error of
    that mean and the standard error between the seeds, decided with the part's own test. With
    --compare the files are studies put side by side, each judged on its own."""
    from forcespace.claims.seeds import side_by_side, write_seeds
    from forcespace.errors import UserError
    from forcespace.io import check_writable, write_text

    if args.compare:
        write_text(side_by_side(args.claims, args.labels), check_writable(args.markdown))
        print(f"claims-seeds: {len(args.claims)} studies side by side -> {args.markdown}")
        return 0
    if not args.out:
        raise UserError("claims-seeds: --out is required unless --compare")
    nc, md = write_seeds(args.claims, args.out, args.markdown, args.labels)
    print(f"claims-seeds: {len(args.claims)} seed files -> {nc}, {md}")
    return 0


COMMANDS = {
    "claims": (add_claims_arguments, run_claims),
    "claims-seeds": (add_seeds_arguments, run_claims_seeds),
}
