"""Command line of the md stage: lammps-input, md-run, md-trajectory and md-state (paper Sec. VI, Fig. 10)."""

from __future__ import annotations

import sys

from forcespace.io import write_dataset
from forcespace.md.adaptive import BISECT, run_bisect
from forcespace.md.dataset import bisect_runs
from forcespace.md.inputs import MDParameters, build_inputs
from forcespace.md.runner import LammpsError, run_md
from forcespace.md.state import _is_number, classify_runs
from forcespace.md.trajectory import convert
from forcespace.schema import default


def cutoff_value(text: str):
    """--cutoff: a radius (h*) or "auto".

    Returns the radius in h*, where the pair table's radii (n,) end, or the string "auto".
    """
    return text if text == "auto" else float(text)


def add_lammps_input_arguments(parser) -> None:
    d = MDParameters()
    parser.add_argument("potential", help="potential.nc with fit_parameters (eps, s, A, h0, w)")
    parser.add_argument("--out-dir", required=True, help="folder for in.lmp and pair.table")
    parser.add_argument(
        "--box", type=float, nargs=2, default=default("md.box"), metavar=("LX", "LY"), help="box (h*)"
    )
    parser.add_argument(
        "--n-particles",
        type=int,
        nargs="+",
        default=d.n_particles,
        help="for a run by hand: particle numbers, checked now; the first is in.lmp's default N "
        "(default: none, every run gives -var N; md-run checks it)",
    )
    parser.add_argument(
        "--temperatures",
        type=float,
        nargs="+",
        default=d.temperatures,
        help="for a run by hand: target temperatures in eps_well, checked now; the first is in.lmp's "
        "default T_star (default: none, every run gives -var T_star; md-run checks it)",
    )
    parser.add_argument(
        "--t-start", type=float, default=default("md.t_start"), help="start temperature (eps_well)"
    )
    parser.add_argument(
        "--anneal-rate", type=float, default=default("md.anneal_rate"), help="cooling (eps_well/tau)"
    )
    parser.add_argument(
        "--production-steps", type=int, default=default("md.production_steps"), help="steps at T"
    )
    parser.add_argument("--timestep", type=float, default=default("md.timestep"), help="time step (tau)")
    parser.add_argument(
        "--tdamp", type=float, default=default("md.tdamp"), help="Nose-Hoover damping time (tau)"
    )
    parser.add_argument(
        "--dump-interval", type=int, default=default("md.dump_interval"), help="steps between frames"
    )
    parser.add_argument(
        "--thermo-interval", type=int, default=default("md.thermo_interval"), help="steps between thermo"
    )
    parser.add_argument("--seed", type=int, default=d.seed, help="seed of positions (velocities: seed + 1)")
    parser.add_argument(
        "--cutoff",
        type=cutoff_value,
        default=default("md.cutoff"),
        help="cut-and-shift radius (h*), or auto: where |V| stays below --cutoff-tail of the well",
    )
    parser.add_argument(
        "--cutoff-tail", type=float, default=default("md.cutoff_tail"), help="auto cutoff's tail (eps_well)"
    )
    parser.add_argument(
        "--fit-statuses",
        nargs="+",
        default=list(default("md.fit_statuses")),
        help="fit statuses of potential.nc simulated (others are refused)",
    )
    parser.add_argument("--table-points", type=int, default=default("md.table_points"), help="table points")
    parser.add_argument(
        "--table-r-min", type=float, default=default("md.table_r_min"), help="inner radius (s)"
    )
    parser.add_argument(
        "--table-spacing", choices=("r", "rsq"), default=default("md.table_spacing"), help="file grid"
    )
    parser.add_argument("--skin", type=float, default=default("md.skin"), help="neighbour-list skin (h*)")


def run_lammps_input(args) -> int:
    """Write a LAMMPS input (in.lmp) and pair table (pair.table) from a fitted potential.nc.

    Method, units and outputs: the docstring of `forcespace.md.inputs`.

    pair.table's radii (n,) in h*, energies in units of V*; in.lmp's box (2,) in h* (docs/contracts.md "LAMMPS
    inputs").
    """
    p = MDParameters(
        box=tuple(args.box), n_particles=args.n_particles, temperatures=args.temperatures,
        t_start=args.t_start, anneal_rate=args.anneal_rate, production_steps=args.production_steps,
        timestep=args.timestep, tdamp=args.tdamp, dump_interval=args.dump_interval,
        thermo_interval=args.thermo_interval, seed=args.seed,
        cutoff=args.cutoff if args.cutoff == "auto" else float(args.cutoff), cutoff_tail=args.cutoff_tail,
        fit_statuses=tuple(args.fit_statuses),
        table_points=args.table_points, table_r_min=args.table_r_min, table_spacing=args.table_spacing,
        skin=args.skin,
    )  # fmt: skip
    in_path, table_path = build_inputs(args.potential, args.out_dir, p)
    print(f"lammps-input: wrote {in_path} and {table_path}")
    return 0


def add_md_run_arguments(parser) -> None:
    parser.add_argument("input", help="the in.lmp written by lammps-input")
    parser.add_argument("--n-particles", type=int, required=True, help="number of particles N")
    parser.add_argument("--temperature", required=True,
                        help="target temperature T* (eps_well), passed to LAMMPS as written")  # fmt: skip
    parser.add_argument("--anneal-rate", help="cooling rate (eps_well/tau); default: the in.lmp's")
    parser.add_argument("--seed", type=int, help="seed of the random positions (velocities: seed + 1), "
                        "one replica of the run; default: the in.lmp's")  # fmt: skip
    parser.add_argument("--table", help="pair table (default: pair.table beside the input)")
    parser.add_argument("--log", required=True, help="LAMMPS log file of the run (kept)")
    parser.add_argument("--out", required=True, help="output netCDF file of the run")
    parser.add_argument("--work", help="scratch folder for the dump (default: work_<out stem> beside --out)")
    parser.add_argument("--lmp", help="LAMMPS executable (default: $FORCESPACE_LMP, else lmp, lmp_serial "
                        "or lmp_mpi on PATH or beside this Python)")  # fmt: skip


def run_md_run(args) -> int:
    """Run one NVT run of a lammps-input in.lmp under LAMMPS and write the run's netCDF file.

    Runs `lmp -in IN -var N N -var T_star T [-var anneal_rate R] [-var seed S] -var table TABLE -var dump
    WORK/traj.dump -log LOG -screen none -nocite` in the current folder (the pair table is checked
    first; LD_LIBRARY_PATH gets the lib/ of this Python's environment, where the pip wheel's MPI
    library lives), then turns the dump and log into OUT as `md-trajectory` does and removes WORK.
    Lengths h*, temperatures eps_well, times tau = s sqrt(m / eps_well) (see lammps-input,
    md-trajectory). Outputs: OUT (positions per frame, thermo series, production averages with
    block-average errors) and LOG (the LAMMPS log). A LAMMPS failure exits with code 1 and the tail
    of its log.

    OUT holds position (frame, particle, xy) in h* and the thermo series on (sample,) in eps_well and tau
    (docs/contracts.md "MD runs").
    """
    try:
        out = run_md(
            args.input, args.out, args.log, args.n_particles, args.temperature,
            anneal_rate=args.anneal_rate, seed=args.seed, table=args.table, work=args.work, lmp=args.lmp,
        )  # fmt: skip
    except LammpsError as err:
        print(f"md-run: {err}", file=sys.stderr)
        return 1
    print(f"md-run: wrote {out} (LAMMPS log {args.log})")
    return 0


def add_md_trajectory_arguments(parser) -> None:
    parser.add_argument("dump", help="LAMMPS dump (custom: id x y)")
    parser.add_argument("--log", required=True, help="LAMMPS log file of the run")
    parser.add_argument("--input", required=True, help="the in.lmp written by lammps-input")
    parser.add_argument("--out", required=True, help="output netCDF file")


def run_md_trajectory(args) -> int:
    """Turn a LAMMPS dump and log of one NVT run into netCDF: positions per frame, thermo series.

    Method, units and outputs: the docstring of `forcespace.md.trajectory`.

    The file: position (frame, particle, xy) in h*, thermo on (sample,) in eps_well and tau (docs/contracts.md
    "MD runs").
    """
    out = convert(args.dump, args.log, args.input, args.out)
    print(f"md-trajectory: wrote {out}")
    return 0


def add_md_state_arguments(parser) -> None:
    parser.add_argument("runs", nargs="*", help="run netCDF files (from md-trajectory) of one potential")
    parser.add_argument("--out", required=True, help="output state.nc")
    parser.add_argument(
        "--cutoff",
        default=default("md.classifier.cutoff"),
        help="cluster cutoff: first_minimum, bump_centre or a number (h*)",
    )
    parser.add_argument(
        "--size-ratio-threshold",
        type=float,
        default=default("md.classifier.size_ratio_threshold"),
        help="clustered needs the weight-average cluster size over that of uniform random points above this",
    )
    parser.add_argument(
        "--s-q-threshold",
        type=float,
        default=default("md.classifier.s_q_threshold"),
        help="clustered needs a low-q S(q) pre-peak above this",
    )
    parser.add_argument(
        "--n-sigmas",
        type=float,
        default=default("md.classifier.n_sigmas"),
        help="a statistic within this many errors of its threshold decides nothing (marginal)",
    )
    parser.add_argument(
        "--null-frames",
        type=int,
        default=default("md.classifier.null_frames"),
        help="frames of uniform random points for the null model",
    )
    parser.add_argument(
        "--null-seed", type=int, default=default("md.classifier.null_seed"), help="seed of the null model"
    )
    parser.add_argument(
        "--q-max", type=float, default=default("md.classifier.q_max"), help="largest 'low' q (1/h*)"
    )
    parser.add_argument(
        "--q-bin", type=float, default=default("md.classifier.q_bin"), help="S(q) shell width (1/h*)"
    )
    parser.add_argument(
        "--spanning-threshold",
        type=float,
        default=default("md.classifier.spanning_threshold"),
        help="percolated needs a spanning cluster in more than this fraction of frames",
    )
    parser.add_argument("--slow-anneal", nargs="*", default=[],
                        help="reruns of grid points with a slower anneal (label check)")  # fmt: skip
    parser.add_argument(
        "--n-blocks", type=int, default=default("md.classifier.n_blocks"), help="error blocks"
    )
    parser.add_argument("--boundaries", nargs="*", default=[],
                        help="md-bisect boundary files: their runs (and slow-anneal runs) join RUNS, "
                        "each density at its own temperatures")  # fmt: skip


def run_md_state(args) -> int:
    """Classify force-space MD runs as clustered, non-clustered, marginal or percolated (state.nc).

    Method, units and outputs: the docstring of `forcespace.md.state`.

    Writes state.nc (docs/contracts.md "state.nc").
    """
    settings = {
        "cutoff": float(args.cutoff) if _is_number(args.cutoff) else args.cutoff,
        "size_ratio_threshold": args.size_ratio_threshold, "s_q_threshold": args.s_q_threshold,
        "n_sigmas": args.n_sigmas, "null_frames": args.null_frames, "null_seed": args.null_seed,
        "q_max": args.q_max, "q_bin": args.q_bin, "spanning_threshold": args.spanning_threshold,
        "n_blocks": args.n_blocks,
    }  # fmt: skip
    runs, slow = list(args.runs), list(args.slow_anneal)
    for path in args.boundaries:
        runs_in, slow_in = bisect_runs(path)
        runs, slow = runs + runs_in, slow + slow_in
    parameters = {"runs": runs, "slow_anneal": slow, "boundaries": list(args.boundaries), **settings}
    history = "md-state " + " ".join([*args.runs, *args.boundaries])
    ds = classify_runs(runs, slow, settings, parameters, history, log=print, boundaries=args.boundaries)
    write_dataset(ds, args.out)
    print(f"md-state: {ds.attrs['anneal_check']}")
    print(f"md-state: wrote {args.out}")
    return 0


def add_md_bisect_arguments(parser) -> None:
    parser.add_argument("input", help="the in.lmp written by lammps-input (the protocol)")
    parser.add_argument("--table", help="pair table (default: pair.table beside the input)")
    parser.add_argument("--n-particles", type=int, required=True, help="number of particles N")
    parser.add_argument(
        "--seed", type=int, required=True, help="seed replica (positions; velocities seed + 1)"
    )
    coarse = "coarse temperatures (eps_well) on the ladder t_start - k ladder_step"
    parser.add_argument("--coarse", type=float, nargs="+", required=True, help=coarse)
    threshold = "the classifier's S(q) threshold (T_cl: the pre-peak falls through it)"
    parser.add_argument(
        "--s-q-threshold", type=float, default=default("md.classifier.s_q_threshold"), help=threshold
    )
    for key, value in BISECT.items():
        parser.add_argument(
            f"--{key.replace('_', '-')}", type=type(value), default=value, help=f"md.bisect.{key}"
        )
    parser.add_argument("--anneal-check-factor", type=float,
                        help="rerun the final bracket's ends on an anneal this much slower")  # fmt: skip
    parser.add_argument(
        "--threads",
        type=int,
        default=default("md.threads"),
        help="OpenMP threads of each lmp (OPENMP package)",
    )
    parser.add_argument("--classifier", default="{}", help="md.classifier settings as JSON (the labels)")
    parser.add_argument("--out-dir", required=True, help="folder of the run files and boundary.nc")
    parser.add_argument("--lmp", help="LAMMPS executable (as md-run)")


def run_md_bisect(args) -> int:
    """T_cl of one potential, density and seed by bisection on a shared anneal (md.adaptive).

    Method, units and outputs: the docstring of `forcespace.md.adaptive`.

    Writes boundary.nc (docs/contracts.md "MD bisection: boundary.nc") beside the run files: pre-peaks on
    (temperature,), in eps_well.
    """
    import json
    from pathlib import Path

    cfg = {key: getattr(args, key) for key in BISECT}
    table = args.table or Path(args.input).parent / "pair.table"
    try:
        out = run_bisect(
            args.input, table, args.out_dir, args.n_particles, args.seed, args.coarse,
            json.loads(args.classifier), cfg, args.s_q_threshold, args.anneal_check_factor, args.lmp,
            args.threads,
        )  # fmt: skip
    except LammpsError as err:
        print(f"md-bisect: {err}", file=sys.stderr)
        return 1
    print(f"md-bisect: wrote {out}")
    return 0


COMMANDS = {
    "lammps-input": (add_lammps_input_arguments, run_lammps_input),
    "md-run": (add_md_run_arguments, run_md_run),
    "md-trajectory": (add_md_trajectory_arguments, run_md_trajectory),
    "md-state": (add_md_state_arguments, run_md_state),
    "md-bisect": (add_md_bisect_arguments, run_md_bisect),
}
