"""Stopping a study so that the store loses nothing: Snakemake is killed first (it would start the
next job), each simulate job gets SIGTERM and is left to write its checkpoint, the other jobs below
the study's folder are stopped, Snakemake's lock goes, and nothing outside the folder is touched.
The processes are stand-ins named as the real ones are (Snakemake's executable, a rule's script)."""

import subprocess
import sys
import time
from pathlib import Path

from forcespace.store.stopping import is_simulate, is_snakemake, stop_study

SLEEPER = "import time\nwhile True:\n    time.sleep(0.1)\n"
#: a simulate job: on SIGTERM it writes its checkpoint, then exits as the simulator does (143)
SIMULATE = """import signal, sys, time
from pathlib import Path
def checkpoint(signum, frame):
    Path("checkpoint").write_text("written")
    sys.exit(143)
signal.signal(signal.SIGTERM, checkpoint)
Path("ready").write_text("")
while True:
    time.sleep(0.1)
"""


def start(cwd, name, text):
    script = cwd / name
    script.write_text(text)
    return subprocess.Popen([sys.executable, str(script)], cwd=cwd)


def test_stop_study_checkpoints_the_simulations_and_stops_the_rest(tmp_path):
    study, outside = tmp_path / "study" / "seed1", tmp_path / "elsewhere"
    (study / ".snakemake" / "locks").mkdir(parents=True)
    (study / ".snakemake" / "locks" / "0.input.lock").write_text("")
    job = study / "results" / "md"
    job.mkdir(parents=True)
    outside.mkdir()
    procs = {
        "snakemake": start(study, "snakemake", SLEEPER),
        "simulate": start(study, "tmpab12.simulate.py", SIMULATE),
        "other": start(job, "tmpcd34.md_bisect.py", SLEEPER),
        "outside": start(outside, "tmpef56.simulate.py", SIMULATE),
    }
    try:
        t0 = time.time()
        while not ((study / "ready").exists() and (outside / "ready").exists()) and time.time() - t0 < 60:
            time.sleep(0.05)
        stopped = stop_study(tmp_path / "study", wait=30, log=lambda m: None)
        for name in ("snakemake", "simulate", "other"):
            assert procs[name].wait(timeout=30) is not None
        assert stopped["snakemake"] == [procs["snakemake"].pid]
        assert stopped["simulate"] == [procs["simulate"].pid] and stopped["unfinished"] == []
        assert procs["simulate"].returncode == 143  # its own exit, after its checkpoint
        assert (study / "checkpoint").read_text() == "written"
        assert procs["other"].pid in stopped["other"] and procs["other"].returncode != 0
        assert procs["snakemake"].returncode == -9  # killed before any job was touched
        assert not list((study / ".snakemake" / "locks").iterdir())
        assert procs["outside"].poll() is None and not (outside / "checkpoint").exists()
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.kill()
                p.wait()


#: a job that takes a few seconds, and one after it: a drain lets the first finish, starts not the second
SNAKEFILE = """
rule all:
    input: "b.txt"
rule a:
    output: "a.txt"
    shell: "echo run >> a_runs; touch started; sleep 4; touch {output}"
rule b:
    input: "a.txt"
    output: "b.txt"
    shell: "touch {output}"
"""


def test_a_drain_lets_the_running_job_finish_recorded_and_starts_no_other(tmp_path):
    study = tmp_path / "study" / "seed1"
    study.mkdir(parents=True)
    (study / "Snakefile").write_text(SNAKEFILE)
    command = [sys.executable, str(Path(sys.executable).parent / "snakemake"), "--cores", "1", "--keep-going"]
    run = subprocess.Popen(command, cwd=study, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        t0 = time.time()
        while not (study / "started").exists() and time.time() - t0 < 120:
            time.sleep(0.05)
        stopped = stop_study(tmp_path / "study", finish_within=60, log=lambda m: None)
        run.wait(timeout=30)
    finally:
        if run.poll() is None:
            run.kill()
    assert stopped["snakemake"] == []  # it exited by itself: nothing left to kill
    assert (study / "a.txt").exists() and not (study / "b.txt").exists()
    subprocess.run(command, cwd=study, check=True, capture_output=True)
    assert (study / "a_runs").read_text().count("run") == 1  # recorded done: not run again
    assert (study / "b.txt").exists()


def test_the_jobs_are_told_apart_by_their_command():
    assert is_snakemake(["/venv/bin/python", "/venv/bin/snakemake", "--profile", "x"])
    assert is_simulate(["python", "/s/.snakemake/scripts/tmpi0qbohn3.simulate.py"])
    assert is_simulate(["python", "-m", "forcespace", "simulate", "--phi", "0.8"])
    assert not is_simulate(["python", "/s/.snakemake/scripts/tmpx.join_segments.py"])
    assert not is_snakemake(["python", "-m", "forcespace", "simulate"])
