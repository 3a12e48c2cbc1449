"""A default changed in the schema file alone changes what the simulator does: in a copy of the
package whose schema file alone is edited, a run given no flag of that parameter does something
else than the same run of the package as it is, by the amount the physics of the parameter says:

- simulate.disp_max bounds the strain of a step (gammadot dt <= disp_max), so a default below the
  step the run takes as it is raises the steps per strain to at least 1 / disp_max;
- simulate.repulsion_scaled off replaces LF_DEM's amplitude F0 a_i a_j / (a_i + a_j) by the paper's
  F0, so at the same start every pair repels (a_i + a_j) / (a_i a_j) times harder.
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import xarray as xr

from forcespace import schema

ROOT = Path(__file__).resolve().parents[1]
#: a short run of N = 100 at phi 0.8, its first snapshot the start itself; no flag of the edited keys
RUN = ["simulate", "--n", "100", "--phi", "0.8", "--sigma", "2", "--strain", "0.02"]
RUN += ["--transient-strain", "0", "--sample-interval", "0.005", "--snapshot-interval", "0.01"]
#: the schema's default of disp_max in the edited copy: below the as-is run's strain per step
DISP_MAX = 0.002


def _simulate(package_parent: Path, out: Path) -> xr.Dataset:
    env = dict(os.environ, PYTHONPATH=str(package_parent), OMP_NUM_THREADS="1")
    result = subprocess.run(
        [sys.executable, "-m", "forcespace", *RUN, "--out", str(out)],
        cwd=out.parent,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    return xr.load_dataset(out)


def _edited_package(parent: Path, name: str, old: str, new: str) -> Path:
    """A copy of the package whose schema file alone differs: simulate.<name> defaults to `new`."""
    skip = shutil.ignore_patterns("__pycache__")
    shutil.copytree(ROOT / "src" / "forcespace", parent / "forcespace", ignore=skip)
    target = parent / "forcespace" / "config.schema.yaml"
    text = target.read_text()  # in a checkout a link: the copy holds the file itself
    line = text.index(f"default: {old}\n", text.index(f"\n      {name}:\n", text.index("\n  simulate:\n")))
    target.unlink()
    target.write_text(text[:line] + f"default: {new}\n" + text[line + len(f"default: {old}\n") :])
    return parent


def _runs(tmp_path, name, old, new):
    assert not any(name.replace("_", "-") in arg for arg in RUN)  # the runs take the default
    as_is = _simulate(ROOT / "src", tmp_path / "as_is.nc")
    edited = _simulate(_edited_package(tmp_path / "edited", name, old, new), tmp_path / "edited.nc")
    start = [ds.isel(snapshot=0) for ds in (as_is, edited)]
    np.testing.assert_array_equal(start[0]["position"], start[1]["position"])  # one seed, one start
    return as_is, edited


def test_a_smaller_disp_max_in_the_schema_alone_takes_smaller_steps(tmp_path):
    old = schema.default("simulate.disp_max")
    as_is, edited = _runs(tmp_path, "disp_max", str(old), str(DISP_MAX))
    assert json.loads(edited.attrs["parameters"])["integrator"]["disp_max"] == DISP_MAX
    assert as_is.attrs["steps_per_strain"] < 1 / DISP_MAX  # the edit binds: as it is, steps are longer
    assert edited.attrs["steps_per_strain"] >= 1 / DISP_MAX  # gammadot dt <= disp_max, step by step
    assert not np.allclose(as_is["position"].values[-1], edited["position"].values[-1])


def test_the_unscaled_repulsion_as_the_schema_default_alone_repels_harder(tmp_path):
    assert schema.default("simulate.repulsion_scaled") is True
    as_is, edited = _runs(tmp_path, "repulsion_scaled", "true", "false")
    assert json.loads(edited.attrs["parameters"])["model"]["repulsion_scaled"] is False
    start = [ds.isel(snapshot=0) for ds in (as_is, edited)]
    pairs = start[0]["interaction_count"].item()
    assert pairs > 0 and start[1]["interaction_count"].item() == pairs
    i, j = (start[0][k].values[:pairs] for k in ("pair_i", "pair_j"))
    a = as_is["radius"].values
    ratio = start[1]["force_repulsive"].values[:pairs] / start[0]["force_repulsive"].values[:pairs]
    expected = ((a[i] + a[j]) / (a[i] * a[j]))[:, None] * np.ones_like(ratio)
    np.testing.assert_allclose(ratio, expected, rtol=1e-12)  # the two amplitudes at one gap
