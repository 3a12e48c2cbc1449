"""Force tilings: synthetic networks with known heights, body forces, degenerate inputs, tiles.nc.

Synthetic force networks: a random periodic point set, its periodic weighted Delaunay
triangulation, random heights on the faces plus two imposed lattice jumps; every edge carries the
height difference across it (h_right - h_left), so the network is exactly balanced and the tiling
must return those heights up to one constant and the imposed lattice. Round-off tolerances: the
heights are sums along breadth-first paths of O(sqrt F) edges of O(1) forces, so errors stay at
1e3 eps times the height scale; 1e-11 relative is a strict round-off bound that still fails on any
wrong edge, sign or image (those give O(1) errors).
"""

import numpy as np
import pytest

from forcespace.delaunay import (
    lees_edwards_cell,
    periodic_weighted_delaunay,
)
from forcespace.errors import ContractError
from forcespace.io import write_dataset
from forcespace.simulate.dataset import read_sim
from forcespace.tiling.dataset import build_tiles_dataset, read_tiles, tile_block
from forcespace.tiling.tiles import tile_sim, tile_snapshot
from tests.support.networks import as_snapshot, body_force_of, net_sum, network, random_network, sim_dataset

ROUND_OFF = 1e-11


@pytest.mark.parametrize("shift_frac", [0.0, 0.3, -0.45])
def test_random_heights_recovered_with_imposed_lattice(shift_frac):
    net, h, gamma, n_void = random_network(n=300, seed=1, shift_frac=shift_frac)
    til = tile_snapshot(**net, body_force=np.zeros((300, 2)))
    assert len(til.height) == n_void == len(h)  # every face is its own void here
    # one height per face, in face order of the void representatives: equal up to one constant
    reps = np.unique(til.void_of_face, return_index=True)[1]
    diff = til.height - h[reps]
    hscale = np.abs(h).max() + np.abs(gamma).max()
    assert np.ptp(diff, axis=0).max() < ROUND_OFF * hscale
    np.testing.assert_allclose(til.lattice, gamma, rtol=0, atol=ROUND_OFF * hscale)
    np.testing.assert_allclose(til.lattice_virial, gamma, rtol=0, atol=ROUND_OFF * hscale)
    assert til.closure_residual < ROUND_OFF and til.lattice_residual < ROUND_OFF
    assert til.unplaced_force_fraction == 0.0
    # the tile edges run from the left face's height by the force to the right face's height
    ends = til.edge_start + til.balanced_force[til.edge_pair]
    assert np.abs(ends).max() > 0 and len(til.edge_pair) == len(net["pair_i"])


def test_zero_body_force_is_maxwell_cremona():
    net, _, _, _ = random_network(n=200, seed=2)
    til = tile_snapshot(**net, body_force=body_force_of(net))  # zero up to round-off
    np.testing.assert_allclose(
        til.balanced_force, net["force"], rtol=0, atol=1e-12 * np.abs(net["force"]).max()
    )
    assert np.abs(til.gradient).max() < 1e-12 * np.abs(net["force"]).max()


def test_body_forces_split_into_balanced_and_gradient():
    net, h, gamma, _ = random_network(n=250, seed=3)
    n = 250
    rng = np.random.default_rng(4)
    q = rng.normal(size=(n, 2)) * 3.0
    loaded = dict(net, force=net["force"] + q[net["pair_i"]] - q[net["pair_j"]])
    body = -net_sum(n, loaded["pair_i"], loaded["pair_j"], loaded["force"])
    assert np.abs(body).max() > 1.0  # the body forces are real
    til = tile_snapshot(**loaded, body_force=body)
    scale = np.abs(loaded["force"]).max()
    # balanced at every particle to round-off, and the unique least-squares split: f_bal = f
    bal = net_sum(n, net["pair_i"], net["pair_j"], til.balanced_force)
    assert np.abs(bal).max() < ROUND_OFF * scale
    np.testing.assert_allclose(til.balanced_force, net["force"], rtol=0, atol=ROUND_OFF * scale)
    # the gradient part is orthogonal to every balanced force field (least squares)
    grad = loaded["force"] - til.balanced_force
    assert abs(np.sum(grad * til.balanced_force)) < ROUND_OFF * np.sum(loaded["force"] ** 2)
    np.testing.assert_allclose(til.lattice, gamma, rtol=0, atol=ROUND_OFF * np.abs(gamma).max() * 10)
    assert til.input_balance_residual < ROUND_OFF


def test_lees_edwards_shift_by_one_box_changes_basis_only():
    net, _, gamma, _ = random_network(n=150, seed=5, shift_frac=0.2)
    a = tile_snapshot(**net)
    b = tile_snapshot(**dict(net, shift=net["shift"] - net["box"][0]))
    # the second box edge (shift - Lx, Ly) = a2 - a1: Gamma_2' = Gamma_2 - Gamma_1
    np.testing.assert_allclose(b.lattice[0], a.lattice[0], atol=1e-10)
    np.testing.assert_allclose(b.lattice[1], a.lattice[1] - a.lattice[0], atol=1e-10)


def test_voids_join_faces_across_zero_force_edges():
    rng = np.random.default_rng(6)
    n = 200
    box = np.array([30.0, 30.0])
    pos = rng.uniform(0, 30, (n, 2))
    rad = np.ones(n)
    long_edge = 0.8 * np.median(np.sqrt(box.prod() / n))  # merge about half of the edges
    net, h, n_void = network(
        pos,
        rad,
        box,
        4.0,
        rng.normal(size=(2 * n, 2)),
        np.eye(2) * 5,
        merge=lambda d: np.hypot(*d) > 2.2 * long_edge,
    )
    til = tile_snapshot(**net)
    assert n_void < 2 * n
    assert len(til.height) == n_void
    assert til.closure_residual < ROUND_OFF
    # the voids' heights are the merged face heights up to one constant
    reps = np.unique(til.void_of_face, return_index=True)[1]
    assert np.ptp(til.height - h[reps], axis=0).max() < ROUND_OFF * 10


@pytest.mark.parametrize("origin", [0.5, 0.0])  # 0: points on the cell edges
def test_square_lattice_cocircular_points(origin):
    m, a = 8, 2.0
    g = np.arange(m) * a + origin
    x, y = np.meshgrid(g, g)
    pos = np.column_stack([x.ravel(), y.ravel()])
    rng = np.random.default_rng(7)
    gamma = np.array([[3.0, 1.0], [-0.5, 2.0]])
    # diagonals carry no force: the two triangles of each square are one void, one vertex per square
    net, h, n_void = network(
        pos,
        np.ones(m * m),
        [m * a, m * a],
        0.0,
        rng.normal(size=(2 * m * m, 2)),
        gamma,
        merge=lambda d: np.hypot(*d) > 1.2 * a,
    )
    assert n_void == m * m
    assert np.allclose(np.abs(net["separation"]).max(axis=1), a)  # only lattice bonds interact
    til = tile_snapshot(**net)
    assert len(til.height) == m * m
    assert til.closure_residual < ROUND_OFF and til.lattice_residual < ROUND_OFF
    np.testing.assert_allclose(til.lattice, gamma, atol=ROUND_OFF * 10)


def test_duplicate_points_are_a_clear_error():
    net, _, _, _ = random_network(n=60, seed=8)
    pos = net["position"].copy()
    pos[5] = pos[17]
    with pytest.raises(ContractError, match="particles 5 and 17 coincide"):
        tile_snapshot(**dict(net, position=pos))


def test_snapshot_without_interactions():
    rng = np.random.default_rng(9)
    pos = rng.uniform(0, 20, (50, 2))
    empty = np.zeros((0, 2))
    til = tile_snapshot(pos, np.ones(50), [20.0, 20.0], 3.0, [], [], empty, empty, rng.normal(size=(50, 2)))
    assert len(til.height) == 1  # all faces one void
    assert np.all(til.lattice == 0) and til.closure_residual == 0 and til.lattice_residual == 0
    assert til.unplaced_force_fraction == 0 and til.unrepresented_body_force_fraction == 1.0


def test_particle_without_neighbours_is_reported():
    net, _, _, _ = random_network(n=200, seed=10)
    lonely = 7
    keep = (net["pair_i"] != lonely) & (net["pair_j"] != lonely)
    cut = {k: (v[keep] if k in ("pair_i", "pair_j", "separation", "force") else v) for k, v in net.items()}
    body = -net_sum(200, cut["pair_i"], cut["pair_j"], cut["force"])
    body[lonely] = [0.3, -0.4]  # a drag nothing balances
    til = tile_snapshot(**cut, body_force=body)
    norms = np.linalg.norm(body, axis=1)
    assert til.unrepresented_body_force_fraction == pytest.approx(norms[lonely] / norms.sum(), rel=1e-12)
    assert til.closure_residual < ROUND_OFF and til.balance_residual < ROUND_OFF
    assert til.lattice_residual < ROUND_OFF


def test_crossing_pair_is_unplaced_and_reported(tmp_path):
    net, _, _, _ = random_network(n=200, seed=11)
    n = 200
    # a pair between particles that are not Delaunay neighbours crosses network edges
    tri = periodic_weighted_delaunay(
        net["position"], lees_edwards_cell(net["box"], net["shift"]), net["radius"]
    )
    neighbours = set(map(tuple, np.sort(np.column_stack([net["pair_i"], net["pair_j"]]), axis=1).tolist()))
    pos = tri.position
    i = 0
    d = pos - pos[i]
    dist = np.hypot(*d.T)
    j = next(int(k) for k in np.argsort(dist)[1:] if (min(i, k), max(i, k)) not in neighbours)
    g = np.array([[0.7, -0.2]])
    crossed = dict(
        net,
        pair_i=np.append(net["pair_i"], i),
        pair_j=np.append(net["pair_j"], j),
        separation=np.vstack([net["separation"], d[j]]),
        force=np.vstack([net["force"], g]),
    )
    body = -net_sum(n, crossed["pair_i"], crossed["pair_j"], crossed["force"])
    til = tile_snapshot(**crossed, body_force=body)
    norms = np.linalg.norm(crossed["force"], axis=1)
    assert not til.placed[-1] and til.placed[:-1].all()
    assert til.unplaced_force_fraction == pytest.approx(norms[-1] / norms.sum(), rel=1e-12)
    assert til.closure_residual < ROUND_OFF and til.lattice_residual < ROUND_OFF
    # through the stage: fails with a clear message above the configured limit
    snap = as_snapshot(crossed, body)
    ds = sim_dataset([snap], crossed["radius"])
    tile_sim(ds, max_unplaced_force_fraction=0.5)
    with pytest.raises(ContractError, match="not edges of the planar network"):
        tile_sim(ds, max_unplaced_force_fraction=til.unplaced_force_fraction / 2)


def test_separation_that_is_not_an_image_is_named():
    net, _, _, _ = random_network(n=80, seed=12)
    wrong = dict(net, shift=net["shift"] + 0.37)  # separations computed with another shift
    with pytest.raises(ContractError, match="separation"):
        tile_snapshot(**wrong)


def test_tiles_file_contract_round_trip(tmp_path):
    from forcespace.cli import main

    radius = np.where(np.arange(120) % 2, 1.4, 1.0)
    nets = [random_network(n=120, seed=s, radius=radius) for s in (13, 14)]
    snaps = [as_snapshot(net, body_force_of(net), strain=0.5 * k) for k, (net, *_) in enumerate(nets)]
    sim = write_dataset(sim_dataset(snaps, nets[0][0]["radius"], sigma=4.0), tmp_path / "sim.nc")
    assert main(["tile", str(sim), "--out", str(tmp_path / "tiles.nc")]) == 0
    ds = read_tiles(tmp_path / "tiles.nc")
    for name, var in ds.variables.items():
        assert "units" in var.attrs or name in ds.dims, name
    assert ds["vertex_count"].attrs["sample_dimension"] == "vertex"
    assert ds.attrs["height_scale"] == 4.0 and ds.attrs["sigma"] == 4.0
    np.testing.assert_allclose(ds["height"].values * 4.0, ds["height_raw"].values, rtol=1e-15)
    for k, (_, _, gamma, n_void) in enumerate(nets):
        heights, lattice = tile_block(ds, k, raw=True)
        assert len(heights) == n_void
        np.testing.assert_allclose(lattice, gamma, atol=1e-10)
    assert ds["closure_residual"].values.max() < ROUND_OFF
    # bad input: no output written, the error names the option
    assert (
        main(["tile", str(sim), "--out", str(tmp_path / "x.nc"), "--max-unplaced-force-fraction", "2"]) == 2
    )
    assert not (tmp_path / "x.nc").exists()
    # a tiles.nc missing a variable is named
    write_dataset(ds.drop_vars("lattice"), tmp_path / "bad.nc")
    with pytest.raises(ContractError, match="bad.nc: variable 'lattice'"):
        read_tiles(tmp_path / "bad.nc")


def test_build_dataset_of_no_snapshots():
    ds = build_tiles_dataset([], [], {"phi": 0.78, "sigma": 2.0, "N": 3}, {}, "test")
    assert ds.sizes.get("vertex", 0) == 0 and ds.sizes.get("snapshot", 0) == 0


def test_stage_error_names_file_and_snapshot(tmp_path):
    from forcespace.cli import main

    net, *_ = random_network(n=60, seed=15)
    bad = dict(net, position=net["position"].copy())
    bad["position"][3] = bad["position"][9]
    snaps = [as_snapshot(net, body_force_of(net)), as_snapshot(bad, body_force_of(net), strain=0.5)]
    sim = write_dataset(sim_dataset(snaps, net["radius"]), tmp_path / "sim.nc")
    with pytest.raises(ContractError, match=r"sim.nc.*snapshot 1 \(strain 0.5\).*particles 3 and 9 coincide"):
        tile_sim(read_sim(sim), source=sim)
    assert main(["tile", str(sim), "--out", str(tmp_path / "tiles.nc")]) == 2
    assert not (tmp_path / "tiles.nc").exists()


@pytest.mark.parametrize("weighted", [True, False])
def test_margin_images_give_the_full_images_triangulation(weighted):
    rng = np.random.default_rng(16)
    pos = rng.uniform(0, 40, (400, 2))
    rad = rng.choice([1.0, 1.4], 400) if weighted else None
    cell = lees_edwards_cell([40.0, 40.0], 13.0)

    def canonical(tri):
        rows = np.column_stack([tri.triangle, tri.offset.reshape(-1, 6)])
        return sorted(map(tuple, rows.tolist()))

    fast = periodic_weighted_delaunay(pos, cell, rad)
    full = periodic_weighted_delaunay(pos, cell, rad, margin=np.inf)
    assert canonical(fast) == canonical(full)
    assert np.array_equal(fast.hidden, full.hidden)


def test_pair_listed_twice_is_named():
    net, *_ = random_network(n=60, seed=17)
    k = 4
    ragged = ("pair_i", "pair_j", "separation", "force")
    twice = {key: (np.concatenate([v, v[k : k + 1]]) if key in ragged else v) for key, v in net.items()}
    # also listed the other way round: (j, i) with the opposite separation
    flipped = dict(twice, pair_i=np.append(net["pair_i"], net["pair_j"][k]),
                   pair_j=np.append(net["pair_j"], net["pair_i"][k]),
                   separation=np.vstack([net["separation"], -net["separation"][k]]))  # fmt: skip
    for bad in (twice, flipped):
        with pytest.raises(
            ContractError, match=rf"pair \({net['pair_i'][k]}, {net['pair_j'][k]}\) is listed twice"
        ):
            tile_snapshot(**bad)
