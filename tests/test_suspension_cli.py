"""The `simulate` stage on the command line: bad input, checkpoint, kill and resume."""

import io
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr

from forcespace.cli import main
from forcespace.simulate.dataset import read_sim

BASE = [
    "simulate",
    "--n",
    "150",
    "--phi",
    "0.78",
    "--sigma",
    "2",
    "--strain",
    "0.02",
    "--transient-strain",
    "0.01",
    "--snapshot-interval",
    "0.005",
    "--sample-interval",
    "0.002",
]


@pytest.mark.parametrize(
    "args, word",
    [
        (["--phi", "0.95"], "phi"),
        (["--phi", "0"], "phi"),
        (["--sigma", "0"], "sigma"),
        (["--sigma", "-1"], "sigma"),
        (["--n", "4"], "n = 4"),
        (["--strain", "-1"], "strain"),
        (["--disp-max", "0"], "disp_max"),
        (["--max-wall-minutes", "0"], "max_wall_minutes"),
        (["--max-wall-minutes", "-2"], "max_wall_minutes"),
        (["--max-steps", "0"], "max_steps"),
        (["--max-steps", "-5"], "max_steps"),
    ],
)
def test_bad_input_names_parameter_and_writes_nothing(tmp_path, capsys, args, word):
    out = tmp_path / "sim.nc"
    code = main(BASE + args + ["--out", str(out)])
    assert code == 2
    assert word in capsys.readouterr().err
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_unwritable_output(tmp_path, capsys):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        if os.access(locked, os.W_OK):
            pytest.skip("running as a user who can write anywhere")
        code = main(BASE + ["--out", str(locked / "sim.nc")])
        assert code == 2
        assert "not writable" in capsys.readouterr().err
        assert list(locked.iterdir()) == []
    finally:
        locked.chmod(0o700)


def test_output_under_a_file(tmp_path, capsys):
    blocker = tmp_path / "file.txt"
    blocker.write_text("x")
    code = main(BASE + ["--out", str(blocker / "sim.nc")])
    assert code == 2
    assert "sim.nc" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == [blocker]


def test_blowup_exit_code(tmp_path, capsys):
    out = tmp_path / "sim.nc"
    code = main(
        [
            "simulate",
            "--n",
            "150",
            "--phi",
            "0.8",
            "--sigma",
            "10",
            "--strain",
            "0.05",
            "--blowup-overlap",
            "1e-6",
            "--out",
            str(out),
        ]
    )
    assert code == 3
    err = capsys.readouterr().err
    assert "step" in err and "strain" in err and "particles" in err
    assert not out.exists()


def test_initial_from_sim_file(tmp_path):
    first = tmp_path / "a.nc"
    assert main(BASE + ["--out", str(first)]) == 0
    ds = read_sim(first)
    assert ds.sizes["snapshot"] >= 2
    second = tmp_path / "b.nc"
    assert (
        main(
            [
                "simulate",
                "--initial",
                str(first),
                "--initial-snapshot",
                "0",
                "--sigma",
                "3",
                "--strain",
                "0.01",
                "--transient-strain",
                "0",
                "--out",
                str(second),
            ]
        )
        == 0
    )
    b = read_sim(second)
    assert np.array_equal(b["position"].values[0], ds["position"].values[0])
    assert b.attrs["sigma"] == 3 and b.attrs["N"] == 150


def _cli(args):
    env = dict(os.environ, OMP_NUM_THREADS="1")
    return subprocess.Popen(
        [sys.executable, "-m", "forcespace", *args], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT
    )


def _interrupt_and_resume(tmp_path, strain, checkpoint_minutes, interrupt):
    """Run once uninterrupted and once interrupted by `interrupt(proc)` then resumed; returns the
    strain of the checkpoint the resume started from, after checking that both sim.nc agree."""
    args = BASE[:7] + ["--strain", str(strain), "--transient-strain", "0.02", "--snapshot-interval", "0.1"]
    args += ["--sample-interval", "0.005"]
    ref = tmp_path / "ref.nc"
    assert main(args + ["--out", str(ref)]) == 0
    out, ckpt = tmp_path / "sim.nc", tmp_path / "run.ckpt.nc"
    run_args = args + ["--out", str(out), "--checkpoint", str(ckpt)]
    run_args += ["--checkpoint-minutes", str(checkpoint_minutes), "--resume"]
    proc = _cli(run_args)
    interrupt(proc, ckpt)
    assert ckpt.exists() and not out.exists()
    with xr.open_dataset(ckpt) as c:
        stopped_at = float(c.attrs["ckpt_strain"])
        timers = ["wall_seconds"] + [k for k in c.attrs if k.startswith("timing_")]
        cost_before = {k: float(c.attrs[k]) for k in timers}
    assert 0 < stopped_at < strain and cost_before["wall_seconds"] > 0
    proc = _cli(run_args)
    log = proc.communicate(timeout=900)[0].decode()
    assert proc.returncode == 0, log
    assert f"resuming from {ckpt} at strain {stopped_at:.4f}" in log
    a, b = read_sim(ref), read_sim(out)
    assert not ckpt.exists()
    for name in list(a.data_vars):
        assert np.array_equal(a[name].values, b[name].values), name
    for name, seconds in cost_before.items():  # the resumed run's cost includes the part before it
        assert b.attrs[name] >= seconds, name
    return stopped_at


def test_kill_and_resume_equals_uninterrupted(tmp_path):
    """SIGKILL after a checkpoint was written, --resume: the same sim.nc as an uninterrupted run."""

    def kill(proc, ckpt):
        t0 = time.time()
        while not ckpt.exists() and proc.poll() is None and time.time() - t0 < 600:
            time.sleep(0.05)
        if proc.poll() is not None:
            pytest.fail("run finished before it could be killed: " + proc.stdout.read().decode())
        proc.send_signal(signal.SIGKILL)
        proc.wait()

    _interrupt_and_resume(tmp_path, 1.0, 0.002, kill)


def test_sigterm_writes_a_checkpoint_and_resume_equals_uninterrupted(tmp_path):
    """A scheduler's SIGTERM (time limit): the run checkpoints at the next step boundary and exits
    143; with checkpoints otherwise far apart, the resume starts where SIGTERM arrived and gives the
    same sim.nc as an uninterrupted run."""

    def terminate(proc, ckpt):
        t0, line = time.time(), b""
        while b"linear solver" not in line and time.time() - t0 < 600:
            line = proc.stdout.readline()
        time.sleep(1.0)  # some steps past the start, long before the first periodic checkpoint
        if proc.poll() is not None:
            pytest.fail("run finished before SIGTERM: " + proc.stdout.read().decode())
        proc.send_signal(signal.SIGTERM)
        log = proc.communicate(timeout=600)[0].decode()
        assert proc.returncode == 128 + signal.SIGTERM, log
        assert "SIGTERM at strain" in log

    _interrupt_and_resume(tmp_path, 4.0, 1000, terminate)


def test_config_simulate_section_schema():
    """The default config validates; a mistyped or out-of-range simulate key is rejected."""
    from pathlib import Path

    import yaml
    from snakemake.utils import validate

    root = Path(__file__).resolve().parents[1]
    schema = str(root / "workflow/schemas/config.schema.yaml")
    config = yaml.safe_load((root / "config.yaml").read_text())
    validate(config, schema)
    for key, value in (("disp_maxx", 0.01), ("method", "rk4"), ("disp_max", -1.0), ("n_particles", 2.5)):
        bad = yaml.safe_load((root / "config.yaml").read_text())
        bad["simulate"][key] = value
        with pytest.raises(Exception, match="(?i)valid"):
            validate(bad, schema)


def test_stale_checkpoint_of_other_parameters_is_ignored(tmp_path):
    ckpt = tmp_path / "run.ckpt.nc"
    args = BASE + ["--checkpoint", str(ckpt), "--checkpoint-minutes", "0.0001", "--resume"]
    # a killed run at sigma 2 would leave its checkpoint; emulate with a finished run's file
    from forcespace.simulate.checkpoint import RunState, save_checkpoint
    from forcespace.simulate.initial import random_configuration
    from forcespace.simulate.integrator import Timers
    from forcespace.simulate.params import RunParameters
    from forcespace.simulate.run import _dataset

    radius, box, pos = random_configuration(150, 0.78, 1)
    run = RunState(RunParameters(n=150, sigma=7.0), radius, box, pos, 0.0)
    run.state["spring"] = np.zeros(0)
    run.pi = run.pj = np.zeros(0, np.int64)
    run.na_disp = np.zeros((150, 2))
    ds = _dataset(run, {"jammed": 0, "stop_reason": "checkpoint"}, "test", Timers(), "superlu", 0.0)
    save_checkpoint(run, ds, ckpt, 0.0)
    out = tmp_path / "sim.nc"
    assert main(args + ["--out", str(out)]) == 0
    assert read_sim(out).attrs["sigma"] == 2


def test_resume_of_a_run_started_from_initial(tmp_path):
    """--initial with --checkpoint/--resume: the checkpoint is recognised (same state point)."""
    first = tmp_path / "a.nc"
    assert main(BASE + ["--out", str(first)]) == 0
    from forcespace.simulate.params import RunParameters
    from forcespace.simulate.run import initial_from_sim, simulate

    ckpt = tmp_path / "c.nc"
    p = RunParameters(sigma=3.0, strain=0.03, transient_strain=0.0, checkpoint_minutes=1e-9)
    part = simulate(p, checkpoint=ckpt, initial=initial_from_sim(first), stop_after_steps=5)
    assert ckpt.exists() and part.attrs["steps"] == 5
    log = io.StringIO()
    p = RunParameters(sigma=3.0, strain=0.03, transient_strain=0.0, checkpoint_minutes=1e-9)
    simulate(p, checkpoint=ckpt, resume=True, initial=initial_from_sim(first), progress=log)
    assert "resuming" in log.getvalue()


def test_resume_extends_the_strain_target(tmp_path):
    """A checkpoint continues to a later strain target than its own (only run control changed):
    the same sim.nc as an uninterrupted run to that target; a checkpoint already past the target,
    or one of another state point, starts afresh."""
    from forcespace.simulate.params import RunParameters
    from forcespace.simulate.run import simulate

    def params(strain, **kw):
        return RunParameters(n=150, strain=strain, transient_strain=0.01, snapshot_interval=0.01, **kw)

    ckpt = tmp_path / "c.nc"
    simulate(params(0.02, checkpoint_minutes=1e-9), checkpoint=ckpt, stop_after_steps=5)
    log = io.StringIO()
    resumed = simulate(params(0.04, max_wall_minutes=30.0), checkpoint=ckpt, resume=True, progress=log)
    assert "resuming" in log.getvalue()
    ref = simulate(params(0.04))
    for name in ref.data_vars:
        assert np.array_equal(ref[name].values, resumed[name].values), name
    for other, reason in ((params(0.04, sigma=3.0), "parameters: sigma"), (params(1e-4), "not before")):
        simulate(params(0.02, checkpoint_minutes=1e-9), checkpoint=ckpt, stop_after_steps=5)
        log = io.StringIO()
        simulate(other, checkpoint=ckpt, resume=True, progress=log, stop_after_steps=1)
        assert f"not resuming from {ckpt}" in log.getvalue() and reason in log.getvalue(), log.getvalue()
