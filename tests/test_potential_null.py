"""The null model of V* matched on the kept density (statistics version 3): random sequential
addition to each snapshot's kept count, and V* - V*_null on uniform random heights."""

import numpy as np
import pytest

from forcespace.cli import main
from forcespace.potential.coarse import (
    coarse_grain,
    matched_null,
    random_sequential_addition,
)
from forcespace.potential.dataset import read_potential
from tests.support.tiles import OBLIQUE, clustered_points, make_tiles, periodic_distances

#: a cell of the size of the default run's tilings (area 28.5 h*^2; 15 points kept at l_bin 1.1)
CELL = np.array([[6.0, 0.4], [1.5, 5.0]])


def test_random_sequential_addition_places_the_target_at_distance_l_bin():
    rng = np.random.default_rng(2)
    pts = random_sequential_addition(12, OBLIQUE, 1.1, rng)
    d = periodic_distances(pts, pts, OBLIQUE)
    np.fill_diagonal(d, np.inf)
    assert len(pts) == 12 and d.min() >= 1.1
    # a target above what the cell holds (jamming coverage 0.547 of disks of diameter l_bin:
    # 0.547 * 40.5 / (pi 1.1^2 / 4) = 23 points): the addition jams below it and says so by its size
    jammed = random_sequential_addition(60, OBLIQUE, 1.1, rng)
    assert 15 < len(jammed) < 30


def test_the_null_keeps_what_the_data_keep_not_what_their_vertex_count_would():
    """Clustered vertices keep fewer points than as many uniform points do; the matched null has
    the data's kept count in every snapshot and realization."""
    rng = np.random.default_rng(5)
    vertices = [clustered_points(rng, CELL, n_clusters=60, per_cluster=10) for _ in range(6)]
    kept = [len(coarse_grain(v, CELL, 1.1, np.random.default_rng(k))) for k, v in enumerate(vertices)]
    same_count = [len(coarse_grain(rng.uniform(0, 1, (len(v), 2)) @ CELL, CELL, 1.1, rng)) for v in vertices]
    assert np.mean(same_count) > np.mean(kept) + 1  # the unmatched null of version 2 is denser
    null = matched_null(kept, [CELL] * 6, 1.1, seed=3, realizations=4)
    assert [[len(p) for p in sets] for sets in null] == [[m] * 4 for m in kept]


def test_v_excess_of_uniform_random_heights_is_consistent_with_zero(tmp_path):
    """Uniform random heights through the real pipeline (coarse-grain, potential): V* - V*_null is
    within two of its errors in the binomial share of the bins, 95.4 %, less two of its sampling
    errors for the bins used (independent bins), here about 92.7 %. 30 snapshots a state, so that
    the bootstrap error itself is known to a few per cent (with S snapshots a ratio to an estimated
    error follows Student's t with about S - 1 degrees of freedom: 93 % within 2 at S = 11)."""
    inside, total = 0, 0
    for seed in range(4):
        root = tmp_path / f"u{seed}"
        root.mkdir()
        make_tiles(
            root / "tiles.nc",
            n_snapshots=30,
            seed=seed,
            lattice=CELL,
            n_clusters=700,
            per_cluster=1,
            spread=0,
        )
        assert main(["coarse-grain", str(root / "tiles.nc"), "--out", str(root / "coarse.nc")]) == 0
        args = ["potential", str(root / "coarse.nc"), "--out", str(root / "potential.nc")]
        assert main([*args, "--null-seed", str(10 + seed)]) == 0
        ds = read_potential(root / "potential.nc")
        assert ds.attrs["null_model"] == "matched kept count" and ds.attrs["null_realizations"] == 20
        assert ds.attrs["mean_points_null"] == pytest.approx(ds.attrs["mean_points"], rel=1e-3)
        x, e = ds["V_excess"].values, ds["V_excess_err"].values
        ok = np.isfinite(x) & (e > 0)
        inside += int(np.sum(np.abs(x[ok]) < 2 * e[ok]))
        total += int(ok.sum())
    p = 0.954
    assert total > 250
    print(f"uniform heights: {inside}/{total} bins within two errors")
    assert inside / total >= p - 2 * np.sqrt(p * (1 - p) / total)
