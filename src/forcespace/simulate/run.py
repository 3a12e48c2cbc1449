"""The run loop: stress-controlled shear from an initial state to a strain target, sim.nc output.

`simulate(params, ...)` integrates, samples the time series from strain 0 every
`sample_interval`, stores snapshots (positions, pair forces split by kind, body forces, contact
states) every `snapshot_interval` after `transient_strain`, checkpoints atomically every few
minutes of wall time, and resumes from a checkpoint to exactly the same result as an
uninterrupted run (the checkpoint holds the whole dynamic state, neighbour list included; the
dynamics uses no random numbers). Stops on the strain target, on a collapsed shear rate, or on the
wall-time / step budget. `jammed` = 1 is physics only (the shear rate collapsed); a budget stop is
`truncated` = 1, never jammed, since a run that ran out of time says nothing about the suspension
(attribute `stop_reason` says which; docs/contracts.md).

A run can be made in strain segments (`segment_end`, `extend`, `end_state`): each process stops at
its segment's end, keeps that end's checkpoint (the end state) and writes only its own samples and
snapshots; the next segment continues from the end state exactly as a resume does, so the segments
joined (`forcespace.simulate.dataset.join_segments`) equal one run to their total strain. A segment
after one that jammed or ran out of its budget computes nothing and carries its state.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import math
import os
import signal
import sys
import threading
import time
from pathlib import Path

import numpy as np
import xarray as xr

from forcespace.io import check_writable, write_dataset
from forcespace.simulate.checkpoint import (
    RunState,
    end_state_stop,
    load_checkpoint,
    save_checkpoint,
)
from forcespace.simulate.dataset import BUDGET_STOPS, Snapshot, build_sim_dataset
from forcespace.simulate.initial import box_side, random_configuration
from forcespace.simulate.integrator import PHASES, Evaluation, System, Timers
from forcespace.simulate.params import RunParameters, kn_of
from forcespace.simulate.stiffness import (
    adapted_kn,
    overlap_above_target,
    production_overlaps,
    production_values,
    tuning,
)
from forcespace.simulate.stress import lubrication_pair_forces


class SimulationError(RuntimeError):
    """The dynamics blew up (NaN or an overlap beyond the limit)."""


@contextlib.contextmanager
def _terminate_request():
    """A scheduler's SIGTERM (time limit, scancel) sets a flag instead of killing the run, so the
    loop can write a checkpoint at the next step boundary within SLURM's KillWait."""
    flag = {"requested": False}
    if threading.current_thread() is not threading.main_thread():
        yield flag
        return

    def handler(signum, frame):
        flag["requested"] = True

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield flag
    finally:
        signal.signal(signal.SIGTERM, previous)


STRESS_NOTE = (
    "stresses in sigma0 = F0/(6 pi a^2): sigma = 6 pi (sum of force dipoles + lubrication stresslets)"
    " / (Lx Ly) + solvent viscosity 1; no single-particle stresslet (LF_DEM 2D)"
)


def _probe_writable(name, path) -> None:
    """Fail before any work when `path` cannot be written (a file is created and removed)."""
    import tempfile

    from forcespace.errors import UserError

    try:
        check_writable(path)
        fd, probe = tempfile.mkstemp(dir=Path(path).parent, prefix=".probe.")
        os.close(fd)
        os.remove(probe)
    except (OSError, ValueError) as err:
        raise UserError(f"{name} {path}: cannot be written ({err})") from err


def _interaction_range(params: RunParameters) -> float:
    return 2 * params.model.size_ratio * (1 + 0.5 * params.model.lub_max_gap) + params.integrator.skin


def check_box(box, params: RunParameters, n: int) -> None:
    """Refuse a box (2,) in a whose side is not above twice the interaction range (a) of `params`
    (UserError naming n and phi)."""
    from forcespace.errors import UserError

    need = 2 * _interaction_range(params)
    if min(box) <= need:
        raise UserError(
            f"n = {n} is too small for the box: side {min(box):.3g} a at phi = {params.phi:.3g} must exceed "
            f"twice the interaction range ({need:.3g} a) for Lees-Edwards minimum images"
        )


def _record(ts, strain, tval, ev: Evaluation, kn):
    tot, hyd, rep, con = ev.stress_tensor()
    g = ev.shear_rate
    ni = int(ev.interacting.sum())
    nc = int((ev.state > 0).sum())
    row = {
        "strain": strain,
        "time": tval,
        "shear_rate": g,
        "stress_xy": tot[1],
        "stress_xy_hydro": hyd[1],
        "stress_xy_repulsive": rep[1],
        "stress_xy_contact": con[1],
        "normal_stress_difference_1": tot[0] - tot[2],
        "pressure": -0.5 * (tot[0] + tot[2]),
        "viscosity": tot[1] / g if g != 0 else np.inf,
        "frictional_fraction": nc / ni if ni else 0.0,
        "max_overlap": max(0.0, -float(ev.gap[ev.interacting].min())) if ni else 0.0,
        # over the pairs in contact (state > 0); 0 when there is none
        "mean_overlap": -float(ev.gap[ev.state > 0].mean()) if nc else 0.0,
        "kn": kn,
    }
    for k, v in row.items():
        ts[k].append(float(v))


def make_snapshot(system: System, ev: Evaluation, pos, shift, strain) -> Snapshot:
    """A sim.nc snapshot from an evaluation: interacting pairs, forces on i from j, body forces.

    pos (N, 2) and shift in a, strain dimensionless; the snapshot's arrays in a and F0 (docs/contracts.md
    "sim.nc").
    """
    k = np.flatnonzero(ev.interacting)
    lubf = lubrication_pair_forces(
        system.pi,
        system.pj,
        system.coef,
        ev.sep,
        ev.sq,
        ev.lg,
        ev.interacting,
        ev.velocity.reshape(-1),
        ev.shear_rate,
    )[k]
    sep = ev.sep[k]
    nrm = sep / np.linalg.norm(sep, axis=1)[:, None]
    tng = np.c_[-nrm[:, 1], nrm[:, 0]]
    frep = -ev.frep[k, None] * nrm
    fcon = -ev.fn[k, None] * nrm + ev.ft[k, None] * tng + ev.contact_force_increment()[k]
    body = -system.radius[:, None] * ev.velocity[:, :2]
    return Snapshot(
        strain=float(strain),
        box=system.box.copy(),
        lees_edwards_shift=float(shift),
        position=pos.copy(),
        body_force=body,
        pair_i=system.pi[k].astype(np.int32),
        pair_j=system.pj[k].astype(np.int32),
        separation=sep,
        gap=ev.gap[k],
        force_lubrication=lubf,
        force_repulsive=frep,
        force_contact=fcon,
        contact_state=ev.state[k].astype(np.int32),
    )


def _check_blowup(system: System, state, step, ev: Evaluation):
    pos = state["pos"]
    if not np.all(np.isfinite(pos)) or not np.isfinite(ev.shear_rate):
        bad = (
            int(np.flatnonzero(~np.all(np.isfinite(pos), axis=1))[0]) if not np.all(np.isfinite(pos)) else -1
        )
        raise SimulationError(
            f"blow-up at step {step}, strain {state['strain']:.6g}: NaN "
            f"(particle {bad}, shear rate {ev.shear_rate})"
        )
    lim = system.integ.blowup_overlap
    if ev.gap.size and ev.gap.min() < -lim:
        k = int(np.argmin(ev.gap))
        raise SimulationError(
            f"blow-up at step {step}, strain {state['strain']:.6g}: overlap {-ev.gap[k]:.4g} a > {lim} a "
            f"between particles {system.pi[k]} and {system.pj[k]}"
        )


def _attr(value):
    """A model parameter as a netCDF attribute: a bool as 0/1, None as "none"."""
    return "none" if value is None else int(value) if isinstance(value, bool) else value


def _dataset(run: RunState, attrs, history, timers: Timers, solver_name, wall, from_sample=0):
    """The sim dataset of the run so far; its time series from sample `from_sample` on (a segment's
    file holds its own samples, a checkpoint all of them)."""
    p = run.params
    att = {"phi": p.phi, "sigma": p.sigma, "N": int(run.radius.size), "seed": p.seed, **run.extra_attrs}
    att.update(attrs)
    m = p.model
    # netCDF has no null: an unset budget (or the tuned rule's own production) is "none"
    att.update({f"model_{k}": _attr(v) for k, v in vars(m).items()})
    att.update({f"integrator_{k}": ("none" if v is None else v) for k, v in vars(p.integrator).items()})
    largest, mean = production_overlaps(run.ts, p.transient_strain)
    att.update(
        # the stiffness the production part ran with (the tuned rule's frozen kn) and its start
        kn=run.kn,
        kt=m.kt_ratio * run.kn,
        kn_initial=kn_of(m, p.sigma),
        production_max_overlap=largest,
        production_mean_overlap=mean,
        overlap_above_target=overlap_above_target(m, largest),
        solver=solver_name,
        repulsion_form=(
            "F0 a_i a_j/(a_i+a_j) exp(-h/lambda) (LF_DEM)"
            if m.repulsion_scaled
            else "F0 exp(-h/lambda) (paper)"
        ),
        stress_normalisation=STRESS_NOTE,
        steps=run.steps,
        wall_seconds=wall,
        steps_per_strain=run.steps / run.state["strain"] if run.state["strain"] > 0 else 0.0,
    )
    att.update({f"timing_{ph}": timers[ph] for ph in PHASES})
    ts = {k: v[from_sample:] for k, v in run.ts.items()}
    return build_sim_dataset(ts, run.snapshots, run.radius, att, p.to_dict(), p.seed, history)


def initial_from_sim(path, k: int = -1):
    """(radius, box, positions, shift) of snapshot k of a sim.nc (any source, e.g. imported LF_DEM),
    or of a configuration file (forcespace.simulate.configuration, where k is ignored).

    radius (N,), box (2,), positions (N, 2) and shift in a (docs/contracts.md "sim.nc").
    """
    from forcespace.simulate.configuration import read_initial

    return read_initial(path, k)[0].as_initial()


def simulate(
    params: RunParameters,
    out=None,
    checkpoint=None,
    resume=False,
    initial=None,
    progress=None,
    history="forcespace simulate",
    timers: Timers | None = None,
    stop_after_steps: int | None = None,
    initial_attrs: dict | None = None,
    segment_end: float | None = None,
    extend=None,
    end_state=None,
) -> xr.Dataset:
    """Run one state point; returns the sim.nc dataset and writes it to `out` (atomically) if given.

    initial: None (random configuration from the seed) or (radius, box, positions, shift).
    checkpoint: path written every `params.checkpoint_minutes` of wall time; with `resume` an
    existing checkpoint is continued. stop_after_steps: stop early (tests, benchmarks).
    initial_attrs: global attributes of the output that describe `initial` (its file, overrides).
    segment_end: stop at this strain (below `params.strain`, the run's total, which a tuned
    stiffness aims at); extend: the end state of the previous segment to continue (a checkpoint of
    this segment, from `resume`, goes further); end_state: where to keep this segment's end state.
    The output then holds this segment's samples and snapshots only.

    The dataset: docs/contracts.md "sim.nc"; initial's radius (N,), box (2,), positions (N, 2) and shift in a.
    """
    params.validate()
    progress = progress or sys.stdout
    for name, path in (("out", out), ("checkpoint", checkpoint), ("end state", end_state)):
        if path is not None:
            _probe_writable(name, path)
    timers = timers or Timers()
    wall0 = time.perf_counter()
    if initial is not None:  # the state point is the initial file's (before comparing checkpoints)
        radius0, box0 = initial[0], initial[1]
        params.n = int(len(radius0))
        params.phi = float(np.sum(np.pi * np.asarray(radius0) ** 2) / (box0[0] * box0[1]))
    target = params.strain if segment_end is None else min(params.strain, float(segment_end))
    segmented = segment_end is not None or extend is not None or end_state is not None
    run, start = None, None
    if extend is not None:
        stop = _end_state_stop(extend)
        if stop["stop_reason"] != "strain":  # jammed or truncated: it stays so, nothing to compute
            return _carry(params, extend, stop, out, end_state, target, history, progress)
        start = _continued(extend, params, target)
    if resume and checkpoint is not None and Path(checkpoint).exists():
        try:
            run = load_checkpoint(checkpoint, params)
            origin = start.steps if start is not None else 0
            if run.segment_origin_steps != origin:
                raise ValueError(
                    f"it continues the segment that starts at step {run.segment_origin_steps}, not {origin}"
                )
            print(
                f"resuming from {checkpoint} at strain {run.state['strain']:.4f}", file=progress, flush=True
            )
        except (ValueError, KeyError, OSError) as err:  # other parameters or an unreadable file
            run = None
            again = f"continuing from {extend}" if start is not None else "starting afresh"
            print(f"not resuming from {checkpoint}: {err}; {again}", file=progress, flush=True)
    if run is None and start is not None:
        run = start
        print(f"continuing from {extend} at strain {run.state['strain']:.4f}", file=progress, flush=True)
    if run is None:
        if initial is None:
            side = box_side(np.r_[np.ones(params.n)], params.phi)  # rough, for the size check
            check_box((side, side), params, params.n)
            radius, box, pos = random_configuration(
                params.n, params.phi, params.seed, params.model.size_ratio
            )
            shift = 0.0
        else:
            radius, box, pos, shift = initial
        check_box(box, params, len(radius))
        run = RunState(params, np.asarray(radius, float), box, pos, shift)
    else:  # timers and wall_seconds add the time before the resume
        for ph, seconds in run.timing_before.items():
            timers[ph] += seconds
    run.extra_attrs = dict(initial_attrs or {})
    run.wall_start = wall0
    system = System(run.radius, run.box, params.sigma, params.model, params.integrator, timers)
    system.set_stiffness(run.kn)  # a resumed tuned run continues with its kn
    print(f"linear solver: {system.solver.name}", file=progress, flush=True)
    st = run.state
    if run.pi is None:
        st["spring"] = system.rebuild(st["pos"], st["shift"])
    else:  # restore the list of the checkpoint exactly
        system.rebuild(st["pos"], st["shift"])
        system.pi, system.pj = run.pi, run.pj
        from forcespace.simulate.resistance import Pattern, coefficient_table

        system.coef = coefficient_table(system.radius, run.pi, run.pj)
        system.pattern = Pattern(system.n, run.pi, run.pj)
        system.na_disp = run.na_disp
        system.strain_since = run.strain_since
    loop = _Loop(params, run, system, timers, target, checkpoint, history, progress, wall0)
    with _terminate_request() as terminate:
        stop_reason, jammed = _integrate(loop, terminate, stop_after_steps)
    return _finish(loop, stop_reason, jammed, out, target if segmented else None, end_state)


def _segment_attrs(run: RunState, segment_end: float, end_snapshot: bool, carried: bool = False) -> dict:
    """The attributes of a segment file (docs/contracts.md "sim.nc", segments)."""
    return {
        "segment_start_strain": run.segment_start_strain,
        "segment_end_strain": float(segment_end),
        "segment_samples_before": run.samples_before,
        "segment_snapshots_before": run.snapshots_before,
        "segment_end_snapshot": int(end_snapshot),
        "segment_carried": int(carried),
    }


def _save_end_state(run: RunState, scheduled, attrs, history, timers, solver_name, wall, path) -> None:
    """The checkpoint of the segment's end, kept: the whole time series, none of the snapshots, and
    the counts the next segment starts from."""
    end = copy.copy(run)
    end.snapshots = []
    end.samples_before = len(run.ts["strain"])
    end.snapshots_before = run.snapshots_before + scheduled
    end.segment_origin_steps = run.steps
    save_checkpoint(end, _dataset(end, attrs, history, timers, solver_name, wall), path, wall)


def _end_state_stop(path) -> dict:
    from forcespace.errors import UserError

    try:
        return end_state_stop(path)
    except (OSError, ValueError) as err:
        raise UserError(f"--extend {path}: {err}") from err


def _continued(path, params: RunParameters, target: float) -> RunState:
    """The run state at the end state `path`, set up for the segment that continues it to `target`.
    Other parameters are an error, not a fresh start: the segment would not continue that run."""
    from forcespace.errors import UserError

    try:
        run = load_checkpoint(path, params)
    except (ValueError, KeyError, OSError) as err:
        raise UserError(f"--extend {path}: cannot be continued ({err})") from err
    if not run.state["strain"] < target:
        raise UserError(
            f"--extend {path}: its strain {run.state['strain']:g} is not below the segment's end {target:g}"
        )
    run.segment_origin_steps = run.steps
    run.segment_start_strain = run.state["strain"]
    return run


def _carry(params, extend, stop, out, end_state, target, history, progress) -> xr.Dataset:
    """A segment after a jam or a budget stop: no step; an empty segment file with the run's state,
    and the end state passed on unchanged."""
    with xr.open_dataset(extend) as source:
        source.load()
    radius, box, pos = (source[k].values for k in ("radius", "ckpt_box", "ckpt_position"))
    run = RunState(params, radius, box, pos, 0.0)
    run.samples_before = int(source.attrs.get("ckpt_samples_before", source.sizes["sample"]))
    run.snapshots_before = int(source.attrs.get("ckpt_snapshots_before", 0))
    run.segment_start_strain = float(stop["final_strain"])
    # the run's attributes, not the file's own (written anew) nor the checkpoint's
    own = {
        "Conventions",
        "title",
        "forcespace_version",
        "parameters",
        "seed",
        "history",
        "command",
        "contract",
    }
    attrs = {k: v for k, v in source.attrs.items() if k not in own and not k.startswith("ckpt_")}
    attrs.update(_segment_attrs(run, target, end_snapshot=False, carried=True))
    empty = {k: [] for k in run.ts}
    ds = build_sim_dataset(empty, [], run.radius, attrs, params.to_dict(), params.seed, history)
    if end_state is not None:
        write_dataset(source, end_state)
    if out is not None:
        write_dataset(ds, out)
    print(
        f"carried: the run stopped at strain {float(stop['final_strain']):.4f} ({stop['stop_reason']}); "
        "this segment computes nothing",
        file=progress,
        flush=True,
    )
    return ds


def _adapt_stiffness(run: RunState, system: System, st) -> None:
    """One step of the tuned rule (simulate.stiffness) after a sample of the transient."""
    p = run.params
    # the production the target refers to: the configured strain, else the run's own
    aimed = p.model.overlap_production_strain
    n = production_values(p.strain, p.transient_strain) if aimed is None else production_values(aimed, 0.0)
    kn = adapted_kn(p.model, run.kn, run.ts, n)
    if kn > run.kn and st.get("dt_next"):  # the next step stays below the stiffer spring's time
        st["dt_next"] *= run.kn / kn
    run.kn = kn
    system.set_stiffness(kn)


@dataclasses.dataclass
class _Loop:
    """What the step loop and the run's end share: the run, its engine and where it reports."""

    params: RunParameters
    run: RunState
    system: System
    timers: Timers
    target: float  # the strain it stops at: the run's end or its segment's
    checkpoint: object  # path or None
    history: str
    progress: object  # a text stream
    wall0: float  # perf_counter at this process's start (the budgets count from it)

    @property
    def wall_budget(self) -> float:
        minutes = self.params.max_wall_minutes
        return minutes * 60 if minutes is not None else math.inf

    @property
    def wall_origin(self) -> float:
        """The start of the run's wall_seconds: before any resume."""
        return self.wall0 - self.run.wall_before


def _integrate(loop: _Loop, terminate: dict, stop_after_steps: int | None):
    """Step until the strain `loop.target` (the run's or its segment's end), a jam or a budget;
    returns (stop_reason, jammed). `terminate["requested"]`: a SIGTERM came (_terminate_request)."""
    params, run, system, timers = loop.params, loop.run, loop.system, loop.timers
    st, target, checkpoint, progress = run.state, loop.target, loop.checkpoint, loop.progress
    ig = params.integrator
    wall0, wall_budget = loop.wall0, loop.wall_budget
    last_ckpt = last_print = t_start = time.perf_counter()
    strain0_wall = st["strain"]
    stop_reason, jammed = "strain", 0
    while st["strain"] < target - 1e-12:
        if system.needs_rebuild():
            st["spring"] = system.rebuild(st["pos"], st["shift"], st["spring"])
        strain_before, pos_before, shift_before = st["strain"], st["pos"], st["shift"]
        ev, dt = system.step(st)
        _check_blowup(system, st, run.steps, ev)
        t0 = time.perf_counter()
        if strain_before >= run.next_sample - 1e-12:
            _record(run.ts, strain_before, st["time"] - dt, ev, run.kn)
            if tuning(params.model, strain_before, params.transient_strain):
                _adapt_stiffness(run, system, st)
            run.next_sample += params.sample_interval * max(
                1, math.floor((strain_before - run.next_sample) / params.sample_interval) + 1
            )
        if strain_before >= run.next_snapshot - 1e-12:
            run.snapshots.append(make_snapshot(system, ev, pos_before, shift_before, strain_before))
            run.next_snapshot += params.snapshot_interval * max(
                1, math.floor((strain_before - run.next_snapshot) / params.snapshot_interval) + 1
            )
        timers.add("output", t0)
        slot = run.window_slots % run.window.shape[0]
        if run.slot_fresh:
            run.window[slot] = (dt, st["strain"] - strain_before)
        else:
            run.window[slot] += (dt, st["strain"] - strain_before)
        # a slot closes once it spans jam_time / jam_window: one step unless the steps are short
        # (stiff contacts of a jammed network), so the ring spans jam_time at any step size
        run.slot_fresh = run.window[slot, 0] >= ig.jam_time / run.window.shape[0]
        run.window_slots += run.slot_fresh
        run.steps += 1
        run.pi, run.pj, run.na_disp, run.strain_since = (
            system.pi,
            system.pj,
            system.na_disp,
            system.strain_since,
        )
        if run.window_slots >= run.window.shape[0] and ig.jam_window > 0:
            span = run.window[:, 0].sum()
            rate = run.window[:, 1].sum() / span
            # jam_viscosity = inf never stops (a jammed network's elastic recoil makes the mean rate
            # negative, below sigma / inf = 0)
            if (
                span >= ig.jam_time
                and math.isfinite(ig.jam_viscosity)
                and rate < params.sigma / ig.jam_viscosity
            ):
                stop_reason, jammed = "shear rate collapsed", 1
                break
        now = time.perf_counter()
        if ig.max_steps is not None and run.steps >= ig.max_steps:
            stop_reason = "step budget"
            break
        if now - wall0 > wall_budget:
            stop_reason = "wall-time budget"
            print(
                f"WARNING: wall-time budget of {params.max_wall_minutes:g} min reached at strain "
                f"{st['strain']:.4f} of {target:g}: the run is TRUNCATED (not jammed); raise "
                "max_wall_minutes or lower the strain for a complete run",
                file=progress,
                flush=True,
            )
            break
        if stop_after_steps is not None and run.steps >= stop_after_steps:
            stop_reason = "stopped"
            break
        if checkpoint is not None and (
            terminate["requested"] or now - last_ckpt > params.checkpoint_minutes * 60
        ):
            wall = run.wall_before + time.perf_counter() - run.wall_start  # timers hold the time before too
            stop = {"jammed": 0, "stop_reason": "checkpoint"}
            ds = _dataset(run, stop, loop.history, timers, system.solver.name, wall)
            save_checkpoint(run, ds, checkpoint, wall)
            last_ckpt = now
        if terminate["requested"]:
            where = f"checkpoint {checkpoint} written" if checkpoint is not None else "no checkpoint"
            print(f"SIGTERM at strain {st['strain']:.4f}: {where}; stopping", file=progress, flush=True)
            raise SystemExit(128 + signal.SIGTERM)
        if now - last_print > 10:
            rate_min = (st["strain"] - strain0_wall) / ((now - t_start) / 60)
            eta = (target - st["strain"]) / rate_min if rate_min > 0 else math.inf
            print(
                f"strain {st['strain']:.4f}/{target:g}  {rate_min:.3g} strain/min  ETA {eta:.2f} min  "
                f"steps {run.steps}",
                file=progress,
                flush=True,
            )
            last_print = now
    return stop_reason, jammed


def _finish(loop: _Loop, stop_reason, jammed, out, segment_end=None, end_state=None):
    """The final snapshot, the dataset and its atomic write; the checkpoint goes once the output exists.
    A segment (segment_end given) keeps its end state first and writes its own part."""
    params, run, system, timers = loop.params, loop.run, loop.system, loop.timers
    st, history, progress, checkpoint = run.state, loop.history, loop.progress, loop.checkpoint
    truncated = int(stop_reason in BUDGET_STOPS)
    t0 = time.perf_counter()
    early = 0
    scheduled = len(run.snapshots)  # the snapshots of the schedule in this segment (all, unsegmented)
    none_yet = not run.snapshots and not run.snapshots_before
    if (stop_reason == "strain" and st["strain"] >= run.next_snapshot - 1e-9) or none_yet:
        # the scheduled snapshot at the end of the run (a later --initial starts from it); a run
        # stopped before its transient ended keeps its final state too (attribute says so). A
        # segment's is its file's last; the next segment takes it again from its first step (the
        # schedule stays due), and the join keeps that one (simulate.dataset.join_segments)
        early = int(none_yet and st["strain"] < params.transient_strain)
        ev = system.evaluate(st["pos"], st["shift"], st["spring"])
        run.snapshots.append(make_snapshot(system, ev, st["pos"], st["shift"], st["strain"]))
    wall = time.perf_counter() - loop.wall_origin
    attrs = {
        "jammed": jammed,
        "truncated": truncated,
        "stop_reason": stop_reason,
        "final_strain": st["strain"],
        "final_time": st["time"],
        "snapshot_before_transient": early,
    }
    if end_state is not None:
        _save_end_state(run, scheduled, attrs, history, timers, system.solver.name, wall, end_state)
    if segment_end is not None:
        attrs.update(_segment_attrs(run, segment_end, end_snapshot=len(run.snapshots) > scheduled))
    ds = _dataset(run, attrs, history, timers, system.solver.name, wall, from_sample=run.samples_before)
    if out is not None:
        write_dataset(ds, out)
    timers.add("output", t0)
    print(
        f"done: strain {st['strain']:.4f}, {run.steps} steps, {wall:.1f} s, stop: {stop_reason}, "
        f"jammed {jammed}, truncated {truncated}",
        file=progress,
        flush=True,
    )
    if checkpoint is not None and out is not None and Path(checkpoint).exists():
        os.remove(checkpoint)
    return ds
