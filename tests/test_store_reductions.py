"""The study store's reductions (store-2, docs/contracts.md "store"): a study exported and imported
gives back the files the claims read, and what the claims compute from them, equal to the study's
(N_c(s), g*, V*, the fit and the time series value for value; dN_c/ds within float32 rounding,
the one lossy choice); a run continued after the import joins the stored reductions with its new
segment's as the run made at once; a bad store is refused naming file and field; a store-1 store
still imports. Small: N = 100, two segments of 0.3 strain, snapshots every 0.1 after 0.1 (no
Snakemake: the stage commands, as the rules run them, in a scratch workflow directory)."""

import argparse
import contextlib
import io
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from forcespace.claims import curves
from forcespace.claims.claim_clusters import dilation_distance, snapshot_curves
from forcespace.cli import main
from forcespace.errors import UserError
from forcespace.potential.lbin import plateau_start
from forcespace.simulate.params import RunParameters
from forcespace.simulate.run import simulate
from forcespace.store import layout, packing
from forcespace.store.export import export_study
from forcespace.store.importing import import_study

KEY = "phi0.78_sigma2"
FLOWING = dict(n=100, phi=0.78, sigma=2.0, transient_strain=0.1, sample_interval=0.01, snapshot_interval=0.1)
ENDS = (0.3, 0.6)
L_BINS = ["0.6", "0.4"]
G = ["--dh", "0.05", "--h-max", "5", "--null-seed", "3", "--null-realizations", "3"]
FIT = ["--bootstrap", "40", "--bootstrap-seed", "2", *G]
#: float32 keeps 24 bits: a value rounded to it moves by at most 2^-24 of itself (2^-149 below
#: its smallest subnormal); a mean of same-signed values (dN_c/ds <= 0) by as much of the mean
FLOAT32 = 2.0**-24
TINY = 2.0**-149
SEGMENT_RUNS = ["clusters", "coarse", "potential", "lbin0.4"]


def _run(workdir, argv):
    with contextlib.chdir(workdir):
        assert main([str(a) for a in argv]) == 0, argv


def potentials(k_last):
    """The potential-run outputs of the run from segments 0..k_last (the primary l_bin first)."""
    out = [f"results/potential/{KEY}.nc", f"results/potential/lbin0.4/{KEY}.nc"]
    coarse = [f"results/coarse/{KEY}.nc", f"results/coarse/lbin0.4/{KEY}.nc"]
    inputs = [f"results/coarse/seg{k}/{KEY}.nc" for k in range(k_last + 1)]
    return [
        "potential-run",
        *inputs,
        "--l-bin",
        *L_BINS,
        "--seed",
        "5",
        *FIT,
        "--out",
        *out,
        "--out-coarse",
        *coarse,
    ]


def analyse_segment(workdir, k):
    """The segment jobs of segment k (tile, clusters_segment, coarse_grain), as the rules run them."""
    for sub in ("tiles", "clusters", "coarse"):
        (workdir / f"results/{sub}/seg{k}").mkdir(parents=True, exist_ok=True)
    sim, tiles = f"results/sim/seg{k}/{KEY}.nc", f"results/tiles/seg{k}/{KEY}.nc"
    _run(workdir, ["tile", sim, "--out", tiles])
    _run(workdir, ["clusters", sim, tiles, "--out", f"results/clusters/seg{k}/{KEY}.nc"])
    coarse = f"results/coarse/seg{k}/{KEY}.nc"
    _run(workdir, ["coarse-segment", tiles, "--l-bin", *L_BINS, "--seed", "5", *G, "--out", coarse])


def analyse_run(workdir, k_last):
    """The run's jobs (join_segments, clusters, potential) from segments 0..k_last."""
    for sub in ("potential/lbin0.4", "coarse/lbin0.4"):
        (workdir / "results" / sub).mkdir(parents=True, exist_ok=True)
    ks = range(k_last + 1)
    _run(
        workdir,
        ["join-segments", *(f"results/sim/seg{k}/{KEY}.nc" for k in ks), "--out", f"results/sim/{KEY}.nc"],
    )
    clusters = [f"results/clusters/seg{k}/{KEY}.nc" for k in ks]
    _run(workdir, ["join-clusters", *clusters, "--out", f"results/clusters/{KEY}.nc"])
    _run(workdir, potentials(k_last))


def simulate_segment(workdir, k):
    seg = workdir / f"results/sim/seg{k}"
    seg.mkdir(parents=True, exist_ok=True)
    previous = workdir / f"results/sim/seg{k - 1}/{KEY}.end.nc" if k else None
    simulate(
        RunParameters(strain=ENDS[-1], **FLOWING), out=seg / f"{KEY}.nc", segment_end=ENDS[k],
        extend=previous, end_state=seg / f"{KEY}.end.nc", progress=io.StringIO(),
    )  # fmt: skip


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """A study of one run in two segments (`once`), its store, and the store imported (`imported`);
    the store of its first segment only (`half`), imported and continued by the second (`continued`)."""
    base = tmp_path_factory.mktemp("reductions")
    once = base / "once"
    for k in range(len(ENDS)):
        simulate_segment(once, k)
        analyse_segment(once, k)
    analyse_run(once, len(ENDS) - 1)
    export_study(once / "results", base / "store", workdir=once, log=lambda m: None)
    imported = base / "imported"
    import_study(base / "store", imported / "results", workdir=imported, log=lambda m: None)
    # a study of the first segment, through the store, continued by the second there
    half = base / "half"
    shutil.copytree(once / "results/sim/seg0", half / "results/sim/seg0")
    analyse_segment(half, 0)
    analyse_run(half, 0)
    export_study(half / "results", base / "half_store", workdir=half, log=lambda m: None)
    continued = base / "continued"
    import_study(base / "half_store", continued / "results", workdir=continued, log=lambda m: None)
    shutil.copytree(once / "results/sim/seg1", continued / "results/sim/seg1")  # the same bits
    analyse_segment(continued, 1)
    analyse_run(continued, 1)
    return dict(once=once, imported=imported, continued=continued, store=base / "store", base=base)


def values(path):
    with xr.open_dataset(path) as ds:
        return ds.load()


def assert_equal_values(a, b, names=None):
    for name in names or a.data_vars:
        u, v = a[name].values, b[name].values
        assert u.shape == v.shape and np.array_equal(u, v, equal_nan=u.dtype.kind == "f"), name


def assert_float32(u, v, name):
    """v is u with each value rounded to float32 (or a mean of such values, all of one sign)."""
    u, v = np.asarray(u, float), np.asarray(v, float)
    assert u.shape == v.shape, name
    assert np.all(np.abs(u - v) <= FLOAT32 * np.abs(u) + TINY), f"{name}: beyond float32 rounding"


def test_the_store_keeps_curves_and_counts_and_makes_the_run_files_again(study):
    index = layout.read_index(study["store"])
    assert index["format"] == "store-3"
    kinds = {rel: e["kind"] for rel, e in index["files"].items()}
    assert kinds[f"clusters/seg0/{KEY}.nc"] == kinds[f"clusters/seg1/{KEY}.nc"] == "curves"
    assert kinds[f"coarse/seg0/{KEY}.nc"] == "counts"
    assert kinds[f"clusters/{KEY}.nc"] == "joined" and kinds[f"sim/{KEY}.nc"] == "rebuilt"
    for rel in (f"potential/{KEY}.nc", f"potential/lbin0.4/{KEY}.nc", f"coarse/lbin0.4/{KEY}.nc"):
        assert (
            kinds[rel] == "rebuilt"
            and index["commands"][index["files"][rel]["command"]][0] == "potential-run"
        )
    # one potential-run makes the four files, and the index holds it once
    assert len({index["files"][rel]["command"] for rel, kind in kinds.items() if kind == "rebuilt"}) == 2
    assert not list((study["store"] / layout.FILES).rglob("*.json"))  # one npz a stored file
    packing.unpack(study["store"] / layout.FILES / f"clusters/seg0/{KEY}.nc", study["base"] / "c.nc")
    with xr.open_dataset(study["base"] / "c.nc") as ds:
        assert "mst_length_force" not in ds and ds["dn_clusters_force_ds_snapshot"].dtype == np.float32


def test_an_imported_store_gives_the_potentials_and_time_series_value_for_value(study):
    once, imported = study["once"] / "results", study["imported"] / "results"
    for rel in (f"potential/{KEY}.nc", f"potential/lbin0.4/{KEY}.nc"):
        a, b = values(once / rel), values(imported / rel)
        assert set(a.data_vars) == set(b.data_vars)
        assert_equal_values(a, b)
        assert a.attrs["n_snapshots"] == b.attrs["n_snapshots"] >= 4
    a, b = values(once / f"sim/{KEY}.nc"), values(imported / f"sim/{KEY}.nc")
    series = [name for name in a.data_vars if a[name].dims == ("sample",)]
    assert len(series) > 10
    assert_equal_values(a, b, series)
    assert b.sizes["snapshot"] == 0 and b.attrs["store_held_snapshots"] == a.sizes["snapshot"]


@pytest.mark.parametrize("results", ["imported", "continued"])
def test_the_claims_inputs_from_the_store_equal_the_studys(study, results):
    """What claims (c), (d) and the l_bin rule compute from clusters.nc: N_c(s) per snapshot value for
    value, dN_c/ds* within float32 rounding, the mean MST length to double rounding; then the
    hump and the plateau within what those move them. `continued`: stored segment 0 + new 1."""
    a, b = (
        values(study["once"] / f"results/clusters/{KEY}.nc"),
        values(study[results] / f"results/clusters/{KEY}.nc"),
    )
    assert "mst_length_real" in a and "mst_length_real" not in b  # the comparison is of two forms
    assert_equal_values(
        a, b, ["n_clusters_real", "n_clusters_force", "n_clusters_real_err", "n_clusters_force_err"]
    )
    for name in ("dn_clusters_real_ds", "dn_clusters_force_ds"):
        assert_float32(a[name].values, b[name].values, name)
    for space in ("real", "force"):
        # the claims read dN_c/ds per snapshot in force space only; real space's mean curve (above,
        # from the stored moments) is all the store keeps of it (store-3)
        width = float(a.attrs[f"smoothing_{space}"]) if space == "force" else None
        (s, frac_a, counts_a, deriv_a), (_, frac_b, counts_b, deriv_b) = (
            snapshot_curves(x, space, width) for x in (a, b)
        )
        np.testing.assert_array_equal(counts_a, counts_b)
        np.testing.assert_array_equal(frac_a, frac_b)
        if space == "force":
            assert_float32(deriv_a, deriv_b, f"{space} dN_c/ds per snapshot")
            assert np.abs(deriv_a).max() > 1  # a derivative, not zeros
    assert "dn_clusters_real_ds_snapshot" not in b
    assert dilation_distance(b, 0.76, 0.8) == pytest.approx(dilation_distance(a, 0.76, 0.8), rel=1e-14)
    s, _, counts_a, deriv_a = snapshot_curves(a, "force", float(a.attrs["smoothing_force"]))
    _, _, counts_b, deriv_b = snapshot_curves(b, "force", float(b.attrs["smoothing_force"]))
    hump_a, hump_b = (
        curves.rate_hump(s, c, d, 0.05, 2.5) for c, d in ((counts_a, deriv_a), (counts_b, deriv_b))
    )
    plateau_a, plateau_b = plateau_start(s, counts_a, deriv_a), plateau_start(s, counts_b, deriv_b)
    for got_a, got_b in ((hump_a, hump_b), (plateau_a, plateau_b)):
        for key in ("depth", "s_dip"):
            assert got_b[key] == pytest.approx(got_a[key], rel=1e-5, abs=1e-9, nan_ok=True), key


def test_a_run_continued_after_the_import_joins_the_stored_counts_as_at_once(study):
    once, continued = study["once"] / "results", study["continued"] / "results"
    for rel in (f"potential/{KEY}.nc", f"potential/lbin0.4/{KEY}.nc"):
        assert_equal_values(values(once / rel), values(continued / rel))
    # the run's coarse.nc holds the points of the new segment's snapshots (the store kept counts)
    a, b = values(once / f"coarse/{KEY}.nc"), values(continued / f"coarse/{KEY}.nc")
    held = int(b.attrs["store_held_snapshots"])
    assert held > 0 and held + b.sizes["snapshot"] == a.sizes["snapshot"]
    np.testing.assert_array_equal(a["snapshot_strain"].values[held:], b["snapshot_strain"].values)
    n_before = int(a["point_count"].values[:held].sum())
    np.testing.assert_array_equal(a["height"].values[n_before:], b["height"].values)


def test_a_bad_store_is_refused_naming_file_and_field(study, tmp_path):
    store = tmp_path / "store"
    shutil.copytree(study["store"], store)
    index = json.loads((store / layout.INDEX).read_text())
    coarse, potential, series = (f"files/{stage}/{KEY}.nc" for stage in ("coarse/seg0", "potential", "sim"))
    changes = [
        (lambda i: i.update(format="store-9"), "store.json: field format is 'store-9', this version reads"),
        (lambda i: i.pop("runs"), "store.json: field runs is missing"),
        (lambda i: i["files"][coarse[6:]].pop("bytes"), f"store.json: {coarse}: field bytes is missing"),
        (lambda i: i["files"][potential[6:]].pop("command"), f"{potential}: field command is missing"),
        (lambda i: i["files"][series[6:]].update(kind="points"), f"{series}: field kind is 'points', not a"),
        (
            lambda i: i["files"][potential[6:]].update(command="x"),
            f"{potential}: field command is 'x', not in",
        ),
    ]
    for change, message in changes:
        bad = json.loads(json.dumps(index))
        change(bad)
        layout.write_index(store, bad)
        with pytest.raises(UserError, match=message):
            import_study(store, tmp_path / "results", workdir=tmp_path)
        assert not (tmp_path / "results").exists()  # refused before a file is written
    # a stored file that is not there
    layout.write_index(store, index)
    (store / layout.FILES / f"coarse/seg0/{KEY}.nc.npz").unlink()
    with pytest.raises(UserError, match=rf"file files/coarse/seg0/{KEY}.nc is missing"):
        import_study(store, tmp_path / "results", workdir=tmp_path)


def test_a_store_1_study_still_imports(tmp_path):
    """One run of the paper study's store-1 export (segment 0 at N = 2000, tests/data/store1_run)."""
    store = Path(__file__).resolve().parent / "data" / "store1_run"
    index = layout.read_index(store)
    assert index["format"] == "store-1"
    import_study(store, tmp_path / "results", workdir=tmp_path, log=lambda m: None)
    rel = next(rel for rel, e in index["files"].items() if e["kind"] == "segment")
    with xr.open_dataset(tmp_path / "results" / rel) as ds:
        assert ds.attrs["N"] == 2000 and ds.sizes["sample"] > 0 and ds.attrs["store_held_snapshots"] > 0
    assert sum(p.is_file() for p in (tmp_path / "results").rglob("*")) == len(index["files"])


def test_store_size_checks_the_budget_per_run_and_names_the_run_over_it(study, tmp_path, capsys):
    from forcespace.store.cli import RUN_BUDGET_BYTES, add_size_arguments, run_size

    parser = argparse.ArgumentParser()
    add_size_arguments(parser)
    assert run_size(parser.parse_args(["--store", str(study["store"])])) == 0
    size = layout.store_size(study["store"])
    assert 0 < size["per_run"][KEY] == sum(size["per_kind"].values()) < RUN_BUDGET_BYTES
    # segment 0's end state is kept as a step-up start (start_state), the last one as end_state
    assert set(size["per_kind"]) == {"curves", "counts", "segment", "end_state", "start_state"}
    store = tmp_path / "store"
    shutil.copytree(study["store"], store)
    index = json.loads((store / layout.INDEX).read_text())
    index["files"][f"clusters/seg0/{KEY}.nc"]["bytes"] = RUN_BUDGET_BYTES  # planted: one run over
    layout.write_index(store, index)
    assert run_size(parser.parse_args(["--store", str(store)])) == 1
    assert f"over budget: {KEY}" in capsys.readouterr().err


def test_real_space_dn_ds_moments_pool_to_the_mean_curve_of_the_kept_snapshots():
    """store-3 keeps real-space dN_c/ds as moments: pooled over segments (each without its closing
    snapshot, the last with it) they give `curve_means` of the snapshots the join keeps, computed
    directly on those snapshots (a second method), to double rounding."""
    from forcespace.clusters.counts import curve_means
    from forcespace.clusters.dataset import mean_curve, moments, pooled

    rng = np.random.default_rng(7)
    # three segments of 5, 4 and 6 snapshots on a grid of 30, values of two signs and scales
    segments = [rng.normal(3.0, 2.0, (k, 30)) * np.linspace(0.1, 50, 30) for k in (5, 4, 6)]
    kept = [seg[:-1] for seg in segments[:-1]] + [segments[-1]]
    direct = curve_means(np.zeros((sum(map(len, kept)), 30)), np.concatenate(kept))
    parts = [moments(seg[:-1]) for seg in segments[:-1]]
    parts += [pooled([moments(segments[-1][:-1]), moments(segments[-1][-1:])])]
    got = mean_curve(*pooled(parts))
    for key in ("dn_ds", "dn_ds_err"):
        np.testing.assert_allclose(got[key], direct[key], rtol=1e-12, atol=0)
    # a planted difference in one snapshot moves the pooled mean by exactly its share
    shifted = [seg.copy() for seg in segments]
    shifted[0][0] += 14.0
    parts = [moments(seg[:-1]) for seg in shifted[:-1]] + [moments(shifted[-1])]
    moved = mean_curve(*pooled(parts))["dn_ds"] - got["dn_ds"]
    np.testing.assert_allclose(moved, 14.0 / sum(map(len, kept)), rtol=1e-10)
    # one snapshot: a mean and no error, as curve_means gives
    one = mean_curve(*moments(segments[0][:1]))
    assert np.array_equal(one["dn_ds"], segments[0][0]) and np.all(np.isnan(one["dn_ds_err"]))


def test_a_stored_segment_holds_no_real_space_dn_ds_per_snapshot_and_gives_its_mean_back(study):
    from forcespace.clusters.dataset import snapshot_grid_curves
    from forcespace.store.reductions import HEAD_MEAN, REAL_DERIVATIVE, with_mean_curves

    rel = f"clusters/seg0/{KEY}.nc"
    packing.unpack(study["store"] / layout.FILES / rel, study["base"] / "c0.nc")
    with xr.open_dataset(study["base"] / "c0.nc") as ds:
        stored = ds.load()
    assert REAL_DERIVATIVE not in stored and HEAD_MEAN in stored
    assert stored["dn_clusters_force_ds_snapshot"].sizes["snapshot"] == stored.sizes["snapshot"] >= 2
    original = values(study["once"] / "results" / rel)
    back = with_mean_curves(stored)
    for name in ("dn_clusters_real_ds", "dn_clusters_real_ds_err"):
        # as read raw (the import writes it back): _FillValue is an attribute, not an encoding
        assert {k: v for k, v in back[name].attrs.items() if k != "_FillValue"} == original[name].attrs
    # the mean: a convex combination of float32-rounded values of one sign (dN_c/ds <= 0)
    u, v = original["dn_clusters_real_ds"].values, back["dn_clusters_real_ds"].values
    assert np.all(u <= 0) and np.abs(u).max() > 1
    assert_float32(u, v, "dn_clusters_real_ds")
    # the standard error: m2 rounded, and the closing snapshot's deviation from the head's mean,
    # each of the two rounded to float32: |d(k (k - 1) err^2)| <= eps m2 + 2 |delta| eps (|h| + |c|)
    counts, deriv = snapshot_grid_curves(original, "real")
    k, h, c = len(deriv), deriv[:-1].mean(axis=0), deriv[-1]
    m2 = ((deriv - deriv.mean(axis=0)) ** 2).sum(axis=0)
    bound = FLOAT32 * m2 + 2 * np.abs(c - h) * FLOAT32 * (np.abs(h) + np.abs(c)) * 1.01 + TINY
    e_a, e_b = original["dn_clusters_real_ds_err"].values, back["dn_clusters_real_ds_err"].values
    assert np.all(np.abs(e_a**2 - e_b**2) * k * (k - 1) <= bound + 1e-12 * m2)
    assert np.nanmax(e_a) > 0


def test_store_size_checks_the_study_budget_and_says_so(study, tmp_path, capsys):
    from forcespace.store.cli import STUDY_BUDGET_BYTES, add_size_arguments, run_size

    parser = argparse.ArgumentParser()
    add_size_arguments(parser)
    store = tmp_path / "store"
    shutil.copytree(study["store"], store)
    index = json.loads((store / layout.INDEX).read_text())
    assert run_size(parser.parse_args(["--store", str(store)])) == 0
    capsys.readouterr()
    # planted: a study-level file that takes the store over 100 MB, every run within its own budget
    planted = {"kind": "whole", "order": 0, "bytes": STUDY_BUDGET_BYTES, "sha256": "0" * 64}
    index["files"]["rheology/planted.nc"] = planted
    layout.write_index(store, index)
    assert run_size(parser.parse_args(["--store", str(store)])) == 1
    out, err = capsys.readouterr()
    assert "over budget: the study" in err and f"(budget {STUDY_BUDGET_BYTES / 1e6:g} MB)" in out


def test_an_end_state_keeps_its_time_series_once_and_comes_back_whole(study):
    """store-3: a continuation's end state is stored without the time series its segment's file
    holds, and the import gives it back value for value, every variable (the continuation of
    `continued` starts from it and equals the run made at once: the potentials above)."""
    index = layout.read_index(study["store"])
    rel = index["runs"][KEY]["continues_from"]
    entry = index["files"][rel]
    k = int(rel.split("/")[1][3:])
    assert k > 0 and entry["kind"] == "end_state"
    assert entry["series_from"] == [f"sim/seg{j}/{KEY}.nc" for j in range(k + 1)]
    stored, _ = packing.unpacked(study["store"] / layout.FILES / rel)
    assert "shear_rate" not in stored and "ckpt_position" in stored
    a = packing.read_raw(study["once"] / "results" / rel)
    b = packing.read_raw(study["imported"] / "results" / rel)
    assert set(a.variables) == set(b.variables)
    for name in a.variables:
        assert a[name].dtype == b[name].dtype, name
        assert np.array_equal(a[name].values, b[name].values, equal_nan=a[name].dtype.kind == "f"), name


def test_a_figures_run_keeps_its_drawn_snapshot_through_stores_made_while_it_grows(study, tmp_path):
    """Figs. 4 and 8 draw a run's last snapshot, and the workflow lists their runs before any figure
    exists (results/figure_runs.json). A store made after segment 0 keeps that segment's last
    snapshot (tiling and coarse-grained points); continued on another machine by segment 1 and
    stored again, the store keeps segment 1's instead, and a third machine joins the run's tiling
    from it: its last snapshot is the one of the run made on one machine, value for value, and
    its coarse-grained points are found by the snapshot's strain."""
    from forcespace.io import ragged_block
    from forcespace.store.segments import matching_snapshot
    from forcespace.tiling.dataset import read_tiles

    figures = {
        "fig04_force_tiling": {"runs": [KEY], "snapshot": -1, "reads": ["sim", "tiles"]},
        "fig08_coarse_graining": {"runs": [KEY], "snapshot": -1, "reads": ["tiles", "coarse"]},
    }
    once = study["once"]
    tiles = [f"results/tiles/seg{k}/{KEY}.nc" for k in range(len(ENDS))]
    _run(once, ["join-tiles", *tiles, "--out", f"results/tiles/{KEY}.nc"])
    first, second, third = (tmp_path / name for name in ("first", "second", "third"))
    shutil.copytree(once / "results/sim/seg0", first / "results/sim/seg0")
    analyse_segment(first, 0)
    analyse_run(first, 0)
    for workdir, k_last in ((first, 0), (second, 1)):
        if workdir is second:  # the import of the first store, continued by segment 1
            import_study(tmp_path / "store0", second / "results", workdir=second, log=lambda m: None)
            shutil.copytree(once / "results/sim/seg1", second / "results/sim/seg1")
            analyse_segment(second, 1)
            analyse_run(second, 1)
        (workdir / "results/figure_runs.json").write_text(json.dumps(figures))
        index = export_study(
            workdir / "results", tmp_path / f"store{k_last}", workdir=workdir, log=lambda m: None
        )
        kinds = {rel: e["kind"] for rel, e in index["files"].items()}
        for k in range(k_last + 1):
            drawn = k == k_last  # the run's last snapshot is in its last segment
            assert kinds[f"tiles/seg{k}/{KEY}.nc"] == ("figure" if drawn else "dropped"), (k_last, k)
            assert kinds[f"coarse/seg{k}/{KEY}.nc"] == ("whole" if drawn else "counts"), (k_last, k)
    assert kinds[f"sim/{KEY}.nc"] == "figure"  # Fig. 4 draws the joined run's last snapshot
    # a figure's snapshot (segment 1's tiling and coarse points, the run's sim.nc) is counted
    # apart from its run's budget (a few runs of a study keep one)
    size, drawn = (
        layout.store_size(tmp_path / "store1"),
        [e for e in index["files"].values() if e.get("drawn")],
    )
    assert len(drawn) == 3 and size["figures"] == sum(e["bytes"] for e in drawn) > 0
    import_study(tmp_path / "store1", third / "results", workdir=third, log=lambda m: None)
    _run(third, ["join-tiles", *tiles, "--out", "tiles.nc"])
    got, made = read_tiles(third / "tiles.nc"), read_tiles(once / f"results/tiles/{KEY}.nc")
    assert got.sizes["snapshot"] == 1 < made.sizes["snapshot"]
    last = made.sizes["snapshot"] - 1
    assert got["snapshot_strain"].values[0] == made["snapshot_strain"].values[last]
    np.testing.assert_array_equal(got["lattice"].values[0], made["lattice"].values[last])
    np.testing.assert_array_equal(
        ragged_block(got, "vertex_count", 0, ["height"])["height"],
        ragged_block(made, "vertex_count", last, ["height"])["height"],
    )
    coarse, whole = values(third / f"results/coarse/{KEY}.nc"), values(once / f"results/coarse/{KEY}.nc")
    j = matching_snapshot(got, -1, coarse, "coarse.nc")
    assert matching_snapshot(got, -1, whole, "coarse.nc") == whole.sizes["snapshot"] - 1
    np.testing.assert_array_equal(
        ragged_block(coarse, "point_count", j, ["height"])["height"],
        ragged_block(whole, "point_count", whole.sizes["snapshot"] - 1, ["height"])["height"],
    )
