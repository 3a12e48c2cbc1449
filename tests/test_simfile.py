"""The sim.nc contract: round trip, ragged blocks, force balance residual, clear errors."""

import numpy as np
import pytest

from forcespace.errors import ContractError
from forcespace.io import write_dataset
from forcespace.simulate.dataset import TIMESERIES, Snapshot, build_sim_dataset, read_sim, snapshot


def _snap(rng, n=4, m=3, strain=0.0):
    i = rng.integers(0, n, m)
    j = (i + 1) % n
    f = rng.normal(size=(m, 2))
    body = np.zeros((n, 2))
    np.add.at(body, i, -f)
    np.add.at(body, j, f)
    return Snapshot(
        strain=strain,
        box=np.array([10.0, 10.0]),
        lees_edwards_shift=1.5,
        position=rng.uniform(0, 10, (n, 2)),
        body_force=body,
        pair_i=i,
        pair_j=j,
        separation=rng.normal(size=(m, 2)),
        gap=rng.uniform(-0.01, 0.1, m),
        force_lubrication=f,
        force_repulsive=np.zeros((m, 2)),
        force_contact=np.zeros((m, 2)),
        contact_state=np.zeros(m, int),
    )


def _dataset(snaps, n=4):
    ts = {name: np.linspace(0, 1, 5) for name in TIMESERIES}
    attrs = {"phi": 0.5, "sigma": 2.0, "N": n, "jammed": False}
    return build_sim_dataset(ts, snaps, np.ones(n), attrs, {"phi": 0.5}, 1, "test")


def test_round_trip_and_balance(tmp_path):
    rng = np.random.default_rng(0)
    snaps = [_snap(rng, m=3), _snap(rng, m=5, strain=0.5)]
    path = write_dataset(_dataset(snaps), tmp_path / "sim.nc")
    ds = read_sim(path)
    assert list(ds["interaction_count"].values) == [3, 5]
    back = snapshot(ds, -1)
    np.testing.assert_array_equal(back.pair_i, snaps[1].pair_i)
    np.testing.assert_allclose(back.force_lubrication, snaps[1].force_lubrication)
    assert np.abs(back.force_balance_residual()).max() < 1e-12
    assert back.strain == 0.5
    assert [p.name for p in tmp_path.iterdir()] == ["sim.nc"]  # no temporary left behind


def test_missing_variable_is_named(tmp_path):
    rng = np.random.default_rng(1)
    ds = _dataset([_snap(rng)]).drop_vars("gap")
    write_dataset(ds, tmp_path / "bad.nc")
    with pytest.raises(ContractError, match=r"bad.nc: variable 'gap'"):
        read_sim(tmp_path / "bad.nc")


def test_units_required_and_no_partial_file(tmp_path):
    rng = np.random.default_rng(2)
    ds = _dataset([_snap(rng)])
    del ds["gap"].attrs["units"]
    with pytest.raises(ContractError, match="units"):
        write_dataset(ds, tmp_path / "x.nc")
    assert list(tmp_path.iterdir()) == []


def test_unwritable_path_fails_early(tmp_path):
    # (root ignores permission bits, so the unwritable place is a path below a regular file)
    rng = np.random.default_rng(3)
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(ContractError, match="cannot create output directory"):
        write_dataset(_dataset([_snap(rng)]), blocker / "sub" / "sim.nc")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]
