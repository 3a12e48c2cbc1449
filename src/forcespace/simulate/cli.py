"""Command line of the simulate stage: simulate and join-segments (paper Sec. II); LF_DEM's import
is `forcespace.simulate.lfdem.cli`."""

from __future__ import annotations

import argparse
import logging
import sys

from forcespace.errors import UserError
from forcespace.io import check_writable, command_line, write_dataset
from forcespace.simulate.params import (
    METHODS,
    NORMAL_SPRINGS,
    STIFFNESS_RULES,
    IntegratorParameters,
    ModelParameters,
    RunParameters,
)


def add_simulate_arguments(parser) -> None:
    d, m, g = RunParameters(), ModelParameters(), IntegratorParameters()
    a = parser.add_argument
    a("--phi", type=float, default=d.phi, help="area fraction, in (0, 0.9) (default %(default)s)")
    a(
        "--sigma",
        type=float,
        default=d.sigma,
        help="imposed shear stress sigma/sigma0 > 0 (default %(default)s)",
    )
    a("--n", type=int, default=d.n, help="number of particles (default %(default)s)")
    a("--strain", type=float, default=d.strain, help="total strain, transient included (default %(default)s)")
    a("--transient-strain", type=float, default=d.transient_strain, help="strain before the first snapshot")
    a("--sample-interval", type=float, default=d.sample_interval, help="strain between time-series samples")
    a("--snapshot-interval", type=float, default=d.snapshot_interval, help="strain between snapshots")
    a("--seed", type=int, default=d.seed, help="seed of the random initial configuration")
    a(
        "--max-wall-minutes",
        type=float,
        default=d.max_wall_minutes,
        help="wall-time safety net (a run that reaches it is truncated, not jammed); omit for none",
    )
    a("--checkpoint-minutes", type=float, default=d.checkpoint_minutes, help="wall time between checkpoints")
    a("--checkpoint", default=None, metavar="PATH", help="checkpoint file (netCDF)")
    a("--resume", action="store_true", help="continue from --checkpoint when it exists")
    a("--out", required=True, metavar="PATH", help="output sim.nc")
    a(
        "--segment-end",
        type=float,
        default=None,
        metavar="STRAIN",
        help="make one strain segment: stop at this strain (--strain stays the run's total) and write "
        "this segment's samples and snapshots only",
    )
    a(
        "--extend",
        default=None,
        metavar="PATH",
        help="continue the run from this end state (the previous segment's --end-state); a run that "
        "jammed or was truncated is carried, not continued",
    )
    a("--end-state", default=None, metavar="PATH", help="keep the checkpoint of the segment's end here")
    a(
        "--initial",
        default=None,
        metavar="FILE",
        help="start from a snapshot of this sim.nc (with its model parameters, unless given here), "
        "from the state at the end of this segment end state (--end-state), or from this configuration file",
    )
    a("--initial-snapshot", type=int, default=-1, metavar="K", help="snapshot of --initial (default last)")
    a("--solver", choices=("auto", "cholmod", "superlu"), default=g.solver, help="sparse solver backend")
    grp = parser.add_argument_group("model")
    grp.add_argument("--lubrication-model", choices=("tangential", "normal"), default=m.lubrication_model)
    grp.add_argument(
        "--lub-max-gap", type=float, default=m.lub_max_gap, help="lubrication cutoff, reduced gap"
    )
    grp.add_argument("--lub-regularization", type=float, default=m.lub_regularization, help="delta")
    grp.add_argument("--repulsion-length", type=float, default=m.repulsion_length, help="lambda (a)")
    grp.add_argument(
        "--repulsion-scaled", action=argparse.BooleanOptionalAction, default=m.repulsion_scaled,
        help="LF_DEM's amplitude F0 a_i a_j/(a_i+a_j); --no-repulsion-scaled: the paper's F0 exp(-h/lambda)",
    )  # fmt: skip
    grp.add_argument(
        "--contact-stiffness",
        choices=STIFFNESS_RULES,
        default=m.contact_stiffness,
        help="kn scaled with the stress (--kn-per-sigma), fixed (--kn), or tuned in the transient so that "
        "the production's largest overlap approaches --overlap-target, from the scaled kn "
        "(docs/contact_model.md; default %(default)s)",
    )
    grp.add_argument(
        "--kn-per-sigma",
        type=float,
        default=m.kn_per_sigma,
        help="scaled: kn = this * sigma (F0/a); tuned: the kn it starts from",
    )
    grp.add_argument(
        "--overlap-target",
        type=float,
        default=m.overlap_target,
        help="tuned: the production's largest overlap to aim at (a), in (0, --max-overlap)",
    )
    grp.add_argument(
        "--overlap-production-strain",
        type=float,
        default=m.overlap_production_strain,
        help="tuned: the production strain the target refers to (default: the run's own, "
        "--strain - --transient-strain); set, kn does not depend on --strain",
    )
    grp.add_argument(
        "--overlap-tolerance",
        type=float,
        default=m.overlap_tolerance,
        help="flag a run whose production largest overlap exceeds (1 + this) * --overlap-target",
    )
    grp.add_argument(
        "--kn-start-strain", type=float, default=m.kn_start_strain, help="tuned: strain the adaptation starts"
    )
    grp.add_argument(
        "--kn-memory-strain", type=float, default=m.kn_memory_strain, help="tuned: relaxation strain of kn"
    )
    grp.add_argument(
        "--kn-window-strain",
        type=float,
        default=m.kn_window_strain,
        help="tuned: trailing strain of the overlap statistics",
    )
    grp.add_argument("--kn", type=float, default=m.kn, help="fixed: kn at every stress (F0/a)")
    grp.add_argument("--kt-ratio", type=float, default=m.kt_ratio, help="kt / kn")
    grp.add_argument("--mu", type=float, default=m.mu, help="Coulomb friction coefficient")
    grp = parser.add_argument_group("integrator")
    grp.add_argument("--method", choices=METHODS, default=g.method, help="time stepping")
    grp.add_argument("--disp-max", type=float, default=g.disp_max, help="largest displacement per step (a)")
    grp.add_argument("--gap-fraction", type=float, default=g.gap_fraction, help="largest gap change per step")
    grp.add_argument(
        "--tau-fraction", type=float, default=g.tau_fraction,
        help="dt <= this x the stiffest contact's relaxation time (default: 0.5 for ab2, 1 otherwise)",
    )  # fmt: skip
    grp.add_argument(
        "--normal-spring", choices=NORMAL_SPRINGS, default=g.normal_spring,
        help="explicit (dt below the contact relaxation time) or implicit (backward Euler) normal springs",
    )  # fmt: skip
    grp.add_argument(
        "--max-steps",
        type=int,
        default=g.max_steps,
        help="step budget (a run that reaches it is truncated); omit for none",
    )
    grp.add_argument(
        "--jam-viscosity",
        type=float,
        default=g.jam_viscosity,
        help="jammed when the mean eta_r over --jam-window steps exceeds this (inf: never stop as jammed)",
    )
    grp.add_argument(
        "--max-overlap",
        "--blowup-overlap",
        dest="blowup_overlap",
        type=float,
        default=g.blowup_overlap,
        help="the run fails when an overlap exceeds this (a); a model limit with soft contacts",
    )
    grp.add_argument("--jam-window", type=int, default=g.jam_window, help="steps of the jamming test")
    parser.set_defaults(_parser=parser)  # --initial tells the options given from the defaults


def params_from_args(args) -> RunParameters:
    """The RunParameters of a `simulate` command line; each field in the unit of its schema key
    (docs/config.md): phi dimensionless, sigma in sigma0, strains dimensionless."""
    model = ModelParameters(
        lubrication_model=args.lubrication_model,
        lub_max_gap=args.lub_max_gap,
        lub_regularization=args.lub_regularization,
        repulsion_length=args.repulsion_length,
        repulsion_scaled=args.repulsion_scaled,
        contact_stiffness=args.contact_stiffness,
        kn_per_sigma=args.kn_per_sigma,
        kn=args.kn,
        overlap_target=args.overlap_target,
        overlap_production_strain=args.overlap_production_strain,
        overlap_tolerance=args.overlap_tolerance,
        kn_start_strain=args.kn_start_strain,
        kn_memory_strain=args.kn_memory_strain,
        kn_window_strain=args.kn_window_strain,
        kt_ratio=args.kt_ratio,
        mu=args.mu,
    )
    integ = IntegratorParameters(
        method=args.method,
        disp_max=args.disp_max,
        gap_fraction=args.gap_fraction,
        tau_fraction=args.tau_fraction,
        normal_spring=args.normal_spring,
        solver=args.solver,
        max_steps=args.max_steps,
        jam_viscosity=args.jam_viscosity,
        jam_window=args.jam_window,
        blowup_overlap=args.blowup_overlap,
    )
    p = RunParameters(
        phi=args.phi,
        sigma=args.sigma,
        n=args.n,
        strain=args.strain,
        transient_strain=args.transient_strain,
        sample_interval=args.sample_interval,
        snapshot_interval=args.snapshot_interval,
        seed=args.seed,
        max_wall_minutes=args.max_wall_minutes,
        checkpoint_minutes=args.checkpoint_minutes,
        model=model,
        integrator=integ,
    )
    if args.resume and not args.checkpoint:
        raise UserError("--resume needs --checkpoint PATH")
    return p


def run_simulate(args) -> int:
    """Run one stress-controlled 2D suspension simulation (LF-DEM model) and write its sim.nc.

    Units: lengths in a, stresses in sigma0 = F0/(6 pi a^2), strain dimensionless, time in
    1/gammadot0. Starts from a seeded random configuration, from a snapshot of any sim.nc (--initial;
    its model parameters unless given here) or from a configuration file (docs/contracts.md).
    Checkpoints every --checkpoint-minutes of wall time and continues from the checkpoint with
    --resume (identical to an uninterrupted run). Exit code 2 on bad input, 3 when
    the dynamics blows up (the message names the step, the strain and the pair).

    Writes sim.nc (docs/contracts.md "sim.nc").
    """
    from forcespace.errors import ContractError
    from forcespace.simulate.initial_file import initial_state
    from forcespace.simulate.run import SimulationError, simulate

    logging.basicConfig(level=logging.INFO, format="%(message)s", stream=sys.stdout)
    params = params_from_args(args)
    params.validate()
    initial, initial_attrs = None, {}
    if args.initial:
        initial, initial_attrs = initial_state(args, params, getattr(args, "_parser", None))
    try:
        simulate(
            params,
            out=args.out,
            checkpoint=args.checkpoint,
            resume=args.resume,
            initial=initial,
            initial_attrs=initial_attrs,
            history=command_line("simulate", sys.argv[1:]),
            segment_end=args.segment_end,
            extend=args.extend,
            end_state=args.end_state,
        )
    except ContractError as err:
        raise UserError(str(err)) from err
    except SimulationError as err:
        print(f"forcespace simulate: error: {err}", file=sys.stderr)
        return 3
    return 0


def add_join_segments_arguments(parser) -> None:
    parser.add_argument("segments", nargs="+", metavar="SEGMENT", help="the run's segment files, in order")
    parser.add_argument("--out", required=True, metavar="PATH", help="output sim.nc of the whole run")


def run_join_segments(args) -> int:
    """Join the strain segments of one run (simulate --segment-end) into its sim.nc: the time series
    and snapshots end to end, the run's attributes from the last segment; equal, value for value, to
    one run made to the total strain (docs/design.md "Strain segments").

    Reads and writes sim.nc (docs/contracts.md "sim.nc").
    """
    import json

    from forcespace.errors import ContractError
    from forcespace.io import global_attrs
    from forcespace.simulate.dataset import CONTRACT_VERSION, read_run

    check_writable(args.out)
    try:
        ds = read_run(args.segments)
    except ContractError as err:
        raise UserError(str(err)) from err
    ds.attrs.pop("command", None)
    at = ds.attrs
    history = command_line("join-segments", sys.argv[1:])
    at.update(global_attrs(at["title"], json.loads(at["parameters"]), int(at["seed"]), history))
    at["contract"] = CONTRACT_VERSION
    write_dataset(ds, args.out)
    print(
        f"join-segments: {len(args.segments)} segments, {ds.sizes['sample']} samples, "
        f"{ds.sizes['snapshot']} snapshots, strain {float(at['final_strain']):.4f} "
        f"({at['stop_reason']}) -> {args.out}",
        file=sys.stderr,
    )
    return 0


COMMANDS = {
    "simulate": (add_simulate_arguments, run_simulate),
    "join-segments": (add_join_segments_arguments, run_join_segments),
}
