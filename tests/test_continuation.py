"""A longer strain continues the runs (docs/design.md "Strain segments"): a run made in strain
segments, each continued from the previous one's kept end state, joins to the run made to the total
strain at once bit for bit (the dynamics uses no random numbers and the end state holds the whole
dynamic state, as a resume's checkpoint does); a run that jammed is carried by every later segment
without a step; and raising simulate.strain in the workflow schedules the new segments and what
depends on them, never a segment that exists."""

import io
import json
import re

import numpy as np
import pytest
import xarray as xr

from forcespace.errors import ContractError, UserError
from forcespace.simulate import run as run_module
from forcespace.simulate.dataset import join_segments, read_run, read_sim, segment_ends
from forcespace.simulate.params import RunParameters
from forcespace.simulate.run import simulate
from tests.support.workflow import copy_workflow, snakemake

#: N = 100 at phi 0.78, sigma 2 flows; snapshots every 0.1 after 0.1, so that a segment end at 0.3
#: has a snapshot due there (the join must keep the next segment's, not the end's) and 0.45 has none
FLOWING = dict(n=100, phi=0.78, sigma=2.0, transient_strain=0.1, sample_interval=0.01, snapshot_interval=0.1)
#: N = 64 at phi 0.8, sigma 5 jams near strain 0.24 (the smoke grid's jammed state point)
JAMMING = dict(n=64, phi=0.8, sigma=5.0, transient_strain=0.1, sample_interval=0.01, snapshot_interval=0.1)


def _segments(tmp_path, settings, strain, ends, name="seg"):
    """The run to `strain` made in segments ending at `ends`; returns their paths."""
    paths, previous = [], None
    for k, end in enumerate(ends):
        out, end_state = tmp_path / f"{name}{k}.nc", tmp_path / f"{name}{k}.end.nc"
        simulate(
            RunParameters(strain=strain, **settings),
            out=out,
            segment_end=end,
            extend=previous,
            end_state=end_state,
            progress=io.StringIO(),
        )
        paths.append(out)
        previous = end_state
    return paths


def assert_same_run(a: xr.Dataset, b: xr.Dataset) -> None:
    """Every data variable equal value for value, and the attributes that describe the run."""
    assert set(a.data_vars) == set(b.data_vars)
    assert dict(a.sizes) == dict(b.sizes)
    for name in a.data_vars:
        x, y = a[name].values, b[name].values
        assert np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), f"{name} differs"
    for key in (
        "steps", "final_strain", "final_time", "stop_reason", "jammed", "truncated", "kn",
        "production_max_overlap", "production_mean_overlap", "snapshot_before_transient",
    ):  # fmt: skip
        assert a.attrs[key] == b.attrs[key], key


def test_segment_ends_cover_the_strain_in_fixed_lengths():
    assert segment_ends(0.6, 0.3) == [0.3, 0.6]
    assert segment_ends(0.3 * 3, 0.1) == pytest.approx([0.1 * k for k in range(1, 10)], abs=1e-12)
    assert segment_ends(0.3 * 3, 0.1)[2] == 0.3  # rounded: 3 x 0.1 is 0.30000000000000004
    assert segment_ends(1.0, 0.4) == [0.4, 0.8, 1.0]  # the last one ends at the strain
    assert segment_ends(1.0, 3.0) == [1.0]
    # raising the strain keeps every full segment's end: those segments are not rerun
    assert segment_ends(3.0, 1.5)[:1] == segment_ends(1.5, 1.5)
    with pytest.raises(ValueError, match="positive"):
        segment_ends(1.0, 0.0)


def test_segments_join_to_the_run_made_at_once_bit_for_bit(tmp_path):
    straight = simulate(RunParameters(strain=0.6, **FLOWING), progress=io.StringIO())
    assert straight.attrs["stop_reason"] == "strain"
    # made to 0.3 first, then extended to 0.6 in two more segments, as a raised strain does
    paths = _segments(tmp_path, FLOWING, 0.3, [0.3])
    previous = tmp_path / "seg0.end.nc"
    for k, end in ((1, 0.45), (2, 0.6)):
        out = tmp_path / f"seg{k}.nc"
        simulate(
            RunParameters(strain=0.6, **FLOWING), out=out, segment_end=end, extend=previous,
            end_state=tmp_path / f"seg{k}.end.nc", progress=io.StringIO(),
        )  # fmt: skip
        paths.append(out)
        previous = tmp_path / f"seg{k}.end.nc"
    segments = [read_sim(p) for p in paths]
    # the test means something: segment 0 closed on a due snapshot, which the join leaves out
    assert segments[0].attrs["segment_end_snapshot"] == 1
    assert segments[1].attrs["segment_end_snapshot"] == 0
    assert [s.sizes["sample"] for s in segments] == [30, 15, 15]
    joined = read_run(paths)
    assert_same_run(straight, joined)
    assert "segment_end_strain" not in joined.attrs and joined.attrs["segments"] == 3


def test_an_interrupted_segment_resumes_to_the_same_run(tmp_path):
    """Killed within segment 1 (its checkpoint written), resumed with its end state still given: the
    checkpoint of this segment wins, and the run is the same bit for bit; a checkpoint of another
    segment is not taken for this one's."""
    straight = simulate(RunParameters(strain=0.6, **FLOWING), progress=io.StringIO())
    (seg0,) = _segments(tmp_path, FLOWING, 0.3, [0.3])
    ckpt, end0 = tmp_path / "run.ckpt.nc", tmp_path / "seg0.end.nc"
    p = RunParameters(strain=0.6, checkpoint_minutes=1e-9, **FLOWING)
    steps = int(read_sim(seg0).attrs["steps"])  # the step count goes on from segment 0's
    simulate(
        p, checkpoint=ckpt, segment_end=0.6, extend=end0, stop_after_steps=steps + 40, progress=io.StringIO()
    )
    with xr.open_dataset(ckpt) as c:
        assert 0.3 < c.attrs["ckpt_strain"] < 0.6
    log = io.StringIO()
    out = tmp_path / "seg1.nc"
    simulate(
        p, out=out, checkpoint=ckpt, resume=True, segment_end=0.6, extend=end0,
        end_state=tmp_path / "seg1.end.nc", progress=log,
    )  # fmt: skip
    assert "resuming from" in log.getvalue() and not ckpt.exists()
    assert_same_run(straight, read_run([seg0, out]))
    # a checkpoint written within segment 0 (it starts at step 0) is refused for segment 1
    simulate(p, checkpoint=ckpt, segment_end=0.3, stop_after_steps=20, progress=io.StringIO())
    log = io.StringIO()
    again = tmp_path / "seg1b.nc"
    simulate(p, out=again, checkpoint=ckpt, resume=True, segment_end=0.6, extend=end0, progress=log)
    assert "continues the segment that starts at step 0" in log.getvalue()
    assert "continuing from" in log.getvalue()
    assert_same_run(straight, read_run([seg0, again]))


def test_a_jammed_run_is_carried_without_a_step(tmp_path, monkeypatch):
    straight = simulate(RunParameters(strain=0.6, **JAMMING), progress=io.StringIO())
    assert straight.attrs["jammed"] == 1, "the planted jam did not happen: the test would mean nothing"
    jam = straight.attrs["final_strain"]
    assert jam < 0.3
    paths = _segments(tmp_path, JAMMING, 0.3, [0.3])
    end0 = tmp_path / "seg0.end.nc"

    def no_dynamics(*args, **kwargs):
        raise AssertionError("a carried segment built the dynamics")

    monkeypatch.setattr(run_module, "System", no_dynamics)
    log = io.StringIO()
    out, end1 = tmp_path / "seg1.nc", tmp_path / "seg1.end.nc"
    simulate(
        RunParameters(strain=0.6, **JAMMING), out=out, segment_end=0.6, extend=end0, end_state=end1,
        progress=log,
    )  # fmt: skip
    assert "carried" in log.getvalue()
    carried = read_sim(out)
    assert carried.attrs["segment_carried"] == 1 and carried.attrs["jammed"] == 1
    assert carried.sizes["sample"] == carried.sizes["snapshot"] == 0
    assert carried.attrs["final_strain"] == jam
    with xr.open_dataset(end0) as a, xr.open_dataset(end1) as b:  # passed on as it was
        assert a.attrs["ckpt_steps"] == b.attrs["ckpt_steps"]
        np.testing.assert_array_equal(a["ckpt_position"].values, b["ckpt_position"].values)
    assert_same_run(straight, read_run([*paths, out]))


def test_the_join_refuses_segments_out_of_order(tmp_path):
    paths = _segments(tmp_path, FLOWING, 0.45, [0.15, 0.3, 0.45])
    segments = [read_sim(p) for p in paths]
    with pytest.raises(ContractError, match=r"seg2\.nc.*not the next segment"):
        join_segments([segments[0], segments[2]], [paths[0], paths[2]])
    with pytest.raises(ContractError, match="no segments"):
        join_segments([])


def test_an_end_state_of_other_parameters_is_an_error_not_a_fresh_start(tmp_path):
    _segments(tmp_path, FLOWING, 0.3, [0.3])
    other = {**FLOWING, "sigma": 3.0}
    with pytest.raises(UserError, match=r"seg0\.end\.nc: cannot be continued.*sigma"):
        simulate(
            RunParameters(strain=0.6, **other), out=tmp_path / "x.nc", segment_end=0.6,
            extend=tmp_path / "seg0.end.nc", progress=io.StringIO(),
        )  # fmt: skip
    with pytest.raises(UserError, match=r"not a segment's end state"):
        simulate(
            RunParameters(strain=0.6, **FLOWING), out=tmp_path / "y.nc", segment_end=0.6,
            extend=tmp_path / "seg0.nc", progress=io.StringIO(),
        )  # fmt: skip


# --------------------------------------------------------------------------- the workflow

ONE_STATE = """simulate:
  phi: [0.78]
  sigma: [2]
  n_particles: 64
  strain: {strain}
  segment_strain: 0.2
  transient_strain: 0.1
  snapshot_interval: 0.1
rheology:
  transient_strain: 0.1
md:
  potentials: [{{phi: 0.78, sigma: 2}}]
"""
TARGET = "results/rheology/flowcurve.nc"
RUN = "results/sim/phi0.78_sigma2.nc"


def _run(wd):
    done = snakemake(wd, TARGET, "--cores", "2", "--configfile", "sweeps/smoke.yaml", "one.yaml", timeout=900)
    assert done.returncode == 0, (done.stdout + done.stderr)[-5000:]


def _jobs(wd):
    result = snakemake(wd, TARGET, "-n", "--configfile", "sweeps/smoke.yaml", "one.yaml")
    text = result.stdout + result.stderr
    assert result.returncode == 0, text[-3000:]
    pattern = r"^(?:local)?rule (\w+):\n(?:    (?!output:).*\n)*    output: ([^,\n]+)"
    return set(re.findall(pattern, text, re.M))


@pytest.mark.workflow
@pytest.mark.slow
def test_a_raised_strain_schedules_the_new_segment_and_its_dependants(tmp_path):
    """Strain 0.4 (segments 0 and 1) run, then 0.6: the dry run schedules segment 2, the join and
    the flow curve, no existing segment; run, the flow curve equals that of a run to 0.6 at once."""
    (tmp_path / "raised").mkdir()
    wd = copy_workflow(tmp_path / "raised")
    (wd / "one.yaml").write_text(ONE_STATE.format(strain=0.4))
    _run(wd)
    assert _jobs(wd) == set()
    (wd / "one.yaml").write_text(ONE_STATE.format(strain=0.6))
    jobs = _jobs(wd)
    assert {(rule, out) for rule, out in jobs if rule == "simulate"} == {
        ("simulate", "results/sim/seg2/phi0.78_sigma2.nc")
    }
    assert {rule for rule, _ in jobs} == {"simulate", "join_segments", "flowcurve"}
    _run(wd)
    (tmp_path / "at_once").mkdir()
    ref = copy_workflow(tmp_path / "at_once")
    (ref / "one.yaml").write_text(ONE_STATE.format(strain=0.6))
    _run(ref)
    assert_same_run(read_sim(ref / RUN), read_sim(wd / RUN))
    with xr.open_dataset(wd / TARGET) as a, xr.open_dataset(ref / TARGET) as b:
        np.testing.assert_array_equal(a["viscosity"].values, b["viscosity"].values)  # eta_r


@pytest.mark.workflow
def test_a_strain_of_countless_segments_is_refused_by_name(tmp_path):
    wd = copy_workflow(tmp_path)
    (wd / "long.yaml").write_text("simulate:\n  strain: 10000.0\n  segment_strain: 2.0\n")
    result = snakemake(wd, "-n", "--configfile", "long.yaml")
    text = result.stdout + result.stderr
    assert result.returncode != 0
    assert "simulate.strain = 10000.0 is 5000 segments of simulate.segment_strain = 2.0" in text


# --------------------------------------------------------------------------- the step-up start

STEP_UP = ONE_STATE.replace("sigma: [2]", "sigma: [1, 2]").replace(
    "  snapshot_interval: 0.1\n", "  snapshot_interval: 0.1\n  start: step_up\n"
)
STEP_UP_RUN = "results/sim/phi0.78_sigma2.nc"
#: the step-up start of sigma 2: sigma 1's state after its first segment (strain L = 0.2)
STEP_UP_START = "results/sim/seg0/phi0.78_sigma1.end.nc"


def test_the_step_up_start_is_the_next_lower_stress_that_flowed_in_its_first_segment(tmp_path):
    """Of the lower stresses' segment-0 end states, the highest that did not jam in it: one that
    jammed is skipped, and a run started from the chosen one starts at its end state's positions."""
    from forcespace.simulate.initial_file import read_end_state, step_up_source

    _segments(tmp_path, FLOWING, 0.6, [0.3], name="flowing")
    _segments(tmp_path, JAMMING, 0.6, [0.3], name="jamming")
    flowing, jamming = tmp_path / "flowing0.end.nc", tmp_path / "jamming0.end.nc"
    with xr.open_dataset(jamming) as ds:
        assert ds.attrs["jammed"] == 1 and ds.attrs["sigma"] > FLOWING["sigma"]  # the planted jam
    assert step_up_source([flowing, jamming]) == str(flowing)
    assert step_up_source([jamming]) is None
    conf, model = read_end_state(flowing)
    with xr.open_dataset(flowing) as ds:
        np.testing.assert_array_equal(conf.position, ds["ckpt_position"].values)
        assert conf.strain == ds.attrs["ckpt_strain"] >= 0.3
        assert model == json.loads(ds.attrs["parameters"])["model"]
    started = simulate(
        RunParameters(strain=0.05, **{**FLOWING, "sigma": 3.0, "transient_strain": 0.0}),
        initial=conf.as_initial(),
        progress=io.StringIO(),
    )
    np.testing.assert_array_equal(started["position"].values[0], conf.position)


def test_simulate_starts_from_an_end_state_at_its_end_and_refuses_a_snapshot_of_it(tmp_path, capsys):
    from forcespace.cli import main

    _segments(tmp_path, FLOWING, 0.6, [0.3])
    end = tmp_path / "seg0.end.nc"
    base = ["simulate", "--sigma", "3", "--strain", "0.02", "--transient-strain", "0", "--initial", str(end)]
    assert main([*base, "--out", str(tmp_path / "up.nc")]) == 0
    up = read_sim(tmp_path / "up.nc")
    assert up.attrs["initial_kind"] == "end_state" and up.attrs["N"] == 100  # the state point is the file's
    with xr.open_dataset(end) as ds:
        np.testing.assert_array_equal(up["position"].values[0], ds["ckpt_position"].values)
        assert up.attrs["initial_strain"] == ds.attrs["ckpt_strain"]
    assert main([*base, "--initial-snapshot", "0", "--out", str(tmp_path / "no.nc")]) == 2
    assert "seg0.end.nc: an end state holds one state, its end" in capsys.readouterr().err
    assert not (tmp_path / "no.nc").exists()


@pytest.mark.workflow
@pytest.mark.slow
def test_a_raised_strain_extends_a_step_up_grid_without_rerunning_a_segment(tmp_path):
    """A step-up grid (sigma 1, 2 at phi 0.78) run to strain 2L = 0.4, then raised to 3L = 0.6: the
    dry run schedules segment 2 of each stress, the joins and the flow curve, no segment 0 or 1 (the
    start of sigma 2 is sigma 1's segment-0 end state, which the raise does not move); run, it
    equals the grid made to 0.6 at once, value for value."""
    (tmp_path / "raised").mkdir()
    wd = copy_workflow(tmp_path / "raised")
    (wd / "one.yaml").write_text(STEP_UP.format(strain=0.4))
    _run(wd)
    run = read_sim(wd / STEP_UP_RUN)
    assert run.attrs["initial_file"] == STEP_UP_START and run.attrs["initial_kind"] == "end_state"
    with xr.open_dataset(wd / STEP_UP_START) as start:  # the state at sigma 1's strain L
        assert run.attrs["initial_strain"] == start.attrs["ckpt_strain"] >= 0.2
    assert _jobs(wd) == set()
    (wd / "one.yaml").write_text(STEP_UP.format(strain=0.6))
    jobs = _jobs(wd)
    assert {out for rule, out in jobs if rule == "simulate"} == {
        "results/sim/seg2/phi0.78_sigma1.nc",
        "results/sim/seg2/phi0.78_sigma2.nc",
    }
    assert sorted(rule for rule, _ in jobs) == ["flowcurve", *["join_segments"] * 2, *["simulate"] * 2]
    _run(wd)
    (tmp_path / "at_once").mkdir()
    ref = copy_workflow(tmp_path / "at_once")
    (ref / "one.yaml").write_text(STEP_UP.format(strain=0.6))
    _run(ref)
    for key in ("phi0.78_sigma1", "phi0.78_sigma2"):
        assert_same_run(read_sim(ref / f"results/sim/{key}.nc"), read_sim(wd / f"results/sim/{key}.nc"))
    with xr.open_dataset(wd / TARGET) as a, xr.open_dataset(ref / TARGET) as b:
        np.testing.assert_array_equal(a["viscosity"].values, b["viscosity"].values)  # eta_r
        assert np.isfinite(a["viscosity"].values).sum() == 2
