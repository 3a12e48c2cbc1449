"""The mutable state of one run and its checkpoint file (docs/design.md "Design rules", checkpoints).

A checkpoint is the run's sim.nc dataset so far plus the whole dynamic state (positions, springs,
neighbour list, jam window, schedule, the contact stiffness in use, and for ab2 the last step's
rates), so that a resumed run ends
equal, value for value, to an uninterrupted one. A checkpoint written with other parameters is
refused (ValueError) and the run starts afresh.

A run made in strain segments (the workflow's `simulate.segment_strain`) keeps the checkpoint of
each segment's end, its *end state*: the next segment continues from it, as a resume does, so the
segments of a run end equal, value for value, to one run made to their total strain. An end state
holds the whole time series so far but none of the snapshots (those are in the segment files); the
run state counts what earlier segments wrote (`samples_before`, `snapshots_before`) so that each
segment writes only its own part.
"""

from __future__ import annotations

import json
import time

import numpy as np
import xarray as xr

from forcespace.io import write_dataset
from forcespace.simulate.dataset import TIMESERIES, Snapshot, snapshot
from forcespace.simulate.integrator import PHASES, PreviousRates
from forcespace.simulate.params import RunParameters, from_dict, kn_of


class RunState:
    """Mutable state of one run (what a checkpoint stores)."""

    def __init__(self, params: RunParameters, radius, box, pos, shift):
        self.params = params
        self.radius, self.box = radius, np.asarray(box, float)
        self.state = {
            "pos": np.array(pos, float),
            "shift": float(shift),
            "strain": 0.0,
            "time": 0.0,
            "spring": None,
            "dt_next": 0.0,
        }
        self.ts = {k: [] for k in TIMESERIES}
        self.snapshots: list[Snapshot] = []
        self.next_sample = 0.0
        self.next_snapshot = params.transient_strain
        self.steps = 0
        # the jam test's ring of (dt, dstrain) slots: a slot holds one step, or as many as it takes
        # to span jam_time / jam_window, so that the ring spans jam_time however small the steps
        self.window = np.zeros((max(params.integrator.jam_window, 1), 2))
        self.window_slots = 0  # slots completed so far (the ring is full once this reaches its size)
        self.slot_fresh = True  # the next step starts a new slot
        self.pi = self.pj = None
        self.na_disp = None
        self.strain_since = 0.0
        # the normal spring constant in use (F0/a): the rule's, or the tuned rule's current value
        self.kn = kn_of(params.model, params.sigma)
        self.extra_attrs: dict = {}  # e.g. where the initial state came from (simulate's initial_attrs)
        # cost before a resume (checkpointed), so that a resumed run reports its whole cost
        self.wall_before = 0.0
        self.wall_start = time.perf_counter()
        self.timing_before: dict = {}
        # the segment this process continues: the samples and scheduled snapshots of the earlier
        # segments (not in this segment's file) and the step count at its start (a checkpoint
        # written within the segment carries it, so that it is not taken for another segment's)
        self.samples_before = 0
        self.snapshots_before = 0
        self.segment_origin_steps = 0
        self.segment_start_strain = 0.0


def save_checkpoint(run: RunState, ds: xr.Dataset, path, wall: float) -> None:
    """Write `ds` (the run's sim.nc dataset so far) with the dynamic state of `run`, atomically.

    `ds` in the layout of docs/contracts.md "sim.nc", with the dynamic state beside its radius (N,):
    ckpt_box (2,) and ckpt_position (N, 2) in a, the springs on (ckpt_pair,).
    """
    st = run.state
    ds["ckpt_position"] = xr.Variable(("particle", "xy"), st["pos"], {"units": "a"})
    ds["ckpt_pair_i"] = xr.Variable(("ckpt_pair",), run.pi, {"units": "1"})
    ds["ckpt_pair_j"] = xr.Variable(("ckpt_pair",), run.pj, {"units": "1"})
    ds["ckpt_spring"] = xr.Variable(("ckpt_pair",), st["spring"], {"units": "a"})
    ds["ckpt_na_disp"] = xr.Variable(("particle", "xy"), run.na_disp, {"units": "a"})
    ds["ckpt_window"] = xr.Variable(("ckpt_window", "ckpt_col"), run.window, {"units": "1"})
    ds["ckpt_box"] = xr.Variable(("xy",), run.box, {"units": "a"})
    previous = st.get("previous_rates")  # ab2: the rates of the last step taken
    if previous is not None:
        ds["ckpt_previous_velocity"] = xr.Variable(
            ("particle", "dof"), previous.velocity, {"units": "a/time"}
        )
    ds.attrs.update(
        ckpt_shift=st["shift"],
        ckpt_strain=st["strain"],
        ckpt_time=st["time"],
        ckpt_dt_next=float(st.get("dt_next") or 0.0),
        ckpt_previous_shear_rate=previous.shear_rate if previous is not None else 0.0,
        ckpt_previous_dt=previous.dt if previous is not None else 0.0,
        ckpt_next_sample=run.next_sample,
        ckpt_next_snapshot=run.next_snapshot,
        ckpt_steps=run.steps,
        ckpt_window_slots=run.window_slots,
        ckpt_slot_fresh=int(run.slot_fresh),
        ckpt_strain_since=run.strain_since,
        ckpt_wall_seconds=wall,
        ckpt_kn=run.kn,
        ckpt_params=json.dumps(run.params.to_dict(), sort_keys=True),
        ckpt_samples_before=run.samples_before,
        ckpt_snapshots_before=run.snapshots_before,
        ckpt_segment_origin_steps=run.segment_origin_steps,
        ckpt_segment_start_strain=run.segment_start_strain,
    )
    write_dataset(ds, path)


#: run control a resume may change: the strain target (an interrupted run extended or cut short
#: before its checkpoint) and the budgets; none of them changes the trajectory up to the target
#: (except a tuned stiffness still adapting, which aims at the production's length: refused)
RESUME_MAY_CHANGE = ("strain", "max_wall_minutes", "checkpoint_minutes")


def load_checkpoint(path, params: RunParameters) -> RunState:
    """The RunState of the checkpoint `path` (a sim.nc, docs/contracts.md "sim.nc", with radius (N,),
    ckpt_box (2,) and ckpt_position (N, 2) in a) for `params`; ValueError when it was written with other
    parameters or is not before params.strain."""
    with xr.open_dataset(path) as ds:
        ds.load()
    saved, wanted = from_dict(json.loads(ds.attrs["ckpt_params"])).to_dict(), params.to_dict()
    differ = sorted(k for k in wanted if saved.get(k) != wanted[k] and k not in RESUME_MAY_CHANGE)
    if differ:
        raise ValueError(f"checkpoint {path} was written with different parameters: {', '.join(differ)}")
    if not float(ds.attrs["ckpt_strain"]) < params.strain:
        raise ValueError(
            f"checkpoint {path} is at strain {ds.attrs['ckpt_strain']:g}, not before {params.strain:g}"
        )
    adapting = (
        params.model.contact_stiffness == "tuned"
        and params.model.overlap_production_strain is None  # else the target is not the run's length
        and ds.attrs["ckpt_strain"] < params.transient_strain
    )
    if adapting and saved["strain"] != wanted["strain"]:
        raise ValueError(
            f"checkpoint {path} is in the tuned stiffness's transient, which aims at the production's "
            f"length: its strain target {saved['strain']:g} cannot change to {params.strain:g}"
        )
    if "ckpt_kn" not in ds.attrs:  # an older version's: it cannot continue a tuned stiffness
        raise ValueError(f"checkpoint {path} has no ckpt_kn (written by an older version)")
    run = RunState(
        params, ds["radius"].values, ds["ckpt_box"].values, ds["ckpt_position"].values, ds.attrs["ckpt_shift"]
    )
    run.state.update(
        strain=float(ds.attrs["ckpt_strain"]),
        time=float(ds.attrs["ckpt_time"]),
        dt_next=float(ds.attrs["ckpt_dt_next"]),
        spring=ds["ckpt_spring"].values.copy(),
    )
    if "ckpt_previous_velocity" in ds:
        run.state["previous_rates"] = PreviousRates(
            float(ds.attrs["ckpt_previous_shear_rate"]),
            ds["ckpt_previous_velocity"].values.copy(),
            float(ds.attrs["ckpt_previous_dt"]),
        )
    run.ts = {k: list(ds[k].values) for k in TIMESERIES}
    run.snapshots = [snapshot(ds, k) for k in range(ds.sizes["snapshot"])]
    run.next_sample = float(ds.attrs["ckpt_next_sample"])
    run.next_snapshot = float(ds.attrs["ckpt_next_snapshot"])
    run.steps = int(ds.attrs["ckpt_steps"])
    run.window = ds["ckpt_window"].values.copy()
    # checkpoints before the slotted ring held one step per slot
    run.window_slots = int(ds.attrs.get("ckpt_window_slots", run.steps))
    run.slot_fresh = bool(ds.attrs.get("ckpt_slot_fresh", 1))
    run.pi = ds["ckpt_pair_i"].values.astype(np.int64)
    run.pj = ds["ckpt_pair_j"].values.astype(np.int64)
    run.na_disp = ds["ckpt_na_disp"].values.copy()
    run.strain_since = float(ds.attrs["ckpt_strain_since"])
    run.kn = float(ds.attrs["ckpt_kn"])
    # the cost so far (absent from checkpoints of older versions: 0)
    run.wall_before = float(ds.attrs.get("ckpt_wall_seconds", 0.0))
    run.timing_before = {ph: float(ds.attrs.get(f"timing_{ph}", 0.0)) for ph in PHASES}
    # checkpoints of unsegmented runs (and of older versions) hold the run from its start
    run.samples_before = int(ds.attrs.get("ckpt_samples_before", 0))
    run.snapshots_before = int(ds.attrs.get("ckpt_snapshots_before", 0))
    run.segment_origin_steps = int(ds.attrs.get("ckpt_segment_origin_steps", 0))
    run.segment_start_strain = float(ds.attrs.get("ckpt_segment_start_strain", 0.0))
    return run


#: the end state's record of how its segment stopped: a run that jammed or ran out of its budget
#: is carried by every later segment, never continued
END_ATTRS = ("jammed", "truncated", "stop_reason", "final_strain", "final_time")


def checkpoint_strain(path) -> float:
    """Strain (dimensionless) of the checkpoint or end state at `path`, NaN when the file records none."""
    with xr.open_dataset(path) as ds:
        return float(ds.attrs.get("ckpt_strain", np.nan))


def end_state_stop(path) -> dict:
    """{jammed, truncated, stop_reason, final_strain, final_time} of an end state (segment end).

    Attributes of a sim.nc end state (docs/contracts.md "sim.nc"): strain dimensionless, time in 1/gammadot0.
    """
    with xr.open_dataset(path) as ds:
        missing = [k for k in END_ATTRS if k not in ds.attrs]
        if missing or "ckpt_strain" not in ds.attrs:
            lacks = ", ".join(missing) or "ckpt_strain"
            raise ValueError(f"end state {path}: not a segment's end state (no {lacks})")
        return {k: ds.attrs[k] for k in END_ATTRS}
