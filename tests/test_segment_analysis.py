"""A growing run is analysed once per snapshot (docs/design.md "A growing run"): the tilings, the
clusters' MST lengths and the potential stage's coarse-graining and pair counts are made per strain
segment, and the run's clusters.nc, coarse.nc and potential.nc joined from them equal, value for
value, those made from the joined run at once (same bootstrap and null-model seeds). Small: N = 100,
three segments, the first closing on a due snapshot that the join leaves out."""

import io

import numpy as np
import pytest
import xarray as xr

from forcespace.cli import main
from forcespace.errors import ContractError
from forcespace.io import write_dataset
from forcespace.simulate.dataset import read_run
from forcespace.simulate.params import RunParameters
from forcespace.simulate.run import simulate
from forcespace.store.segments import joined_counts

#: N = 100 at phi 0.78, sigma 2 flows; snapshots every 0.1 after 0.1: segment 0 (to 0.3) closes on
#: a due snapshot, which segment 1 takes again
FLOWING = dict(n=100, phi=0.78, sigma=2.0, transient_strain=0.1, sample_interval=0.01, snapshot_interval=0.1)
ENDS = (0.3, 0.45, 0.6)
L_BINS = ["0.6", "0.4"]
G = ["--dh", "0.05", "--h-max", "5", "--null-seed", "3", "--null-realizations", "3"]
FIT = ["--bootstrap", "40", "--bootstrap-seed", "2", *G]


def _run(argv):
    assert main([str(a) for a in argv]) == 0, argv


@pytest.fixture(scope="module")
def analysed(tmp_path_factory):
    """The run's files made from the joined run (`once`) and from its segments (`grown`)."""
    d = tmp_path_factory.mktemp("segments")
    segments, previous = [], None
    for k, end in enumerate(ENDS):
        out, end_state = d / f"seg{k}.nc", d / f"seg{k}.end.nc"
        simulate(
            RunParameters(strain=ENDS[-1], **FLOWING), out=out, segment_end=end, extend=previous,
            end_state=end_state, progress=io.StringIO(),
        )  # fmt: skip
        segments.append(out)
        previous = end_state
    write_dataset(read_run(segments), d / "sim.nc")
    # today's chain on the joined run
    _run(["tile", d / "sim.nc", "--out", d / "tiles.nc"])
    _run(["clusters", d / "sim.nc", d / "tiles.nc", "--out", d / "clusters.nc"])
    for l_bin in L_BINS:
        _run(
            [
                "coarse-grain",
                d / "tiles.nc",
                "--l-bin",
                l_bin,
                "--seed",
                "5",
                "--out",
                d / f"coarse{l_bin}.nc",
            ]
        )
        _run(
            [
                "potential",
                d / f"coarse{l_bin}.nc",
                "--tiles",
                d / "tiles.nc",
                *FIT,
                "--out",
                d / f"potential{l_bin}.nc",
            ]
        )
    # per segment, then the run's files from the segments' reductions
    for k, seg in enumerate(segments):
        _run(["tile", seg, "--out", d / f"tiles{k}.nc"])
        _run(["clusters", seg, d / f"tiles{k}.nc", "--out", d / f"clusters{k}.nc"])
        _run(
            [
                "coarse-segment",
                d / f"tiles{k}.nc",
                "--l-bin",
                *L_BINS,
                "--seed",
                "5",
                *G,
                "--out",
                d / f"cs{k}.nc",
            ]
        )
    ks = range(len(ENDS))
    _run(["join-clusters", *(d / f"clusters{k}.nc" for k in ks), "--out", d / "grown_clusters.nc"])
    _run(["join-tiles", *(d / f"tiles{k}.nc" for k in ks), "--out", d / "grown_tiles.nc"])
    _run([
        "potential-run", *(d / f"cs{k}.nc" for k in ks), "--l-bin", *L_BINS, "--seed", "5", *FIT,
        "--out", *(d / f"grown_potential{lb}.nc" for lb in L_BINS),
        "--out-coarse", *(d / f"grown_coarse{lb}.nc" for lb in L_BINS),
    ])  # fmt: skip
    return d


def assert_same(a, b):
    with xr.open_dataset(a) as x, xr.open_dataset(b) as y:
        assert set(x.data_vars) == set(y.data_vars), (a, set(x.data_vars) ^ set(y.data_vars))
        for name in x.data_vars:
            u, v = x[name].values, y[name].values
            assert u.shape == v.shape, f"{a}: {name} {u.shape} vs {v.shape}"
            assert np.array_equal(u, v, equal_nan=u.dtype.kind == "f"), f"{a}: {name} differs"
        return x.attrs, y.attrs


def test_the_join_leaves_out_the_closing_snapshot_the_next_segment_takes_again(analysed):
    segments = [xr.open_dataset(analysed / f"tiles{k}.nc") for k in range(len(ENDS))]
    assert segments[0].attrs["segment_end_snapshot"] == 1
    kept = joined_counts(segments, ["0", "1", "2"])
    assert kept[0] == segments[0].sizes["snapshot"] - 1 and sum(kept) >= 4
    with xr.open_dataset(analysed / "sim.nc") as sim:
        assert sum(kept) == sim.sizes["snapshot"]


def test_tiles_and_clusters_of_the_segments_join_to_the_run_at_once(analysed):
    assert_same(analysed / "tiles.nc", analysed / "grown_tiles.nc")
    once, grown = assert_same(analysed / "clusters.nc", analysed / "grown_clusters.nc")
    assert once["n_snapshots"] == grown["n_snapshots"] >= 4


@pytest.mark.parametrize("l_bin", L_BINS)
def test_coarse_and_potential_of_the_segments_equal_the_run_at_once(analysed, l_bin):
    assert_same(analysed / f"coarse{l_bin}.nc", analysed / f"grown_coarse{l_bin}.nc")
    once, grown = assert_same(analysed / f"potential{l_bin}.nc", analysed / f"grown_potential{l_bin}.nc")
    for key in (
        "n_snapshots",
        "mean_points",
        "mean_vertices",
        "null_shortfall",
        "mean_points_null",
        "fit_status",
    ):
        assert once[key] == grown[key], key
    # the comparison means something: the coarse-graining and the null are random per snapshot
    with xr.open_dataset(analysed / f"potential{l_bin}.nc") as ds:
        assert ds.attrs["g_error_method"] == "bootstrap" and np.isfinite(ds["g_null"].values).any()


def test_segments_out_of_order_are_refused_by_name(analysed):
    segments = [xr.open_dataset(analysed / f"cs{k}.nc") for k in (0, 2)]
    with pytest.raises(ContractError, match="cs2.nc.*not the next segment"):
        joined_counts(segments, [str(analysed / "cs0.nc"), str(analysed / "cs2.nc")])
    files = [str(analysed / "cs0.nc"), str(analysed / "cs2.nc")]
    out = ["--out", "a.nc", "b.nc", "--out-coarse", "c.nc", "d.nc"]
    assert main(["potential-run", *files, "--l-bin", *L_BINS, "--seed", "5", *FIT, *out]) == 2


def test_segments_of_other_settings_are_refused_by_name(analysed, tmp_path):
    argv = ["potential-run", str(analysed / "cs0.nc"), "--l-bin", *L_BINS, "--seed", "6", *FIT]
    out = [
        "--out",
        *(tmp_path / f"p{lb}.nc" for lb in L_BINS),
        "--out-coarse",
        *(tmp_path / f"c{lb}.nc" for lb in L_BINS),
    ]
    assert main([*argv, *map(str, out)]) == 2
    assert not any(tmp_path.iterdir())


def test_a_runs_snapshot_is_found_in_the_segment_that_holds_it(analysed):
    """drawn_in_file: a run's snapshot k >= 0 lies in the segment whose snapshots, counted from its
    first's index in the run, reach it; -1 only in the run's last segment. Checked against the
    joined run's strains."""
    from forcespace.store.segments import drawn_in_file

    segments = [xr.open_dataset(analysed / f"tiles{k}.nc") for k in range(len(ENDS))]
    with xr.open_dataset(analysed / "tiles.nc") as run:
        strains = run["snapshot_strain"].values
    last = len(segments) - 1
    for k in (0, 2, len(strains) - 1, -1):
        held = [(s, drawn_in_file(ds, [k], s == last)) for s, ds in enumerate(segments)]
        found = [(s, j[0]) for s, j in held if j]
        assert found, k
        for s, j in found:  # the closing snapshot of a segment is the next's first: both hold it
            assert segments[s]["snapshot_strain"].values[j] == strains[k], (k, s, j)
    assert drawn_in_file(segments[0], [-1], last=False) == []


def test_a_segment_the_store_thinned_joins_with_the_segments_after_it(analysed, tmp_path):
    """A store keeps of a figure's run its last segment's last snapshot only (keep_snapshots); the
    run continued after the import adds whole segments, and the join counts the thinned file as
    all the snapshots it had: the joined tiling is the run's from that snapshot on."""
    from forcespace.io import PLACEHOLDER, is_placeholder
    from forcespace.store.segments import drawn_in_file, keep_snapshots

    xr.Dataset(attrs={PLACEHOLDER: "dropped"}).to_netcdf(tmp_path / "seg0.nc")
    with xr.open_dataset(analysed / "tiles1.nc") as seg1:
        n1 = seg1.sizes["snapshot"]
        write_dataset(keep_snapshots(seg1.load(), [-1]), tmp_path / "once.nc")
    # stored again by the machine that imported it: still the last of all the segment had
    with xr.open_dataset(tmp_path / "once.nc") as thinned:
        assert drawn_in_file(thinned, [-1], last=True) == [0] and drawn_in_file(thinned, [0], last=True) == []
        again = keep_snapshots(thinned.load(), drawn_in_file(thinned, [-1], last=True))
    assert again.attrs["store_snapshots_of"] == n1 and list(again.attrs["store_kept_snapshots"]) == [n1 - 1]
    write_dataset(again, tmp_path / "seg1.nc")
    parts = [tmp_path / "seg0.nc", tmp_path / "seg1.nc", analysed / "tiles2.nc"]
    _run(["join-tiles", *parts, "--out", tmp_path / "joined.nc"])
    with xr.open_dataset(tmp_path / "joined.nc") as got, xr.open_dataset(analysed / "tiles.nc") as run:
        n = got.sizes["snapshot"]
        assert 1 < n < run.sizes["snapshot"]
        for name in ("snapshot_strain", "lattice", "vertex_count"):
            np.testing.assert_array_equal(got[name].values, run[name].values[-n:], err_msg=name)
        np.testing.assert_array_equal(got["height"].values, run["height"].values[-got.sizes["vertex"] :])
    # a run of which the store kept no tiling: its join is a placeholder, and reading it says so
    _run(["join-tiles", tmp_path / "seg0.nc", "--out", tmp_path / "none.nc"])
    assert is_placeholder(tmp_path / "none.nc")
    from forcespace.tiling.dataset import read_tiles

    with pytest.raises(ContractError, match="none.nc.*is a placeholder"):
        read_tiles(tmp_path / "none.nc")


def test_a_snapshot_another_file_does_not_hold_is_refused_by_name(analysed):
    from forcespace.store.segments import matching_snapshot

    with xr.open_dataset(analysed / "tiles.nc") as run, xr.open_dataset(analysed / "tiles2.nc") as seg2:
        assert matching_snapshot(run, -1, seg2, "tiles2.nc") == seg2.sizes["snapshot"] - 1
        with pytest.raises(ContractError, match="tiles2.nc.*no snapshot at strain"):
            matching_snapshot(run, 0, seg2, "tiles2.nc")
