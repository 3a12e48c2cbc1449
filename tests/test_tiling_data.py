"""Tiling and cluster counts on real data: the imported LF_DEM sample and the simulator's output.

The importer sets body forces from force balance, and the simulator balances to its solver
tolerance; the tiling balances the forces it tiles exactly (its split absorbs any input residual
in the gradient part), so closure is at round-off in both cases: 1e-11 relative to the mean force,
a bound a wrong edge, sign or image exceeds by orders of magnitude. Lattice vectors against the
balanced virial stress times the box edges: 1e-10 relative (the bound asked of the tiling).
"""

import numpy as np
import pytest

from forcespace.cli import main
from forcespace.clusters.counts import cluster_counts
from forcespace.clusters.mst import mst_lengths
from forcespace.delaunay import lees_edwards_cell, periodic_distance
from forcespace.simulate.dataset import n_snapshots, read_sim, snapshot
from forcespace.tiling.dataset import read_tiles, tile_block


def dbscan_counts(points, cell, s_values):
    cluster = pytest.importorskip("sklearn.cluster", reason="scikit-learn is a test dependency")
    d = periodic_distance(points[:, None, :], points[None, :, :], cell)
    model = cluster.DBSCAN(min_samples=1, metric="precomputed")
    return np.array([model.set_params(eps=float(s)).fit(d).labels_.max() + 1 for s in s_values])


@pytest.fixture(scope="module")
def lfdem_run(lfdem_sim, lfdem_tiles, tmp_path_factory):
    clusters = tmp_path_factory.mktemp("lfdem_clusters") / "clusters.nc"
    assert main(["clusters", str(lfdem_sim), str(lfdem_tiles), "--out", str(clusters)]) == 0
    return lfdem_sim, lfdem_tiles, clusters


def _check_tiles(sim_path, tiles_path):
    sim, tiles = read_sim(sim_path), read_tiles(tiles_path)
    assert tiles.sizes["snapshot"] == n_snapshots(sim)
    assert tiles["closure_residual"].values.max() < 1e-11
    assert tiles["balance_residual"].values.max() < 1e-11
    assert tiles["lattice_residual"].values.max() < 1e-10
    # independently: the virial of the balanced forces, recomputed here from the stored tile edges
    for k in range(n_snapshots(sim)):
        snap = snapshot(sim, k)
        lo, hi = np.cumsum(np.r_[0, tiles["edge_count"].values])[k : k + 2]
        pairs = tiles["edge_pair"].values[lo:hi]
        f_bal = tiles["edge_vector"].values[lo:hi] * tiles.attrs["height_scale"]
        virial = snap.separation[pairs].T @ f_bal
        cell = lees_edwards_cell(snap.box, snap.lees_edwards_shift)
        expected = np.column_stack([-cell[:, 1], cell[:, 0]]) @ virial / (snap.box[0] * snap.box[1])
        lattice = tiles["lattice_raw"].values[k]
        assert np.abs(lattice - expected).max() <= 1e-10 * np.abs(expected).max()
        # the balanced forces differ from the pair forces only by the body-force gradient part
        assert np.linalg.norm(f_bal - snap.pair_force[pairs]) < np.linalg.norm(snap.pair_force[pairs])
    return sim, tiles


def test_lfdem_tiling_closure_and_lattice(lfdem_run):
    sim, tiles = _check_tiles(*lfdem_run[:2])
    assert tiles["unplaced_force_fraction"].values.max() <= 0.05
    assert tiles["unrepresented_body_force_fraction"].values.max() < 0.05
    # docs/physics.md "Units": the cell side is about 7 h* for this sample (sigma_yy ~ 2.5 sigma_xy)
    sides = np.linalg.norm(tiles["lattice"].values[1:], axis=2)
    assert 3 < np.median(sides) < 15


def test_lfdem_cluster_counts_against_dbscan(lfdem_run):
    sim_path, tiles_path, clusters_path = lfdem_run
    sim, tiles = read_sim(sim_path), read_tiles(tiles_path)
    k = n_snapshots(sim) - 1
    snap = snapshot(sim, k)
    cell = lees_edwards_cell(snap.box, snap.lees_edwards_shift)
    lengths = mst_lengths(snap.position, cell)
    s = np.concatenate([np.linspace(1.9, 3.0, 44), lengths[[0, 100, 250, 400, 450, 498]]])
    np.testing.assert_array_equal(cluster_counts(lengths, 500, s), dbscan_counts(snap.position, cell, s))
    heights, lattice = tile_block(tiles, k)
    hl = mst_lengths(heights, lattice)
    s = np.concatenate(
        [np.linspace(1e-3, hl.max() * 1.1, 44), hl[np.linspace(0, len(hl) - 1, 6).astype(int)]]
    )
    np.testing.assert_array_equal(cluster_counts(hl, len(heights), s), dbscan_counts(heights, lattice, s))
    # the stage's mean curve equals the mean of the per-snapshot counts
    from forcespace.clusters.dataset import read_clusters

    ds = read_clusters(clusters_path)
    grid = ds["s_real"].values
    per = [
        cluster_counts(mst_lengths(sn.position, lees_edwards_cell(sn.box, sn.lees_edwards_shift)), 500, grid)
        for sn in (snapshot(sim, j) for j in range(n_snapshots(sim)))
    ]
    np.testing.assert_allclose(ds["n_clusters_real"].values, np.mean(per, axis=0), rtol=1e-14)
    # bidisperse contact distances 2, 2.4, 2.8: every particle is clustered by s = 3
    assert ds["n_clusters_real"].sel(s_real=1.9, method="nearest") == 500
    assert ds["n_clusters_real"].sel(s_real=3.2, method="nearest") == 1


def test_lfdem_figures(lfdem_run, tmp_path):
    from forcespace.clusters.dataset import read_clusters
    from forcespace.clusters.plot import figure_clusters_force, figure_clusters_real
    from forcespace.plotstyle import save
    from forcespace.tiling.plot import figure_force_tiling

    sim, tiles, clusters = lfdem_run
    out = [tmp_path / "fig04.png", tmp_path / "fig04.pdf"]
    fig = figure_force_tiling(read_sim(sim), read_tiles(tiles), snapshot=-1, requested=(0.78, 2))
    assert save(fig, out) == out and all(p.stat().st_size > 1000 for p in out)
    (fig6,) = save(figure_clusters_real([read_clusters(clusters)], [0.78]), [tmp_path / "fig06.png"])
    (fig7,) = save(figure_clusters_force([read_clusters(clusters)], [0.78, 0.8]), [tmp_path / "fig07.png"])
    assert fig6.stat().st_size > 1000 and fig7.stat().st_size > 1000


def test_fig4_panels_draw_into_the_axes_given_and_touch_no_file(lfdem_run, tmp_path, monkeypatch):
    """freud's habit: each panel draws its dataset into the Axes given and returns it: one line per
    interacting pair of the snapshot, nine copies of each tiling edge; no file is read or written."""
    import matplotlib.pyplot as plt

    from forcespace.tiling.plot import figure_force_tiling, plot_force_network, plot_force_tiling

    sim, tiles = read_sim(lfdem_run[0]), read_tiles(lfdem_run[1])
    monkeypatch.chdir(tmp_path)
    fig, (left, right) = plt.subplots(1, 2)
    k = n_snapshots(sim) - 1
    assert plot_force_network(sim, -1, ax=left) is left
    (pairs,) = [c for c in left.collections if len(c.get_segments()) > 0]
    assert len(pairs.get_segments()) == snapshot(sim, k).pair_i.size
    assert len(left.patches) == sim.sizes["particle"] + 1  # the discs and the Lees-Edwards cell
    assert plot_force_tiling(tiles, -1, ax=right) is right
    edges = int(tiles["edge_count"].values[k])
    assert sorted(len(c.get_segments()) for c in right.collections) == [edges] * 9
    assert plot_force_network(sim, k).figure is not fig  # no Axes given: a figure of its own
    assert len(figure_force_tiling(sim, tiles, -1, requested=(0.78, 2)).axes) == 2
    with pytest.raises(ValueError, match="snapshot 99"):
        plot_force_tiling(tiles, 99)
    assert list(tmp_path.iterdir()) == []
    plt.close("all")


def test_fig6_and_fig7_panels_draw_one_line_per_stress_into_the_axes_given(lfdem_run, tmp_path, monkeypatch):
    """freud's habit for the cluster figures: a panel draws each dataset's curve into the Axes
    given and returns it, the figure functions lay out one panel per phi (a row of two in Fig. 7);
    a run in `jammed` is dashed; no file is read or written."""
    import matplotlib.pyplot as plt

    from forcespace.clusters.dataset import read_clusters
    from forcespace.clusters.plot import (
        figure_clusters_force,
        figure_clusters_real,
        plot_count_density_force,
        plot_counts_force,
        plot_counts_real,
    )

    ds = read_clusters(lfdem_run[2])
    other = ds.copy()
    other.attrs = dict(ds.attrs, sigma=2 * float(ds.attrs["sigma"]))
    monkeypatch.chdir(tmp_path)
    _, (real, force, density) = plt.subplots(1, 3)
    assert plot_counts_real([ds, other], ax=real) is real
    np.testing.assert_array_equal(real.lines[0].get_ydata(), ds["n_clusters_real"].values)
    jammed = {(round(float(other.attrs["phi"]), 6), round(float(other.attrs["sigma"]), 6))}
    assert plot_counts_force([ds, other], ax=force, jammed=jammed) is force
    assert [line.get_linestyle() for line in force.lines if len(line.get_xdata())] == ["-", "--"]
    assert plot_count_density_force([ds], ax=density) is density
    np.testing.assert_array_equal(density.lines[0].get_ydata(), -ds["dn_clusters_force_ds"].values)
    assert len(figure_clusters_real([ds], [0.78, 0.8]).axes) == 2  # a panel per phi, one of them empty
    assert len(figure_clusters_force([ds], [0.78]).axes) == 2
    assert list(tmp_path.iterdir()) == []
    plt.close("all")


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    cli = pytest.importorskip("forcespace.simulate.cli", reason="simulator not available")
    del cli
    out = tmp_path_factory.mktemp("sim")
    sim = out / "sim.nc"
    argv = [
        "simulate",
        "--phi",
        "0.78",
        "--sigma",
        "2",
        "--n",
        "64",
        "--strain",
        "0.06",
        "--transient-strain",
        "0.02",
        "--snapshot-interval",
        "0.02",
        "--sample-interval",
        "0.01",
        "--seed",
        "3",
        "--out",
        str(sim),
    ]
    assert main(argv) == 0
    assert main(["tile", str(sim), "--out", str(out / "tiles.nc")]) == 0
    return sim, out / "tiles.nc"


@pytest.mark.slow
def test_simulator_output_tiles_at_round_off(simulated):
    sim, tiles = _check_tiles(*simulated)
    # the simulator's own balance is at solver tolerance, the tiling's at round-off
    assert np.all(tiles["input_balance_residual"].values < 1e-6)
