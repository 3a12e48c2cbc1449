"""The study store (docs/design.md "The study store"): a study made as 2 + 2 strain across two
fresh clones through the store equals the study made to 4 at once in what the claims read from the
simulation (the time series, hence the rheology; the end state; the segment made after the import),
a fresh clone with an imported store schedules nothing the store holds, and a store whose runs this
simulator would not reproduce is refused by name. Small: N = 64, strain 0.2 + 0.2."""

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr
from matplotlib.image import imread

from forcespace.errors import UserError
from forcespace.simulate.params import RunParameters
from forcespace.store import fingerprint, layout, packing, records
from forcespace.store.export import continuation_start, export_study
from forcespace.store.importing import date_directories, import_study
from tests.support.scripts import load_script
from tests.support.workflow import checkpoint_strain, copy_workflow, resumed_strain, snakemake

KEY = "phi0.78_sigma2"
#: the claims' inputs of one run that the store carries: the run, its rheology, its reductions
TARGETS = [
    f"results/sim/{KEY}.nc",
    f"results/clusters/{KEY}.nc",
    f"results/coarse/{KEY}.nc",
    f"results/potential/{KEY}.nc",
    "results/rheology/flowcurve.nc",
    "results/rheology/shear_rate_pdf.nc",
]
#: N = 64 at phi 0.78, sigma 2 flows; a segment of 0.2 strain, snapshots every 0.05 after 0.1
CONFIG = """simulate:
  phi: [0.78]
  sigma: [2]
  n_particles: 64
  strain: {strain}
  segment_strain: 0.2
  transient_strain: 0.1
  sample_interval: 0.01
  snapshot_interval: 0.05
rheology:
  transient_strain: 0.1
  pdf_phi: [0.78]
  pdf_min_samples: 5
md:
  potentials: [{{phi: 0.78, sigma: 2}}]
coarse:
  l_bin: [1.1]
"""


def clone(path, strain):
    path.mkdir()
    wd = copy_workflow(path)
    (wd / "study.yaml").write_text(CONFIG.format(strain=strain))
    return wd


def run(wd, *args):
    result = snakemake(wd, *TARGETS, "--cores", "1", *args, "--configfile", "study.yaml", timeout=900)
    assert result.returncode == 0, result.stderr[-3000:]
    return result


def scheduled(wd, *args) -> dict:
    """{rule: jobs} of a dry run of the targets."""
    out = run(wd, "-n", "--quiet", "rules", *args).stdout
    return {
        m.group(1): int(m.group(2))
        for m in re.finditer(r"^(\w+)\s+(\d+)$", out, re.M)
        if m.group(1) != "total"
    }


def assert_same(a, b, names=None):
    with xr.open_dataset(a) as x, xr.open_dataset(b) as y:
        for name in names or x.data_vars:
            u, v = x[name].values, y[name].values
            assert u.shape == v.shape, name
            assert np.array_equal(u, v, equal_nan=u.dtype.kind == "f"), f"{a}: {name} differs"


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """The study made to 4 x 0.1 at once, and made as 2 + 2 through the store in two fresh clones."""
    base = tmp_path_factory.mktemp("store")
    at_once = clone(base / "at_once", 0.4)
    run(at_once)
    first = clone(base / "first", 0.2)
    run(first)
    export_study(first / "results", base / "store", log=lambda m: None)
    second = clone(base / "second", 0.2)
    import_study(base / "store", second / "results", log=lambda m: None)
    after_import = scheduled(second)
    (second / "study.yaml").write_text(CONFIG.format(strain=0.4))  # continuing: raise the strain
    continued = scheduled(second)
    run(second)
    export_study(second / "results", base / "store2", log=lambda m: None)
    third = clone(base / "third", 0.4)
    import_study(base / "store2", third / "results", log=lambda m: None)
    return dict(
        at_once=at_once, first=first, second=second, third=third, store=base / "store",
        store2=base / "store2",
        after_import=after_import, continued=continued, after_second_import=scheduled(third),
    )  # fmt: skip


def test_an_imported_store_schedules_nothing_it_holds(study):
    assert study["after_import"] == {}
    assert study["after_second_import"] == {}


def test_a_raised_strain_schedules_the_new_segment_and_what_depends_on_it(study):
    continued = study["continued"]
    assert continued.get("simulate") == 1  # segment 1 only: segment 0 is the store's
    assert continued.get("join_segments") == 1 and continued.get("flowcurve") == 1
    # the new segment's snapshots only are analysed; the run's files are joined from the segments'
    for rule in ("tile", "clusters_segment", "coarse_grain", "clusters", "potential"):
        assert continued.get(rule) == 1, (rule, continued)


def test_the_study_profile_reruns_no_segment_for_a_changed_script(study):
    """An edited simulate script (a merge, a comment) reruns every segment under Snakemake's default
    triggers ("Code has changed"); with profiles/study it reruns nothing: the numerics are the
    store's fingerprint's to guard."""
    script = study["third"] / "workflow/scripts/simulate.py"
    script.write_text(script.read_text() + "# a comment\n")
    assert scheduled(study["third"], "--profile", "profiles/study") == {}
    assert scheduled(study["third"]).get("simulate") == 2


def test_a_strain_below_the_stored_one_is_refused_and_the_store_kept(study, tmp_path):
    """0.3 would rerun segment 1 (stored to 0.4) from segment 0's end state, which the store keeps
    only as far as a step-up start reads it: refused by name before any job, nothing deleted."""
    third = study["third"]
    cut = tmp_path / "cut.yaml"
    cut.write_text(CONFIG.format(strain=0.3))
    before = sorted(p.relative_to(third) for p in (third / "results").rglob("*") if p.is_file())
    result = snakemake(third, *TARGETS, "--cores", "1", "--configfile", str(cut))
    assert result.returncode != 0
    assert "simulate.strain = 0.3" in result.stderr
    assert f"run {KEY}: segment 1 (stored to strain 0.4) would rerun to 0.3" in result.stderr
    assert sorted(p.relative_to(third) for p in (third / "results").rglob("*") if p.is_file()) == before


def test_two_plus_two_through_the_store_equals_four_at_once(study):
    once, second, third = (study[k] / "results" for k in ("at_once", "second", "third"))
    # the segment made after the import and its end state: the run at once's, value for value
    assert_same(once / f"sim/seg1/{KEY}.nc", second / f"sim/seg1/{KEY}.nc")
    assert_same(once / f"sim/seg1/{KEY}.end.nc", second / f"sim/seg1/{KEY}.end.nc")
    # the time series the rheology reads, through two stores, and the rheology itself
    with xr.open_dataset(once / f"sim/{KEY}.nc") as a:
        series = [name for name in a.data_vars if a[name].dims == ("sample",)]
        n_snapshots = a.sizes["snapshot"]
    assert len(series) > 10
    for results in (second, third):
        assert_same(once / f"sim/{KEY}.nc", results / f"sim/{KEY}.nc", series)
        assert_same(once / "rheology/flowcurve.nc", results / "rheology/flowcurve.nc")
        assert_same(once / "rheology/shear_rate_pdf.nc", results / "rheology/shear_rate_pdf.nc")
    # the claims' snapshot inputs, from the store's per-segment reductions and the new segment's:
    # g*, V* and the fit value for value, N_c(s) too, dN_c/ds within float32 rounding (store-2
    # keeps it so, tests/test_store_reductions.py); the run's coarse.nc has the snapshots whose
    # points are not the store's (it keeps their counts)
    for results in (second, third):
        assert_same(once / f"potential/{KEY}.nc", results / f"potential/{KEY}.nc")
        with (
            xr.open_dataset(once / f"clusters/{KEY}.nc") as a,
            xr.open_dataset(results / f"clusters/{KEY}.nc") as b,
        ):
            for name in (
                "n_clusters_real",
                "n_clusters_force",
                "n_clusters_real_err",
                "n_clusters_force_err",
            ):
                np.testing.assert_array_equal(a[name].values, b[name].values)
            for name in ("dn_clusters_real_ds", "dn_clusters_force_ds"):
                u, v = a[name].values, b[name].values
                assert np.all(np.abs(u - v) <= 2.0**-24 * np.abs(u) + 2.0**-149), name
        with (
            xr.open_dataset(once / f"coarse/{KEY}.nc") as a,
            xr.open_dataset(results / f"coarse/{KEY}.nc") as b,
        ):
            held = int(b.attrs["store_held_snapshots"])
            assert held + b.sizes["snapshot"] == a.sizes["snapshot"]
            np.testing.assert_array_equal(a["snapshot_strain"].values[held:], b["snapshot_strain"].values)
    with xr.open_dataset(second / f"potential/{KEY}.nc") as ds:
        assert ds.attrs["n_snapshots"] == n_snapshots >= 4  # both segments' snapshots
    # the joined run counts the snapshots the store holds as reductions, and has the rest
    with xr.open_dataset(second / f"sim/{KEY}.nc") as b:
        held = int(b.attrs["store_held_snapshots"])
        assert held > 0 and held + b.sizes["snapshot"] == n_snapshots
        with xr.open_dataset(once / f"sim/{KEY}.nc") as a:
            np.testing.assert_array_equal(a["snapshot_strain"].values[held:], b["snapshot_strain"].values)


def test_the_store_is_small_relative_and_indexed(study, tmp_path):
    store = study["store"]
    index = layout.read_index(store)
    assert index["format"] == "store-3"
    kinds = {rel: e["kind"] for rel, e in index["files"].items()}
    assert kinds[f"sim/seg0/{KEY}.nc"] == "segment" and kinds[f"sim/{KEY}.nc"] == "rebuilt"
    assert kinds[f"sim/seg0/{KEY}.end.nc"] == "end_state" and kinds[f"tiles/seg0/{KEY}.nc"] == "dropped"
    # the per-segment reductions are kept as the claims read them: a continuation joins them with
    # its new segment's; the run's potential-run outputs are made again on import
    assert kinds[f"clusters/seg0/{KEY}.nc"] == "curves" and kinds[f"coarse/seg0/{KEY}.nc"] == "counts"
    assert kinds[f"potential/{KEY}.nc"] == kinds[f"coarse/{KEY}.nc"] == "rebuilt"
    # every file Snakemake made came with its record (the record's path is Snakemake's layout)
    made = [rel for rel in index["files"] if not rel.startswith(("benchmarks/", "logs/"))]
    assert all(index["files"][rel].get("record") for rel in made), made
    run = index["runs"][KEY]
    assert run["fingerprint"] == fingerprint.simulator_fingerprint(run["parameters"])
    assert run["commit"] and run["continues_from"] == f"sim/seg0/{KEY}.end.nc"
    text = (store / layout.INDEX).read_text()
    assert str(study["first"]) not in text  # no absolute paths
    for path in (store / layout.FILES).rglob("*"):
        assert path.is_dir() or path.stat().st_size < 1_000_000
    # the stored run keeps its time series, its snapshots counted, not kept: the import joins its
    # segments' again
    assert index["commands"][index["files"][f"sim/{KEY}.nc"]["command"]][0] == "join-segments"
    import_study(store, tmp_path / "results", workdir=tmp_path, log=lambda m: None)
    with xr.open_dataset(tmp_path / TARGETS[0]) as ds, xr.open_dataset(study["first"] / TARGETS[0]) as sim:
        assert ds.sizes["snapshot"] == 0 and ds.attrs["store_held_snapshots"] == sim.sizes["snapshot"] > 0
        assert ds.sizes["sample"] == sim.sizes["sample"]


def test_a_finished_run_imported_and_exported_again_keeps_its_record(study, tmp_path):
    """A run whose last segment is short (0.2 + 0.2 + 0.1) has finished: a continuation would
    rerun that segment from the one before, so the store drops the last end state and the import
    makes it a placeholder. Exported again from the clone it was imported into, the run keeps its
    record (final strain, stop reason), read from the last segment's own file."""
    grown = clone(tmp_path / "grown", 0.5)
    import_study(study["store2"], grown / "results", log=lambda m: None)
    run(grown)
    first = export_study(grown / "results", tmp_path / "store3", log=lambda m: None)
    assert first["files"][f"sim/seg2/{KEY}.end.nc"]["kind"] == "dropped"
    moved = clone(tmp_path / "moved", 0.5)
    import_study(tmp_path / "store3", moved / "results", log=lambda m: None)
    assert scheduled(moved) == {}
    again = export_study(moved / "results", tmp_path / "store4", log=lambda m: None)
    recorded = ("final_strain", "stop_reason", "jammed", "truncated", "segment_ends", "continues_from")
    assert {k: again["runs"][KEY][k] for k in recorded} == {k: first["runs"][KEY][k] for k in recorded}
    assert abs(again["runs"][KEY]["final_strain"] - 0.5) < 0.01


def test_a_segment_stopped_midway_resumes_from_its_stored_checkpoint(study, tmp_path):
    """The machine goes away while a segment runs: its checkpoint (the run's whole dynamic state,
    written at the SIGTERM) goes into the store with the finished segments, and in a fresh clone
    the segment resumes from it and ends equal, value for value, to the segment made without a
    stop. A finished segment removes its checkpoint, so the fixture's stores hold none."""
    assert not any(e["kind"] == "checkpoint" for e in layout.read_index(study["store"])["files"].values())
    paused = clone(tmp_path / "paused", 0.4)
    import_study(study["store"], paused / "results", log=lambda m: None)
    # segment 1 as the workflow ran it (the command its file records), checkpointing every step
    with xr.open_dataset(study["second"] / f"results/sim/seg1/{KEY}.nc") as ds:
        argv = json.loads(ds.attrs["command"])
    checkpoint = paused / f"results/checkpoints/{KEY}.ckpt.nc"
    proc = subprocess.Popen(
        [sys.executable, *argv[1:], "--checkpoint-minutes", "1e-9"], cwd=paused,
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )  # fmt: skip
    try:
        t0 = time.time()
        while proc.poll() is None and checkpoint_strain(checkpoint) <= 0.2 and time.time() - t0 < 600:
            time.sleep(0.02)
        if proc.poll() is not None:
            pytest.fail(f"segment 1 ended (code {proc.returncode}) before its first checkpoint")
        proc.send_signal(signal.SIGTERM)  # what a slot's end sends: checkpoint at the next step, stop
        output = proc.communicate(timeout=120)[0]
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 128 + signal.SIGTERM and "checkpoint" in output, output[-2000:]
    assert not (paused / f"results/sim/seg1/{KEY}.nc").exists()
    stopped_at = checkpoint_strain(checkpoint)
    assert 0.2 < stopped_at < 0.4
    logs = []
    index = export_study(paused / "results", tmp_path / "paused_store", log=logs.append)
    assert index["files"][f"checkpoints/{KEY}.ckpt.nc"]["kind"] == "checkpoint"
    assert f"{KEY} at strain {stopped_at:.4f}" in " ".join(logs)
    moved = clone(tmp_path / "moved", 0.4)
    import_study(tmp_path / "paused_store", moved / "results", log=lambda m: None)
    run(moved)
    log = (moved / f"results/logs/simulate/seg1/{KEY}.log").read_text()
    assert resumed_strain(log) == pytest.approx(stopped_at, abs=1e-4)  # printed to 4 decimals
    once = study["at_once"] / "results"
    assert_same(once / f"sim/seg1/{KEY}.nc", moved / f"results/sim/seg1/{KEY}.nc")
    assert_same(once / f"sim/seg1/{KEY}.end.nc", moved / f"results/sim/seg1/{KEY}.end.nc")
    assert not (moved / f"results/checkpoints/{KEY}.ckpt.nc").exists()


def test_a_store_this_simulator_would_not_reproduce_is_refused_by_name(study, tmp_path):
    store = tmp_path / "store"
    shutil.copytree(study["store"], store)
    index = json.loads((store / layout.INDEX).read_text())
    stored = index["runs"][KEY]["fingerprint"]
    index["runs"][KEY]["fingerprint"] = "traj1:0000"
    layout.write_index(store, index)
    with pytest.raises(
        UserError, match=rf"run {KEY} \(stored traj1:0000.*this simulator {re.escape(stored)}"
    ):
        import_study(store, tmp_path / "results")
    assert not (tmp_path / "results" / "sim").exists()  # refused before a file is written


def test_an_export_that_loses_a_run_never_replaces_the_store(study, tmp_path):
    """losses: the store at 0.4 keeps all of the one at 0.2, not the other way round. The paper
    study's export (paper_study.py --export) replaces a store by a grown one, and refuses, keeping
    the old, one that would lose strain."""
    short, grown = layout.read_index(study["store"]), layout.read_index(study["store2"])
    assert layout.losses(short, grown) == []
    lost = layout.losses(grown, short)
    assert lost and all("final strain" in line or "missing" in line for line in lost)
    assert any(line.startswith("run phi0.78_sigma2: final strain 0.2") for line in lost)
    export_trees = load_script("sweeps/paper_study.py").export_trees
    stores = tmp_path / "stores"
    shutil.copytree(study["store2"], stores / "first")  # "first" made 0.2: an export would lose 0.2
    with pytest.raises(SystemExit, match="final strain 0.2.*below 0.4"):
        export_trees([study["first"]], stores, log=lambda m: None)
    assert layout.read_index(stores / "first") == grown and (stores / "first.new" / "store.json").exists()
    shutil.copytree(study["store"], stores / "second")  # "second" grew 0.2 to 0.4: replaced
    said = []
    export_trees([study["second"]], stores, log=said.append)
    runs = layout.read_index(stores / "second")["runs"]
    assert runs == layout.read_index(study["store2"])["runs"] and not (stores / "second.new").exists()
    strain = [sum(r["final_strain"] for r in i["runs"].values()) for i in (short, grown)]
    assert f"{strain[1]:.1f} strain (was {strain[0]:.1f})" in said[0]


def test_an_import_over_existing_results_is_refused(study):
    with pytest.raises(UserError, match="already holds"):
        import_study(study["store"], study["second"] / "results")


def test_the_fingerprint_follows_the_numerics_not_the_bookkeeping(monkeypatch):
    params = RunParameters().to_dict()
    base = fingerprint.simulator_fingerprint(params)
    assert fingerprint.simulator_fingerprint(json.loads(json.dumps(params))) == base
    # budgets and the state point are no numerics
    assert fingerprint.simulator_fingerprint({**params, "phi": 0.8, "max_wall_minutes": 1.0}) == base
    # a numerics parameter moves the trajectory
    other = json.loads(json.dumps(params))
    other["integrator"]["disp_max"] = params["integrator"]["disp_max"] / 2
    assert fingerprint.simulator_fingerprint(other) != base
    # so does a change of the simulator's code (planted: a repulsion 1 % stronger)
    from forcespace.simulate import checkpoint, run

    original = run.kn_of
    for module in (run, checkpoint):  # the contact stiffness 1 % stiffer, as a code change would make it
        monkeypatch.setattr(module, "kn_of", lambda *a, **k: 1.01 * original(*a, **k))
    fingerprint._fingerprint.cache_clear()
    try:
        assert fingerprint.simulator_fingerprint(params) != base
    finally:
        fingerprint._fingerprint.cache_clear()


def test_a_continuation_starts_from_the_last_full_segment():
    assert continuation_start([2.0]) == 0
    assert continuation_start([2.0, 4.0]) == 1
    assert continuation_start([2.0, 2.5]) == 0  # a raised strain reruns the short last segment
    assert continuation_start([0.2, 0.4, 0.6000000000000001]) == 2


def test_kinds_and_record_paths():
    assert layout.kind_of(f"sim/seg3/{KEY}.end.nc") == "end_state"
    assert layout.kind_of(f"sim/seg3/{KEY}.nc") == "segment"
    assert layout.kind_of(f"sim/{KEY}.nc") == "series"
    assert layout.kind_of(f"tiles/{KEY}.nc") == "dropped"
    assert layout.kind_of("logs/simulate/x.log") == "skipped"
    assert layout.kind_of(f"clusters/{KEY}.nc") == layout.kind_of("claims.nc") == "whole"
    long = "results/" + "x" * 400
    parts = records.record_path(".", long).relative_to(records.METADATA).parts
    assert len(parts) == 3 and all(len(p) <= 254 for p in parts)


def test_a_packed_netcdf_file_reads_back_identical(tmp_path):
    ds = xr.Dataset(
        {
            "value": (
                "h",
                np.array([0.5, np.nan, 1e-300]),
                {"units": "1", "flag_values": np.array([0, 1, 2])},
            ),
            "count": ("h", np.array([1, 2, 3], dtype=np.int32), {"units": "1"}),
            "label": ("row", np.array(["reproduced", "not resolved"], dtype=object), {"units": "1"}),
            "empty": (("snapshot", "xy"), np.zeros((0, 2)), {"units": "a"}),
        },
        coords={"h": ("h", [0.1, 0.2, 0.3], {"units": "a"})},
        attrs={"N": np.int64(64), "phi": 0.78, "parameters": '{"a": 1}', "slope": np.array([1.0, 2.0])},
    )
    ds.to_netcdf(tmp_path / "a.nc", encoding={"value": {"zlib": True, "complevel": 1}})
    packing.pack(packing.read_raw(tmp_path / "a.nc"), tmp_path / "store" / "a.nc")
    packing.unpack(tmp_path / "store" / "a.nc", tmp_path / "b.nc")
    with xr.open_dataset(tmp_path / "a.nc") as a, xr.open_dataset(tmp_path / "b.nc") as b:
        assert a.identical(b)
        assert b["count"].dtype == np.int32 and b["value"].encoding.get("zlib")


@pytest.mark.slow
@pytest.mark.timeout(3600)
def test_a_complete_study_through_the_store_schedules_nothing_and_rebuilds_its_claims(tmp_path):
    """The smoke sweep (every rule: MD, claims, figures) made in one clone, imported into another:
    the dry run schedules nothing, and the claims and figures rebuilt there from the store alone
    (Figs. 4 and 8 from the tiling the store keeps) equal the study's (the claims within the float32
    rounding of dN_c/ds, below)."""
    (tmp_path / "a").mkdir(), (tmp_path / "b").mkdir()
    made, fresh = copy_workflow(tmp_path / "a"), copy_workflow(tmp_path / "b")
    smoke = ("--configfile", "sweeps/smoke.yaml")
    assert snakemake(made, "--cores", "2", *smoke, timeout=3600).returncode == 0
    index = export_study(made / "results", tmp_path / "store", log=lambda m: None)
    # of the MD, the store keeps what the claims and Fig. 10 read (state.nc, its snapshots' runs)
    # and what the MD's analysis is made from (the LAMMPS inputs); the other runs are placeholders
    md = {rel: e["kind"] for rel, e in index["files"].items() if rel.startswith("md/")}
    assert all(md[rel] == "whole" for rel in md if rel.endswith(("state.nc", "in.lmp", "pair.table")))
    assert "dropped" in md.values() and not any(rel.endswith(".log") for rel in md)
    import_study(tmp_path / "store", fresh / "results", log=lambda m: None)
    dry = snakemake(fresh, "-n", *smoke)
    assert dry.returncode == 0 and "Nothing to be done" in dry.stdout + dry.stderr, dry.stdout[-2000:]
    # 4, 8 draw a tiling, 10 the MD's state diagrams and snapshots
    figures = ("fig01_flow_curve", "fig04_force_tiling", "fig08_coarse_graining", "fig10_md_state")
    before = {name: imread(fresh / f"results/figures/{name}.png") for name in figures}
    rules = (
        "claims",
        "figure_flow_curve",
        "figure_force_tiling",
        "figure_coarse_graining",
        "figure_md_state",
    )
    rebuilt = snakemake(fresh, "--cores", "2", *smoke, "--forcerun", *rules)
    assert rebuilt.returncode == 0, rebuilt.stderr[-3000:]
    # claims.nc: every verdict, label and count the study's; the values too, but that those from
    # dN_c/ds* (the hump of (d), the plateau of the l_bin rule) move with its float32 rounding in
    # the store (6e-8 of each value), through the relative depth of a valley, 1 - r_dip/r_peak,
    # by at most that over the depth: 1e-5 for depths down to 0.01
    with xr.open_dataset(made / "results/claims.nc") as a, xr.open_dataset(fresh / "results/claims.nc") as b:
        assert set(a.data_vars) == set(b.data_vars)
        for name in a.data_vars:
            u, v = a[name].values, b[name].values
            if u.dtype.kind == "f":
                np.testing.assert_allclose(v, u, rtol=1e-5, atol=0, equal_nan=True, err_msg=name)
            else:
                np.testing.assert_array_equal(u, v, err_msg=name)
    for name in figures:  # drawn anew from the store's files: the study's, pixel for pixel
        np.testing.assert_array_equal(before[name], imread(fresh / f"results/figures/{name}.png"))


def test_a_figure_run_keeps_its_first_and_last_snapshot_whole(tmp_path):
    import io

    from forcespace.simulate.dataset import read_sim, snapshot
    from forcespace.simulate.run import simulate
    from forcespace.store.segments import keep_snapshots

    settings = dict(n=32, phi=0.78, sigma=2.0, transient_strain=0.02, sample_interval=0.01)
    sim = simulate(RunParameters(strain=0.08, snapshot_interval=0.02, **settings), progress=io.StringIO())
    n = sim.sizes["snapshot"]
    assert n >= 3 and len(set(sim["interaction_count"].values)) > 1  # ragged blocks of unequal size
    kept = keep_snapshots(sim, [0, -1])
    kept.to_netcdf(tmp_path / "kept.nc")
    back = read_sim(tmp_path / "kept.nc")  # the contract's ragged checks pass
    assert back.sizes["snapshot"] == 2 and list(back.attrs["store_kept_snapshots"]) == [0, n - 1]
    for k, original in ((0, 0), (1, n - 1)):
        a, b = snapshot(sim, original), snapshot(back, k)
        np.testing.assert_array_equal(a.position, b.position)
        np.testing.assert_array_equal(a.pair_i, b.pair_i)
        np.testing.assert_array_equal(a.force_contact, b.force_contact)
    np.testing.assert_array_equal(sim["stress_xy"].values, back["stress_xy"].values)


def test_every_first_segment_end_is_kept_for_the_step_up_runs_that_read_it(tmp_path):
    """A step-up run starts from the lower stress's segment-0 end state and a continuation reads it
    again; a run still pending at the export (here phi 0.78, sigma 5, after sigma 2) reads the lower
    stresses' segment-0 end states when it starts. The export keeps them all whole (start_state),
    the end state of a later segment that no run starts from is dropped."""
    from forcespace.store.export import step_up_starts

    results = tmp_path / "results"
    for k, key in ((0, "phi0.78_sigma1"), (0, "phi0.78_sigma2"), (1, "phi0.78_sigma2")):
        folder = results / "sim" / f"seg{k}"
        folder.mkdir(parents=True, exist_ok=True)
        xr.Dataset().to_netcdf(folder / f"{key}.end.nc")
    # an imported study's placeholder of a dropped end state: nothing to keep
    xr.Dataset(attrs={"store_placeholder": "dropped"}).to_netcdf(
        results / "sim" / "seg0" / "phi0.8_sigma1.end.nc"
    )
    assert step_up_starts(results) == {"sim/seg0/phi0.78_sigma1.end.nc", "sim/seg0/phi0.78_sigma2.end.nc"}


def test_an_imported_directory_is_as_new_as_its_newest_file(tmp_path):
    """A directory output (md_bisect's rho directory) comes back as new as its newest file, so it is
    not older than an input imported after the directory was made (Snakemake compares the
    directory's own modification time)."""
    results = tmp_path / "results"
    out = results / "md" / "p" / "seed1" / "rho0.4"
    out.mkdir(parents=True)
    (out / "boundary.nc").write_text("b")
    table = results / "md" / "p" / "pair.table"
    table.write_text("t")
    for k, path in enumerate([table, out / "boundary.nc"]):  # the stored order: input, then output
        os.utime(path, ns=(10**18 + k * 10**6,) * 2)
    os.utime(out, ns=(10**17,) * 2)  # made before the input's time was set, as during an import
    date_directories(results, [table, out / "boundary.nc"])
    assert out.stat().st_mtime_ns == (out / "boundary.nc").stat().st_mtime_ns > table.stat().st_mtime_ns
    assert (results / "md").stat().st_mtime_ns == out.stat().st_mtime_ns
    assert results.stat().st_mtime_ns != out.stat().st_mtime_ns  # results itself is left alone


def test_a_replicas_md_runs_are_stored_only_with_its_state(tmp_path):
    """A replica's state.nc is made from its runs' frames, which the store drops: exported before
    the state exists, a bisection would come back as a boundary no state.nc can be made from. So
    the store keeps a replica's runs only once its state.nc is made, and leaves the rest out
    (an import then runs them again); the potential's LAMMPS inputs are kept either way."""
    results = tmp_path / "results"
    nc = xr.Dataset({"x": ("t", np.arange(3.0))}, attrs={"title": "t"})
    potential = results / "md" / "phi0.8_sigma2"
    potential.mkdir(parents=True)
    (potential / "in.lmp").write_text("units lj\n")
    for seed in (1, 2):
        run = potential / f"seed{seed}" / "rho0.4"
        run.mkdir(parents=True)
        for name in ("boundary.nc", "T0.2.nc"):
            nc.to_netcdf(run / name)
        nc.to_netcdf(potential / f"seed{seed}" / "rho0.4_T0.5.nc")
    nc.to_netcdf(potential / "seed1" / "state.nc")
    (potential / "seed1" / "rho0.4" / ".snakemake_timestamp").write_text("")  # skipped, not left out
    logs = []
    index = export_study(results, tmp_path / "store", workdir=tmp_path, log=logs.append)
    kinds = {rel: e["kind"] for rel, e in index["files"].items()}
    seed1 = "md/phi0.8_sigma2/seed1"
    assert kinds == {
        "md/phi0.8_sigma2/in.lmp": "whole",
        f"{seed1}/state.nc": "whole",
        f"{seed1}/rho0.4/boundary.nc": "whole",
        f"{seed1}/rho0.4/T0.2.nc": "dropped",
        f"{seed1}/rho0.4_T0.5.nc": "dropped",
    }
    assert "left out the MD runs of the seed replicas" in logs[-1]
    assert logs[-1].endswith("md/phi0.8_sigma2/seed2")


def test_a_placeholder_read_as_its_file_says_it_is_one(tmp_path):
    """A store from before the replica rule, or a run file read after an import, is a placeholder:
    a reader that needs its data says so and what to do, not only that a variable is missing."""
    from forcespace.errors import ContractError
    from forcespace.io import open_dataset
    from forcespace.md.dataset import read_run
    from forcespace.store.importing import placeholder

    path = tmp_path / "T0.2.nc"
    placeholder(path, "md/phi0.8_sigma2/seed1/rho0.4/T0.2.nc", tmp_path / "store")
    with pytest.raises(
        ContractError,
        match=r"T0\.2\.nc: variable 'position': is missing: the file is a placeholder .*rerun its rule",
    ):
        read_run(path)
    nc = tmp_path / "plain.nc"
    xr.Dataset().to_netcdf(nc)
    with pytest.raises(ContractError, match=r"variable 'x': is missing$"):
        open_dataset(nc, required={"x": ("t",)})


def test_the_store_keeps_fig8s_snapshots_only_of_the_stresses_it_may_still_draw():
    """Fig. 8 draws the highest stress at which both packing fractions flow. A stress where one run
    jammed is never drawn, nor one below the highest where both have flowed their whole strain; a
    stress whose runs are still growing (or not started) may be. A figure of fixed runs keeps all."""
    from forcespace.store.export import drawable

    keys = [f"phi{p}_sigma{s}" for p in ("0.76", "0.8") for s in ("0.5", "2", "5", "10")]
    fig8 = {"runs": keys, "pick": True}
    flowed = {k: "flowed" for k in keys}
    at = lambda *sigmas: sorted(k for k in keys if k.split("_sigma")[1] in sigmas)  # noqa: E731
    seed = flowed | {"phi0.8_sigma5": "growing", "phi0.8_sigma10": "jammed"}
    assert sorted(drawable(fig8, seed)) == at("2", "5")
    assert sorted(drawable(fig8, seed | {"phi0.8_sigma5": "flowed"})) == at("5")
    assert sorted(drawable(fig8, seed | {"phi0.8_sigma5": "jammed"})) == at("2")
    assert sorted(drawable(fig8, {})) == sorted(keys)  # nothing run yet: any stress may be drawn
    assert sorted(drawable(fig8, {k: "jammed" for k in keys})) == []
    assert drawable({"runs": keys[:1]}, {keys[0]: "jammed"}) == keys[:1]  # Fig. 4: its run, whatever
