"""`forcespace compare`: two results trees value for value. Identical trees compare clean; a change
of one value, dtype, attribute or file is found and named; the volatile attributes (history,
version, measured wall times) are ignored, and nothing else is."""

import numpy as np
import pytest
import xarray as xr

from forcespace.cli import main
from forcespace.compare import compare_files, compare_trees


def _write(path, values=(1.0, 2.0, np.nan), dtype=float, **attrs):
    path.parent.mkdir(parents=True, exist_ok=True)
    ds = xr.Dataset(
        {"viscosity": ("state", np.array(values, dtype=dtype), {"units": "eta0"})},
        attrs={"history": "t0 run", "forcespace_version": "0.1.0", "wall_seconds": 1.0, "phi": 0.78, **attrs},
    )
    ds.to_netcdf(path)
    return path


def _tree(root, **kw):
    _write(root / "rheology" / "flowcurve.nc", **kw)
    _write(root / "sim" / "phi0.78_sigma2.nc")
    return root


def test_identical_trees_and_volatile_attributes(tmp_path):
    a = _tree(tmp_path / "a", ckpt_wall_seconds=1.0)
    b = _tree(
        tmp_path / "b",
        history="t1 other run",
        forcespace_version="0.2.0",
        wall_seconds=9.0,
        ckpt_wall_seconds=3.0,
    )
    assert compare_trees(a, b) == (2, [])  # NaN equals NaN; volatile attributes ignored
    assert main(["compare", str(a), str(b)]) == 0


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        ({"values": (1.0, 2.0 + 2e-16 * 2, np.nan)}, "variable 'viscosity' values differ"),
        ({"values": (1.0, 2.0, 0.0)}, "variable 'viscosity' values differ"),
        ({"phi": 0.8}, "global attribute 'phi' differs"),
        ({"seed": 1}, "global attribute 'seed' differs"),
    ],
)
def test_one_difference_is_named(tmp_path, change, expected):
    a = _write(tmp_path / "a.nc")
    b = _write(tmp_path / "b.nc", **change)
    diffs = compare_files(a, b)
    assert len(diffs) == 1 and expected in diffs[0], diffs


def test_dtype_change_is_a_difference(tmp_path):
    diffs = compare_files(_write(tmp_path / "a.nc"), _write(tmp_path / "b.nc", dtype=np.float32))
    # float32 values (and their float32 _FillValue) are not the float64 ones
    assert "a.nc: variable 'viscosity' values differ" in diffs


def test_missing_file_and_exit_code(tmp_path, capsys):
    a = _tree(tmp_path / "a")
    b = _tree(tmp_path / "b")
    (b / "sim" / "phi0.78_sigma2.nc").unlink()
    n, diffs = compare_trees(a, b)
    assert n == 1 and diffs == [f"sim/phi0.78_sigma2.nc: only in {a}"]
    assert main(["compare", str(a), str(b)]) == 1
    assert "1 differences" in capsys.readouterr().out
    assert main(["compare", str(tmp_path / "a" / "sim"), str(tmp_path / "empty")]) == 1  # nothing compared
