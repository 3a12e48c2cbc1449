"""A strain the stored segments cannot give (forcespace.simulate.dataset.rerun_blocker): a segment
that would rerun, or run, from an end state kept without its contact springs is refused by name
before any job runs, and the stored files stay. A study can grow from the store but not be cut."""

import numpy as np
import pytest
import xarray as xr
import yaml

from forcespace.simulate.dataset import CONTINUATION_STATE, rerun_blocker
from tests.support.workflow import copy_workflow, snakemake

KEY = "phi0.78_sigma2"


def _plant(results, ends, whole):
    """Segments of run KEY to the strains `ends`; the end state of segment k whole where whole[k],
    else kept as a step-up start is (radii and positions only)."""
    for k, end in enumerate(ends):
        seg = results / f"sim/seg{k}"
        seg.mkdir(parents=True, exist_ok=True)
        xr.Dataset(attrs={"segment_end_strain": float(end)}).to_netcdf(seg / f"{KEY}.nc")
        state = {"ckpt_position": (("particle", "xy"), np.zeros((3, 2)))}
        if whole[k]:
            state |= {name: (("ckpt_pair",), np.zeros(2)) for name in CONTINUATION_STATE}
        xr.Dataset(state, attrs={"ckpt_strain": float(end)}).to_netcdf(seg / f"{KEY}.end.nc")


def test_a_study_grows_from_its_continuation_start(tmp_path):
    _plant(tmp_path, [2.0, 4.0], whole=[False, True])  # as the store keeps them
    assert rerun_blocker(tmp_path, KEY, [2.0, 4.0]) is None  # nothing to run
    assert rerun_blocker(tmp_path, KEY, [2.0, 4.0, 6.0]) is None  # segment 2 from segment 1's end
    assert rerun_blocker(tmp_path, "phi0.8_sigma2", [2.0, 4.0]) is None  # a run not made yet


def test_a_cut_below_the_stored_strain_is_refused_by_name(tmp_path):
    _plant(tmp_path, [2.0, 4.0], whole=[False, True])
    why = rerun_blocker(tmp_path, KEY, [2.0, 2.1])
    assert why and KEY in why and "segment 1 (stored to strain 4) would rerun to 2.1" in why
    assert "ckpt_spring" in why and f"sim/seg0/{KEY}.end.nc" in why
    # a segment length that moves segment 1's end (not segment 0's: that restarts the run)
    assert "segment 1 (stored to strain 4) would rerun to 3" in rerun_blocker(tmp_path, KEY, [2.0, 3.0, 4.0])


def test_a_local_run_may_be_cut(tmp_path):
    """Where every end state is whole (a run made here), a shorter strain reruns a segment: allowed."""
    _plant(tmp_path, [2.0, 4.0], whole=[True, True])
    assert rerun_blocker(tmp_path, KEY, [2.0, 2.1]) is None


@pytest.mark.workflow
def test_the_workflow_refuses_the_cut_and_keeps_the_stored_segments(tmp_path):
    copy_workflow(tmp_path)
    _plant(tmp_path / "results", [2.0, 4.0], whole=[False, True])
    layer = tmp_path / "cut.yaml"
    layer.write_text(yaml.safe_dump({"simulate": {"phi": [0.78], "sigma": [2], "strain": 2.1}}))
    before = sorted(p.relative_to(tmp_path) for p in (tmp_path / "results").rglob("*.nc"))
    result = snakemake(
        tmp_path, "--cores", "1", "--configfile", "config.yaml", str(layer), "--", f"results/sim/{KEY}.nc"
    )
    assert result.returncode != 0
    assert "simulate.strain = 2.1" in result.stderr and "segment 1 (stored to strain 4)" in result.stderr
    assert sorted(p.relative_to(tmp_path) for p in (tmp_path / "results").rglob("*.nc")) == before
