"""`make cholmod` (run by `make install`): Debian's libsuitesparse-dev by apt-get when root, else one
line with the command that gets CHOLMOD. A fake CHOLMOD_H stands for a machine without SuiteSparse
and a recording script for apt-get, so nothing is installed."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.skipif(shutil.which("make") is None, reason="make not installed")


def _make(*variables):
    proc = subprocess.run(
        ["make", "-s", "--no-print-directory", "-C", str(ROOT), "cholmod", *variables],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout


def _fake_apt(tmp_path):
    calls = tmp_path / "calls"
    script = tmp_path / "fake-apt-get"
    script.write_text(f'#!/bin/sh\necho "$@" >> {calls}\n')
    script.chmod(0o755)
    return script, calls


def test_without_suitesparse_prints_the_one_command_and_skips_apt_when_opted_out(tmp_path):
    script, calls = _fake_apt(tmp_path)
    out = _make(f"CHOLMOD_H={tmp_path / 'absent.h'}", "FORCESPACE_APT=0", f"APT_GET={script}")
    assert not calls.exists(), "FORCESPACE_APT=0 must not run apt-get"
    lines = [line for line in out.splitlines() if line.startswith("CHOLMOD:")]
    assert len(lines) == 1, out
    if shutil.which("apt-get"):
        assert "apt-get install -y libsuitesparse-dev" in lines[0]
        assert f"make -C {ROOT} cholmod" in lines[0]


@pytest.mark.skipif(os.geteuid() != 0 or shutil.which("apt-get") is None, reason="needs root and apt-get")
def test_as_root_with_apt_installs_libsuitesparse_dev(tmp_path):
    script, calls = _fake_apt(tmp_path)
    out = _make(f"CHOLMOD_H={tmp_path / 'absent.h'}", f"APT_GET={script}")
    assert calls.read_text().splitlines() == ["update -qq", "install -y -qq libsuitesparse-dev"]
    assert "FORCESPACE_APT=0" in out  # says how to opt out
    # the fake installed nothing: the header is still absent, so the fallback line follows
    assert "to get CHOLMOD: apt-get update && apt-get install -y libsuitesparse-dev" in out


def test_make_run_builds_the_report_and_says_where_it_and_the_figures_are():
    proc = subprocess.run(["make", "-n", "-C", str(ROOT), "run"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    run = next(k for k, line in enumerate(lines) if "snakemake --cores" in line)
    report = next(k for k, line in enumerate(lines) if "snakemake --report results/report.html" in line)
    assert run < report  # the report of the finished workflow
    assert f"{ROOT}/results/figures/" in proc.stdout and f"{ROOT}/results/report.html" in proc.stdout
