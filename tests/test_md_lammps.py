"""LAMMPS runs with the tabulated potential: NVE energy conservation sets the time step,
a tiny sweep runs end to end under `lmp`, `md-run` runs one input (one seed replica with --seed)
and refuses bad options by name, failures carry the tail of the LAMMPS log, and (slow) the
cluster-state label is stable when the anneal is twice as slow."""

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from forcespace.cli import main
from forcespace.errors import ContractError
from forcespace.md.dataset import LABELS
from forcespace.md.inputs import MDParameters, build_inputs, read_input_parameters
from forcespace.md.runner import LammpsError, find_lmp, run_lammps
from forcespace.md.state import analyse_run
from forcespace.md.trajectory import convert
from tests.support.potentials import write_potential

#: bound on max |E(t) - E(0)| per particle (units of eps_well) over 10 tau of NVE at the default
#: time step; Verlet's energy error is O(dt^2): measured 3e-4 at dt = 0.005 tau (7e-5 at 0.0025,
#: 1.1e-3 at 0.01, 7e-3 at 0.02), so 0.005 tau keeps it below 1e-3 of the well depth
NVE_BOUND = 1e-3


def _nve_energy(tmp_path, dt, meta, n=300, box=30.0, time=10.0):
    steps = int(round(time / dt))
    eps, tau = meta["eps_well"], meta["tau"]
    (tmp_path / "in.nve").write_text(
        f"""units lj
dimension 2
atom_style atomic
region box block 0 {box} 0 {box} -0.5 0.5
create_box 1 box
mass 1 1.0
pair_style table linear {meta["table_points"]}
pair_coeff 1 1 pair.table {meta["table_keyword"]} {meta["cutoff"]}
neighbor 0.3 bin
neigh_modify every 1 delay 0 check yes
create_atoms 1 random {n} 7 NULL overlap {meta["overlap"]} maxtry 1000
fix flat all enforce2d
minimize 1e-6 1e-8 1000 10000
reset_timestep 0
velocity all create {1.0 * eps} 8 dist gaussian mom yes rot no
fix nve all nve
timestep {dt * tau}
thermo_style custom step time temp pe ke etotal
thermo_modify norm yes
thermo {max(1, steps // 200)}
run {steps}
"""
    )
    log = run_lammps(tmp_path / "in.nve", tmp_path / f"nve_{dt}.log", cwd=tmp_path)
    lines = log.read_text().splitlines()
    start = [k for k, line in enumerate(lines) if line.split()[:1] == ["Step"]][-1]
    rows = []
    for line in lines[start + 1 :]:
        if line.startswith("Loop time"):
            break
        rows.append([float(v) for v in line.split()])
    data = np.array(rows)
    return data[:, 1] / tau, data[:, 5] / eps


def test_nve_conserves_energy_and_sets_the_time_step(tmp_path):
    pot = write_potential(tmp_path / "p.nc")
    build_inputs(pot, tmp_path, MDParameters())
    meta = read_input_parameters(tmp_path / "in.lmp")
    default = MDParameters().timestep
    results = {dt: _nve_energy(tmp_path, dt, meta) for dt in (default / 2, default, 2 * default)}
    t, e = results[default]
    assert t[-1] == pytest.approx(10.0, rel=1e-6)
    assert np.abs(e - e[0]).max() <= NVE_BOUND
    drift = np.polyfit(t, e, 1)[0] * t[-1]
    assert abs(drift) <= NVE_BOUND / 10
    # second order: the energy fluctuation grows as dt^2 (factor 4 per doubling; 30% slack for the
    # different chaotic trajectories each time step follows)
    spread = {dt: np.std(e) for dt, (_, e) in results.items()}
    assert spread[default] / spread[default / 2] == pytest.approx(4.0, rel=0.3)
    assert spread[2 * default] / spread[default] == pytest.approx(4.0, rel=0.3)


def test_tiny_sweep_runs_under_lmp(tmp_path):
    """N = 200, two temperatures, a few thousand steps: lammps-input, lmp, md-trajectory, md-state."""
    pot = write_potential(tmp_path / "p.nc")
    p = MDParameters(box=(30.0, 30.0), n_particles=[200], temperatures=[0.4, 1.5], anneal_rate=0.1,
                     production_steps=2000, dump_interval=500, thermo_interval=50)  # fmt: skip
    in_path, table = build_inputs(pot, tmp_path / "md", p)
    runs = []
    for t in p.temperatures:
        dump = tmp_path / f"T{t}.dump"
        log = run_lammps(in_path, tmp_path / f"T{t}.log", {"T_star": t, "table": table, "dump": dump},
                         cwd=tmp_path, tables=[(table, "FORCESPACE")])  # fmt: skip
        code = main(["md-trajectory", str(dump), "--log", str(log), "--input", str(in_path),
                     "--out", str(tmp_path / f"T{t}.nc")])  # fmt: skip
        assert code == 0
        runs.append(tmp_path / f"T{t}.nc")
        with xr.open_dataset(runs[-1]) as ds:
            assert ds.sizes["frame"] == 2000 // 500 + 1 and ds.sizes["particle"] == 200
            assert ds.attrs["density"] == pytest.approx(200 / 900) and ds.attrs["temperature"] == t
            assert all("units" in ds[v].attrs for v in ds.variables)
            pos = ds["position"].values
            assert np.all((pos >= 0) & (pos < 30.0))  # wrapped into the box
            stage, temp = ds["stage"].values, ds["temperature"].values
            # velocity create sets exactly T_start (in eps_well); the anneal is stage 0
            assert stage[0] == 0 and temp[0] == pytest.approx(p.t_start, rel=1e-6)
            # production at T: mean within the canonical spread sqrt(2/dof) T of one sample, divided
            # by the root of the number of independent thermostat times (one per 2 tdamp)
            n_indep = p.production_steps * p.timestep / (2 * p.tdamp)
            canonical = t * np.sqrt(2 / (2 * 200 - 2)) / np.sqrt(n_indep)
            err = float(ds["production_temperature_err"])
            assert abs(float(ds["production_temperature"]) - t) <= 4 * max(err, canonical)
    code = main(["md-state", *map(str, runs), "--out", str(tmp_path / "state.nc")])
    assert code == 0
    with xr.open_dataset(tmp_path / "state.nc") as st:
        assert st.sizes["density"] == 1 and list(st["temperature"].values) == p.temperatures
        assert set(np.unique(st["label"].values)) <= set(LABELS)
        assert all("units" in st[v].attrs for v in st.variables)
        for name in ("s_q_peak", "largest_fraction", "weight_average_size"):
            assert np.all(np.isfinite(st[f"{name}_err"].values))
        np.testing.assert_allclose(st["mass_weighted_distribution"].sum("size_bin"), 1.0, rtol=1e-12)
    # Fig. 10 from these files alone: both formats written, nothing partial left behind
    from forcespace.md.dataset import read_md_state, read_run
    from forcespace.md.plot import figure_md_state
    from forcespace.plotstyle import save

    paths = [tmp_path / "fig" / "fig10_md_state.png", tmp_path / "fig" / "fig10_md_state.pdf"]
    fig = figure_md_state([[read_md_state(tmp_path / "state.nc")]], [[read_run(runs[0])]])
    assert len(fig.axes) == 2  # the state diagram and the snapshot
    written = save(fig, paths)
    assert written == paths and all(p.stat().st_size > 1000 for p in paths)
    assert sorted(x.name for x in (tmp_path / "fig").iterdir()) == sorted(p.name for p in paths)


def _md_run_argv(tmp_path, in_path, **options):
    """md-run's arguments; `options` (later on the line, so they win) override or add."""
    argv = ["md-run", str(in_path), "--n-particles", "100", "--temperature", "0.5",
            "--log", str(tmp_path / "run.lammps.log"), "--out", str(tmp_path / "run.nc")]  # fmt: skip
    for key, value in options.items():
        argv += [f"--{key.replace('_', '-')}", value]
    return argv


def test_md_run_runs_one_input_into_the_run_file(tmp_path):
    """`python -m forcespace md-run` as the md rules call it: lmp, then the dump and log converted
    (the file records this md-run command), the work folder gone.
    lmp and the library path of the wheel's MPI are found at run time, from this Python alone: the
    command runs with neither the venv's bin/ on PATH nor LD_LIBRARY_PATH set."""
    pot = write_potential(tmp_path / "p.nc")
    p = MDParameters(box=(30.0, 30.0), n_particles=[100], anneal_rate=1.0, production_steps=500,
                     dump_interval=250, thermo_interval=50)  # fmt: skip
    in_path, table = build_inputs(pot, tmp_path, p)
    env = {k: v for k, v in os.environ.items() if k not in ("LD_LIBRARY_PATH", "FORCESPACE_LMP")}
    env["PATH"] = os.pathsep.join(d for d in ("/usr/bin", "/bin") if shutil.which("lmp", path=d) is None)
    argv = _md_run_argv(tmp_path, in_path, anneal_rate="2", table=str(table))
    done = subprocess.run(
        [sys.executable, "-m", "forcespace", *argv], env=env, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert f"md-run: wrote {tmp_path / 'run.nc'}" in done.stdout
    with xr.open_dataset(tmp_path / "run.nc") as ds:
        assert ds.sizes["frame"] == 500 // 250 + 1 and ds.sizes["particle"] == 100
        assert ds.attrs["temperature"] == 0.5 and ds.attrs["anneal_rate"] == 2.0
        # the variables reach LAMMPS as written (the log's `forcespace: run` line records them)
        assert json.loads(ds.attrs["parameters"])["variables"]["anneal_rate"] == "2"
        work = tmp_path / "work_run"
        # the file records the md-run that made it (tests/test_workflow.py reruns one from it)
        assert json.loads(ds.attrs["command"]) == ["python", "-m", "forcespace", *map(str, argv)]
    assert "forcespace: done" in (tmp_path / "run.lammps.log").read_text()
    assert not work.exists()


def test_md_run_seed_makes_a_replica(tmp_path):
    """--seed is the run's LAMMPS seed (positions; velocities seed + 1), over the in.lmp's: another
    seed starts from other positions, and the run file records the seed it ran with."""
    pot = write_potential(tmp_path / "p.nc")
    p = MDParameters(box=(30.0, 30.0), n_particles=[100], anneal_rate=2.0, production_steps=500,
                     dump_interval=250, thermo_interval=50, seed=1)  # fmt: skip
    in_path, _ = build_inputs(pot, tmp_path, p)
    first = {}
    for seed in ("1", "3", None):
        out = tmp_path / f"seed{seed}" / "run.nc"
        options = {"out": str(out), "log": str(out.with_suffix(".log"))} | ({"seed": seed} if seed else {})
        assert main(_md_run_argv(tmp_path, in_path, **options)) == 0
        with xr.open_dataset(out) as ds:
            assert ds.attrs["seed"] == int(seed or p.seed)
            assert json.loads(ds.attrs["parameters"])["seed"] == int(seed or p.seed)
            first[seed] = ds["position"].values[0]
    assert not np.allclose(first["1"], first["3"])
    np.testing.assert_array_equal(first["1"], first[None])  # the in.lmp's seed 1


def test_md_run_refuses_a_bad_option_value_by_name(tmp_path, capsys):
    pot = write_potential(tmp_path / "p.nc")
    in_path, _ = build_inputs(pot, tmp_path, MDParameters(box=(30.0, 30.0), n_particles=[100]))
    # as a command: exit code 2, the option and its value named, nothing run
    argv = [sys.executable, "-m", "forcespace", *_md_run_argv(tmp_path, in_path, temperature="-0.5")]
    done = subprocess.run(argv, capture_output=True, text=True, timeout=120)
    assert done.returncode == 2, done.stderr
    assert "md-run: error: --temperature must be a positive number, got '-0.5'" in done.stderr
    (tmp_path / "work_run").mkdir()
    (tmp_path / "work_run" / "notes.txt").write_text("not a leftover dump")
    bad = {
        "--temperature": {"temperature": "hot"},
        "--anneal-rate": {"anneal_rate": "0"},
        "--seed": {"seed": "0"},
        "--table": {"table": str(tmp_path / "nothere.table")},
        "--work": {},  # holds a file that is not md-run's
        "--out": {"out": str(tmp_path / "run.txt")},
    }
    for option, options in bad.items():
        assert main(_md_run_argv(tmp_path, in_path, **options)) == 2, option
        err = capsys.readouterr().err
        assert f"md-run: error: {option} " in err, err
        assert all(v in err for v in options.values()), err
    assert main(_md_run_argv(tmp_path, "nothere.lmp")) == 2
    assert "'nothere.lmp' does not exist" in capsys.readouterr().err
    assert (tmp_path / "work_run" / "notes.txt").exists()
    assert not (tmp_path / "run.nc").exists() and not (tmp_path / "run.lammps.log").exists()
    with pytest.raises(SystemExit) as exit_info:  # argparse: not an integer
        main(_md_run_argv(tmp_path, in_path, n_particles="many"))
    assert exit_info.value.code == 2
    assert "--n-particles: invalid int value: 'many'" in capsys.readouterr().err


def test_missing_lmp_is_named(tmp_path):
    with pytest.raises(LammpsError, match="not found.*no-such-lmp"):
        find_lmp("no-such-lmp")
    with pytest.raises(LammpsError, match="not found"):
        run_lammps(tmp_path / "in.lmp", tmp_path / "log", lmp=str(tmp_path / "nothere" / "lmp"))


def test_conda_forge_executable_names_are_found(tmp_path, monkeypatch):
    """conda-forge's lammps (envs/md.yaml) installs `lmp_serial` (or `lmp_mpi`), not `lmp`."""
    exe = tmp_path / "bin" / "lmp_serial"
    exe.parent.mkdir()
    exe.write_text("#!/bin/sh\n")
    exe.chmod(0o755)
    monkeypatch.setattr(sys, "executable", str(tmp_path / "bin" / "python"))
    monkeypatch.setenv("PATH", str(tmp_path / "bin"))
    monkeypatch.delenv("FORCESPACE_LMP", raising=False)
    assert find_lmp() == str(exe)


def test_failing_lmp_raises_with_the_tail_of_its_log(tmp_path):
    pot = write_potential(tmp_path / "p.nc")
    in_path, table = build_inputs(pot, tmp_path, MDParameters(box=(10.0, 10.0), n_particles=[50], cutoff=3.0))
    # a missing table file: LAMMPS stops with an ERROR line, which the message repeats
    with pytest.raises(LammpsError, match=r"(?s)tail of .*log\.a.*ERROR.*nothere\.table"):
        run_lammps(in_path, tmp_path / "log.a", {"table": "nothere.table"}, cwd=tmp_path)
    # more particles than random insertion can place: the input quits with its own message
    with pytest.raises(LammpsError, match=r"(?s)exit code 1.*forcespace: ERROR: placed \d+ of 300"):
        run_lammps(in_path, tmp_path / "log.b", {"N": 300}, cwd=tmp_path)


def test_non_finite_table_is_caught_before_and_by_lammps(tmp_path):
    pot = write_potential(tmp_path / "p.nc")
    p = MDParameters(box=(30.0, 30.0), n_particles=[200], temperatures=[0.5], production_steps=1000,
                     anneal_rate=1.0)  # fmt: skip
    in_path, table = build_inputs(pot, tmp_path, p)
    lines = table.read_text().splitlines()
    k = next(i for i, line in enumerate(lines) if line.startswith("500 "))
    lines[k] = " ".join(lines[k].split()[:3]) + " nan"
    bad = tmp_path / "bad.table"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(ContractError, match=r"bad\.table.*'force'.*row 500"):
        run_lammps(in_path, tmp_path / "log.c", {"table": bad}, cwd=tmp_path, tables=[(bad, "FORCESPACE")])
    # unchecked, LAMMPS reads the NaN silently and fails only when the atoms blow up
    with pytest.raises(LammpsError, match=r"(?s)tail of .*Non-numeric atom coords"):
        run_lammps(in_path, tmp_path / "log.d", {"table": bad}, cwd=tmp_path)


def test_incomplete_run_is_refused_by_the_converter(tmp_path):
    pot = write_potential(tmp_path / "p.nc")
    in_path, _ = build_inputs(pot, tmp_path, MDParameters(box=(30.0, 30.0), n_particles=[100]))
    (tmp_path / "log").write_text("LAMMPS (22 Jul 2025)\nforcespace: run N=100 T_star=0.5 seed=1\n")
    (tmp_path / "dump").write_text("")
    with pytest.raises(ContractError, match=r"dump.*no frames"):
        convert(tmp_path / "dump", tmp_path / "log", in_path, tmp_path / "out.nc")
    assert not (tmp_path / "out.nc").exists()


@pytest.mark.slow
def test_label_is_stable_when_the_anneal_is_twice_as_slow(tmp_path):
    """A clustered and a non-clustered state of a shallow-bump potential, at the default anneal
    rate and at half of it (N = 500 in 50 x 50, density 0.2)."""
    pot = write_potential(tmp_path / "p.nc", A=0.1)
    base = 0.02  # the rate this test was set up at (eps_well per tau); and half of it
    p = MDParameters(box=(50.0, 50.0), n_particles=[500], production_steps=10000, dump_interval=1000)
    in_path, table = build_inputs(pot, tmp_path, p)
    labels = {}
    for t in (0.3, 1.0):
        for rate in (base, base / 2):
            stem = tmp_path / f"T{t}_r{rate}"
            variables = {"T_star": t, "anneal_rate": rate, "dump": f"{stem}.dump"}
            log = run_lammps(in_path, f"{stem}.log", variables, cwd=tmp_path)
            convert(f"{stem}.dump", log, in_path, f"{stem}.nc")
            labels[t, rate] = analyse_run(f"{stem}.nc")["label"]
    assert labels[0.3, base] == labels[0.3, base / 2] == 1
    assert labels[1.0, base] == labels[1.0, base / 2] == 0
