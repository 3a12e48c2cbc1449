"""A resumed run reports its whole cost: `wall_seconds` and `timing_*` of sim.nc add the time spent
before the resume, which the checkpoint stores."""

import io
import time

import pytest
import xarray as xr

from forcespace.simulate.integrator import PHASES, Timers
from forcespace.simulate.params import RunParameters
from forcespace.simulate.run import simulate

TIMERS = ["wall_seconds"] + [f"timing_{ph}" for ph in PHASES]


def _params():
    return RunParameters(
        n=150, strain=0.08, transient_strain=0.0, snapshot_interval=0.04, checkpoint_minutes=1e-9
    )


def test_resumed_timers_add_the_checkpointed_cost(tmp_path):
    ckpt = tmp_path / "run.ckpt.nc"
    simulate(_params(), checkpoint=ckpt, stop_after_steps=4, progress=io.StringIO())
    with xr.open_dataset(ckpt) as ds:
        before = {name: float(ds.attrs[name]) for name in TIMERS}
        assert before["wall_seconds"] == ds.attrs["ckpt_wall_seconds"] > 0
    # known, large costs before the resume make the sum unmistakable (a real run's are small)
    marked = {name: before[name] + 1000.0 * (k + 1) for k, name in enumerate(TIMERS)}
    with xr.open_dataset(ckpt) as ds:
        ds = ds.load()
    ds.attrs.update(marked)
    ds.attrs["ckpt_wall_seconds"] = marked["wall_seconds"]
    ds.to_netcdf(ckpt)
    log, timers = io.StringIO(), Timers()
    t0 = time.perf_counter()
    out = simulate(_params(), checkpoint=ckpt, resume=True, progress=log, timers=timers)
    elapsed = time.perf_counter() - t0
    assert "resuming" in log.getvalue() and out.attrs["stop_reason"] == "strain"
    for name in TIMERS:
        # the resumed process adds its own time, at most its elapsed wall time
        assert marked[name] <= out.attrs[name] <= marked[name] + elapsed, name
    assert out.attrs["wall_seconds"] > marked["wall_seconds"]
    assert out.attrs["timing_factorization"] > marked["timing_factorization"]  # it stepped on
    # the caller's Timers hold the whole cost too
    assert timers["factorization"] == pytest.approx(out.attrs["timing_factorization"], rel=1e-12)
