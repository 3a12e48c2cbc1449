"""The cluster-state classifier: single linkage against brute force, wrapping clusters, S(q) of
Poisson points, of random dimers and of a lattice, the Poisson null model, and the labels in three
directions (Thomas cluster process -> clustered, Poisson points at the same density ->
non-clustered, an intermittent or one-frame run -> marginal), on Gaussian blobs and a box-spanning
slab across densities; a state.nc is one seed replica, and Fig. 10 combines them."""

import numpy as np
import pytest
from scipy.sparse.csgraph import connected_components

from forcespace.md.state import (
    DEFAULTS,
    analyse_frames,
    classify,
    clusters,
    first_minimum,
    mass_weighted_distribution,
    pair_correlation,
    poisson_null,
    size_bins,
    structure_factor,
)

BOX = np.array([100.0, 100.0])
CUT = 1.5  # single-linkage cutoff (h*) of the label tests


def _brute_force_labels(pos, box, cutoff):
    d = pos[:, None, :] - pos[None, :, :]
    d -= box * np.round(d / box)
    adjacency = (np.hypot(d[..., 0], d[..., 1]) <= cutoff) & ~np.eye(len(pos), dtype=bool)
    return connected_components(adjacency, directed=False)[1]


def _same_partition(a, b):
    pairs = set(zip(a.tolist(), b.tolist(), strict=True))
    return len(pairs) == len(set(a.tolist())) == len(set(b.tolist()))


def test_single_linkage_matches_brute_force_periodic_distances():
    rng = np.random.default_rng(3)
    box = np.array([20.0, 12.0])
    for n, cutoff in ((150, 1.0), (300, 0.9), (60, 2.5)):
        pos = rng.uniform(0, 1, (n, 2)) * box
        labels, sizes, _ = clusters(pos, box, cutoff)
        ref = _brute_force_labels(pos, box, cutoff)
        assert _same_partition(labels, ref)
        assert sizes.sum() == n and len(sizes) == len(set(ref.tolist()))


def test_wrapping_cluster_is_detected():
    box = np.array([30.0, 30.0])
    chain = np.column_stack([np.arange(0, 30, 0.9), np.full(34, 15.0)])  # closes around x
    labels, sizes, wraps = clusters(chain, box, 1.0)
    assert len(sizes) == 1 and wraps.all()
    segment = chain[:20]  # same chain, open
    assert not clusters(segment, box, 1.0)[2].any()
    # a diagonal chain wrapping through both boundaries; shifted positions give the same answer
    diag = np.column_stack([np.arange(0, 30, 0.6), np.arange(0, 30, 0.6)])
    for shift in (0.0, 7.3):
        assert clusters(diag + shift, box, 1.0)[2].all()
    # a compact blob that straddles the periodic corner is not a wrapping cluster
    rng = np.random.default_rng(4)
    blob = rng.normal(0.0, 0.8, (200, 2))
    labels, sizes, wraps = clusters(blob, box, 1.0)
    assert not wraps[np.argmax(sizes)]


def test_mass_weighted_distribution_bins():
    sizes = np.array([1, 1, 2, 3, 4, 7, 8, 100])
    n = sizes.sum()
    p = mass_weighted_distribution(sizes, n)
    assert list(size_bins(n)) == [1, 2, 4, 8, 16, 32, 64]
    np.testing.assert_allclose(p, np.array([2, 5, 11, 8, 0, 0, 100]) / n)
    assert p.sum() == pytest.approx(1.0)


def test_structure_factor_of_poisson_points_is_one():
    """E|rho_q|^2 / N = 1 at every nonzero lattice q for uniform points; the shell means agree with 1
    within 4 standard errors (Exp(1) per vector: error 1 / sqrt(vectors x frames))."""
    rng = np.random.default_rng(5)
    frames = [rng.uniform(0, 1, (2000, 2)) * BOX for _ in range(10)]
    out = [structure_factor(pos, BOX, 3.0, 0.25) for pos in frames]
    counts = out[0][2]
    s = np.mean([o[1] for o in out], axis=0)
    valid = counts > 0
    err = 1.0 / np.sqrt(counts[valid] * len(frames))
    assert np.all(np.abs(s[valid] - 1.0) <= 4 * err)
    assert counts[0] >= 20  # the lowest shell holds enough vectors for a stable pre-peak test


def test_structure_factor_of_a_lattice_vanishes_below_its_bragg_peak():
    a = 2.0  # square lattice, first Bragg peak at 2 pi / a = 3.14
    g = np.arange(0, 100, a)
    pos = np.array([(x, y) for x in g for y in g]) + 0.1
    q, s, counts = structure_factor(pos, BOX, 3.0, 0.25)
    assert np.nanmax(s) < 1e-20 * len(pos)


def test_structure_factor_equals_the_direct_sum_over_particles_and_vectors():
    """The particle-by-particle sum of exp(-i q.r) against numpy's all-at-once sum over every lattice
    vector of the half plane, in a rectangular box (Lx != Ly: the two axes' vectors differ); the
    two differ by rounding only."""
    rng = np.random.default_rng(11)
    box = np.array([30.0, 20.0])
    pos = rng.uniform(0, 1, (300, 2)) * box
    q_max, q_bin = 3.0, 0.25
    kx, ky = np.meshgrid(np.arange(0, 15), np.arange(-10, 11), indexing="ij")
    qx, qy = 2 * np.pi * kx.ravel() / box[0], 2 * np.pi * ky.ravel() / box[1]
    q = np.hypot(qx, qy)
    keep = ((qx > 0) | ((qx == 0) & (qy > 0))) & (q <= q_max)
    rho = np.exp(-1j * (np.outer(pos[:, 0], qx[keep]) + np.outer(pos[:, 1], qy[keep]))).sum(axis=0)
    shell = np.minimum((q[keep] / q_bin).astype(int), 11)
    counts = np.bincount(shell, minlength=12)
    expected = np.bincount(shell, weights=np.abs(rho) ** 2 / len(pos), minlength=12) / np.maximum(counts, 1)
    q_c, s, n_vectors = structure_factor(pos, box, q_max, q_bin)
    assert np.array_equal(n_vectors, counts)
    valid = counts > 0
    assert np.allclose(s[valid], expected[valid], rtol=1e-10, atol=0)
    assert np.all(np.isnan(s[~valid]))


def test_first_minimum_of_a_known_curve():
    r = np.arange(0.0, 4.0, 0.01) + 0.005
    g = 1 + 2 * np.exp(-((r - 1.1) ** 2) / 0.02) - 0.5 * np.exp(-((r - 1.7) ** 2) / 0.05)
    g[r < 0.9] = 0
    assert first_minimum(r, g) == pytest.approx(1.7, abs=0.03)
    assert first_minimum(r, np.ones_like(r)) is None


def test_pair_correlation_of_poisson_points_is_one():
    rng = np.random.default_rng(6)
    frames = np.stack([rng.uniform(0, 1, (3000, 2)) * BOX for _ in range(3)])
    r, g = pair_correlation(frames, BOX, 4.0, dr=0.2)
    pairs = len(frames) * 3000 * 2999 / np.prod(BOX) * np.pi * ((r + 0.1) ** 2 - (r - 0.1) ** 2)
    np.testing.assert_array_less(np.abs(g - 1), 5 / np.sqrt(pairs))


def _blobs(rng, n, n_blobs=16, spread=1.0):
    """n points in n_blobs Gaussian blobs of std `spread` on a 4 x 4 grid (spacing 25)."""
    centres = np.array([(12.5 + 25 * i, 12.5 + 25 * j) for i in range(4) for j in range(4)])[:n_blobs]
    which = np.arange(n) % n_blobs
    return np.mod(centres[which] + rng.normal(0, spread, (n, 2)), BOX)


@pytest.mark.parametrize("n", [1000, 2000, 4000, 8000])
def test_blobs_are_clustered_and_poisson_points_are_not(n):
    rng = np.random.default_rng(n)
    blobs = np.stack([_blobs(rng, n) for _ in range(10)])
    out = analyse_frames(blobs, BOX, CUT)
    assert out["label"] == 1, out
    assert out["s_q_peak"] > 10 * DEFAULTS["s_q_threshold"] and out["mass_peak_size"] > 1
    assert out["spanning_fraction"] == 0.0
    poisson = rng.uniform(0, 1, (10, n, 2)) * BOX
    out = analyse_frames(poisson, BOX, CUT)
    assert out["label"] == 0, out
    assert out["s_q_peak"] < DEFAULTS["s_q_threshold"]
    # Poisson points at z = rho pi r_c^2 above the continuum percolation value 4.5 span the box,
    # yet without a low-q pre-peak they stay non-clustered
    z = n / BOX.prod() * np.pi * CUT**2
    if z > 5.5:
        assert out["spanning_fraction"] == 1.0
    if z < 3.5:
        assert out["spanning_fraction"] == 0.0


def test_dense_slab_is_percolated():
    """A liquid slab across the box (phase separation into a band) spans it and has S(q) >> 1 at
    the lowest q: percolated."""
    rng = np.random.default_rng(8)
    frames = []
    for _ in range(6):
        pos = rng.uniform(0, 1, (4000, 2)) * np.array([100.0, 20.0]) + np.array([0.0, 40.0])
        frames.append(pos)
    out = analyse_frames(np.stack(frames), BOX, CUT)
    assert out["spanning_fraction"] == 1.0 and out["label"] == 2
    assert out["s_q_peak_q"] == pytest.approx(0.125)


def test_errors_come_with_every_order_parameter():
    rng = np.random.default_rng(9)
    out = analyse_frames(np.stack([_blobs(rng, 1000) for _ in range(10)]), BOX, CUT)
    for name in (
        "weight_average_size",
        "largest_fraction",
        "monomer_fraction",
        "s_q_peak",
        "mass_peak_fraction",
    ):
        assert np.isfinite(out[f"{name}_err"]) and out[f"{name}_err"] >= 0
    assert out["p_w_err"].shape == out["p_w"].shape


def test_bad_cutoff_is_refused():
    with pytest.raises(ValueError, match="cutoff"):
        clusters(np.zeros((3, 2)), BOX, 60.0)


def _run(frames, density, temperature, rate, seed=1):
    out = analyse_frames(frames, BOX, CUT)
    attrs = {"phi": 0.8, "sigma": 2.0, "eps_well": 1.0, "s": 1.0, "h0": 2.0, "A": 0.1, "r_well": 1.12,
             "anneal_rate": rate, "seed": seed}  # fmt: skip
    return {**out, "cutoff_rule": "fixed", "n": frames.shape[1], "density": density,
            "temperature": temperature, "attrs": attrs}  # fmt: skip


def test_state_grid_and_slow_anneal_check():
    from forcespace.md.dataset import build_state

    rng = np.random.default_rng(10)
    blobs = np.stack([_blobs(rng, 1000) for _ in range(5)])
    poisson = rng.uniform(0, 1, (5, 1000, 2)) * BOX
    runs = [_run(blobs, 0.1, 0.3, 0.01), _run(poisson, 0.1, 1.0, 0.01)]
    slow = [_run(blobs, 0.1, 0.3, 0.005)]
    ds = build_state(runs, dict(DEFAULTS), {}, "test", slow)
    assert ds["label"].values.tolist() == [[1, 0]]
    assert ds["label_slow_anneal"].values.tolist() == [[1, -1]]
    assert ds.attrs["anneal_check"] == "1 of 1 labels unchanged with the anneal rate times 0.5"
    assert all("units" in ds[v].attrs for v in ds.variables)
    with pytest.raises(ValueError, match="off the grid"):
        build_state(runs, dict(DEFAULTS), {}, "test", [_run(blobs, 0.2, 0.3, 0.005)])
    with pytest.raises(ValueError, match="missing"):
        build_state([*runs, _run(poisson, 0.2, 1.0, 0.01)], dict(DEFAULTS), {}, "test")


def test_state_is_one_seed_replica():
    """A state.nc holds one seed replica (attribute seed); runs or reruns of two seeds are refused."""
    from forcespace.md.dataset import build_state

    rng = np.random.default_rng(11)
    blobs = np.stack([_blobs(rng, 1000) for _ in range(5)])
    runs = [_run(blobs, 0.1, 0.3, 0.01, seed=3), _run(blobs, 0.1, 1.0, 0.01, seed=3)]
    assert build_state(runs, dict(DEFAULTS), {}, "test").attrs["seed"] == 3
    with pytest.raises(ValueError, match=r"one seed replica, got seeds \[1, 3\]"):
        build_state([runs[0], _run(blobs, 0.1, 1.0, 0.01, seed=1)], dict(DEFAULTS), {}, "test")
    with pytest.raises(ValueError, match="one seed replica"):
        build_state(runs, dict(DEFAULTS), {}, "test", [_run(blobs, 0.1, 0.3, 0.005, seed=1)])


def test_fig10_combines_seed_replicas(tmp_path):
    """Fig. 10 with two replicas of one potential: the first seed's labels are drawn, the point
    whose label differs in the other seed is ringed, the printed S(q) peak is the replicas' mean;
    replicas on another grid are refused."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from forcespace.io import write_dataset
    from forcespace.md.dataset import build_state, read_md_state
    from forcespace.md.plot import figure_md_state, plot_md_state_diagram
    from forcespace.plotstyle import save

    rng = np.random.default_rng(12)
    blobs = np.stack([_blobs(rng, 1000) for _ in range(5)])
    poisson = rng.uniform(0, 1, (5, 1000, 2)) * BOX
    a = build_state([_run(blobs, 0.1, 0.3, 0.01), _run(poisson, 0.1, 1.0, 0.01)], dict(DEFAULTS), {}, "t")
    b = build_state(
        [_run(poisson, 0.1, 0.3, 0.01, seed=3), _run(poisson, 0.1, 1.0, 0.01, seed=3)],
        dict(DEFAULTS),
        {},
        "t",
    )
    assert a["label"].values.tolist() == [[1, 0]] and b["label"].values.tolist() == [[0, 0]]
    fig, ax = plt.subplots()
    assert plot_md_state_diagram(a, [b], ax=ax) is ax
    lines = {line.get_label(): line for line in ax.get_lines()}
    ring = lines["label differs in another seed"]
    assert list(ring.get_xdata()) == [0.1] and list(ring.get_ydata()) == [0.3]
    assert list(lines["clustered"].get_ydata()) == [0.3]  # the first seed's label
    mean = 0.5 * (a["s_q_peak"].values[0, 0] + b["s_q_peak"].values[0, 0])
    assert any(t.get_text() == f"{mean:.1f}" for t in ax.texts)
    assert "2 seeds" in ax.get_title()
    plt.close(fig)
    paths = [write_dataset(ds, tmp_path / f"state{k}.nc") for k, ds in enumerate((a, b))]
    figs = [tmp_path / "fig10.png"]
    fig10 = figure_md_state([[read_md_state(p) for p in paths]], [[]])
    assert save(fig10, figs) == figs and figs[0].stat().st_size > 1000
    other = b.assign_coords(temperature=[0.3, 0.9])
    with pytest.raises(ValueError, match="not replicas"):
        plot_md_state_diagram(a, [other])


def test_fig10_snapshots_show_what_their_label_rests_on():
    """Each snapshot states the classifier's evidence: the S(q) pre-peak and the size ratio to the
    Poisson null, each with its error against its threshold and marked when within n_sigmas errors
    of it (it then decides nothing), and the largest cluster."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import xarray as xr

    from forcespace.md.dataset import build_state
    from forcespace.md.plot import label_evidence, plot_snapshot

    rng = np.random.default_rng(13)
    blobs = np.stack([_blobs(rng, 1000) for _ in range(5)])
    poisson = rng.uniform(0, 1, (5, 1000, 2)) * BOX
    state = build_state([_run(blobs, 0.1, 0.3, 0.01), _run(poisson, 0.1, 1.0, 0.01)], dict(DEFAULTS), {}, "t")
    thr, ratio_thr = DEFAULTS["s_q_threshold"], DEFAULTS["size_ratio_threshold"]
    peak, err = state["s_q_peak"].values[0], state["s_q_peak_err"].values[0]
    ratio, ratio_err = state["size_ratio"].values[0], state["size_ratio_err"].values[0]
    clustered, fluid = label_evidence(state, 0, 0), label_evidence(state, 0, 1)
    assert f"{peak[0]:.2f} $\\pm$ {err[0]:.2f} > {thr:g}\n" in clustered and "within" not in clustered
    assert f"{peak[1]:.2f} $\\pm$ {err[1]:.2f} < {thr:g}\n" in fluid and "within" not in fluid
    assert f"= {ratio[0]:.2f} $\\pm$ {ratio_err[0]:.2f} > {ratio_thr:g}" in clustered
    assert f"= {ratio[1]:.2f} $\\pm$ {ratio_err[1]:.2f} < {ratio_thr:g}" in fluid
    null = state["null_weight_average_size"].values[0, 1]
    assert f"{state['weight_average_size'].values[0, 1]:.3g}/{null:.3g} =" in fluid
    largest = 100 * state["largest_fraction"].values[0, 0]
    assert f"largest cluster {largest:.1f} %" in clustered
    # a pre-peak 2.1 +- 0.08 over the threshold 2: above by the value, undecided by its error
    near = state.copy(deep=True)
    near["s_q_peak"][0, 0], near["s_q_peak_err"][0, 0] = thr + 0.1, 0.08
    assert "> 2 (within 2$\\sigma$)" in label_evidence(near, 0, 0)
    near["s_q_peak_err"][0, 0] = 0.04
    assert "within" not in label_evidence(near, 0, 0)
    # the snapshot carries it, for the grid point of the run drawn
    run = xr.Dataset(
        {"position": (("frame", "particle", "xy"), poisson[-1:]), "box": ("xy", BOX)},
        attrs={"density": 0.1, "temperature": 1.0},
    )
    fig, ax = plt.subplots()
    assert plot_snapshot(run, state, ax=ax) is ax
    assert [t.get_text() for t in ax.texts] == [fluid] and "non-clustered" in ax.get_title()
    (points,) = ax.collections
    np.testing.assert_array_equal(points.get_offsets(), poisson[-1])  # the final frame
    assert plot_snapshot(run, state).figure is not fig  # no Axes given: a figure of its own
    plt.close("all")


def test_at_density_0_2_poisson_points_have_clusters_and_are_non_clustered_by_both_statistics():
    """The old size condition's failure: Poisson points at rho 0.2 with the runs' cutoff 1.5 h* have a
    monomer fraction exp(-rho pi r_c^2) = 0.24 and P_w peaking at size 2, so "P_w peaks above 1"
    held for an ideal gas. Against the null model (uniform random points at the same density and
    cutoff) their size ratio is 1 within its error, and both statistics decide non-clustered."""
    rng = np.random.default_rng(14)
    rho, cut = 0.2, 1.5
    n = int(rho * BOX.prod())
    out = analyse_frames(rng.uniform(0, 1, (8, n, 2)) * BOX, BOX, cut)
    z = rho * np.pi * cut**2
    # the exact fraction of n points in the box, (1 - pi r_c^2 / A)^(n - 1), is exp(-z) to 1e-4
    assert out["monomer_fraction"] == pytest.approx(np.exp(-z), abs=3 * out["monomer_fraction_err"])
    assert out["mass_peak_size"] == 2
    assert out["size_ratio"] == pytest.approx(1.0, abs=3 * out["size_ratio_err"])
    k = DEFAULTS["n_sigmas"]
    assert DEFAULTS["size_ratio_threshold"] - out["size_ratio"] > k * out["size_ratio_err"]
    assert DEFAULTS["s_q_threshold"] - out["s_q_peak"] > k * out["s_q_peak_err"]
    assert out["label"] == 0


def test_poisson_null_against_its_low_density_limits():
    """The null model is computed, not assumed: its monomer fraction is exp(-z), z = rho pi r_c^2,
    and its weight-average size 1 + z to first order in z (each particle's z neighbours; the
    second-order term, neighbours of neighbours outside the first disc, is below z^2)."""
    for rho, cut in ((0.05, 1.0), (0.1, 1.5)):
        n = int(rho * BOX.prod())
        null = poisson_null(n, BOX, cut, 40, seed=2)
        z = rho * np.pi * cut**2
        assert null["null_monomer_fraction"] == pytest.approx(
            np.exp(-z), abs=4 * null["null_monomer_fraction_err"]
        )
        excess = null["null_weight_average_size"] - 1 - z
        assert -4 * null["null_weight_average_size_err"] < excess < z**2
        assert null["null_spanning_fraction"] == 0.0
    with pytest.raises(ValueError, match="null_frames"):
        poisson_null(100, BOX, 1.0, 1, seed=1)


def test_structure_factor_of_random_dimers_is_one_plus_j0():
    """The S(q) threshold's reference: randomly placed rigid dimers of length d have S(q) = 1 +
    J0(q d) (orientation average in 2D), so S(q -> 0) = 2, their weight-average size. The lowest
    shells agree within 4 standard errors (the scatter of the frames)."""
    from scipy.special import j0

    rng = np.random.default_rng(15)
    d, n_pairs, frames = 1.0, 1000, 20
    shells = []
    for _ in range(frames):
        centre = rng.uniform(0, 1, (n_pairs, 2)) * BOX
        angle = rng.uniform(0, 2 * np.pi, n_pairs)
        half = 0.5 * d * np.column_stack([np.cos(angle), np.sin(angle)])
        pos = np.mod(np.concatenate([centre + half, centre - half]), BOX)
        q, s, counts = structure_factor(pos, BOX, 3.0, 0.25)
        shells.append(s)
    shells = np.array(shells)
    mean, err = shells.mean(axis=0), shells.std(axis=0, ddof=1) / np.sqrt(frames)
    # the shell mean of 1 + J0(|q| d) over the shell's lattice vectors
    mx = int(np.floor(3.0 * BOX[0] / (2 * np.pi)))
    m = np.arange(-mx, mx + 1)
    qx, qy = np.meshgrid(2 * np.pi * m[m >= 0] / BOX[0], 2 * np.pi * m / BOX[1], indexing="ij")
    qq = np.hypot(qx, qy)
    keep = ((qx > 0) | ((qx == 0) & (qy > 0))) & (qq <= 3.0)
    shell = np.minimum((qq[keep] / 0.25).astype(int), len(q) - 1)
    expected = np.bincount(shell, weights=1 + j0(qq[keep] * d), minlength=len(q)) / counts
    assert np.all(np.abs(mean[:4] - expected[:4]) < 4 * err[:4])
    assert expected[0] == pytest.approx(2.0, abs=0.01)


def _thomas(rng, n, parents, spread):
    """Neyman-Scott (Thomas) cluster process with n points: uniform parents, each point attached to a
    random parent and displaced by an isotropic Gaussian of std `spread` (periodic box)."""
    centres = rng.uniform(0, 1, (parents, 2)) * BOX
    return np.mod(centres[rng.integers(0, parents, n)] + rng.normal(0, spread, (n, 2)), BOX)


@pytest.mark.parametrize("rho", [0.1, 0.2])
def test_thomas_process_is_clustered_and_poisson_points_at_its_density_are_not(rho):
    """Planted effect and null at the MD's densities and cutoff: a Thomas process (8 points per
    parent on average, std 0.7 h*) is clustered by both statistics beyond n_sigmas errors; uniform
    random points at the same density are non-clustered by both."""
    rng = np.random.default_rng(int(100 * rho))
    n = int(rho * BOX.prod())
    k = DEFAULTS["n_sigmas"]
    out = analyse_frames(np.stack([_thomas(rng, n, n // 8, 0.7) for _ in range(10)]), BOX, CUT)
    assert out["label"] == 1, (out["size_ratio"], out["s_q_peak"])
    assert out["size_ratio"] - DEFAULTS["size_ratio_threshold"] > k * out["size_ratio_err"]
    assert out["s_q_peak"] - DEFAULTS["s_q_threshold"] > k * out["s_q_peak_err"]
    out = analyse_frames(rng.uniform(0, 1, (10, n, 2)) * BOX, BOX, CUT)
    assert out["label"] == 0
    assert DEFAULTS["size_ratio_threshold"] - out["size_ratio"] > k * out["size_ratio_err"]
    assert DEFAULTS["s_q_threshold"] - out["s_q_peak"] > k * out["s_q_peak_err"]


def test_a_run_that_does_not_decide_is_marginal():
    """Noise: a run whose frames alternate between a Thomas process and Poisson points (four frames,
    each its own block) has both statistics within n_sigmas errors of their thresholds: marginal,
    neither clustered nor non-clustered. So is a Thomas process seen in a single frame (no error)."""
    rng = np.random.default_rng(16)
    n = 1000
    frames = np.stack([_thomas(rng, n, n // 8, 0.7) if k % 2 == 0 else rng.uniform(0, 1, (n, 2)) * BOX
                       for k in range(4)])  # fmt: skip
    out = analyse_frames(frames, BOX, CUT)
    k = DEFAULTS["n_sigmas"]
    assert abs(out["size_ratio"] - DEFAULTS["size_ratio_threshold"]) < k * out["size_ratio_err"]
    assert abs(out["s_q_peak"] - DEFAULTS["s_q_threshold"]) < k * out["s_q_peak_err"]
    assert out["label"] == 3
    one = analyse_frames(frames[:1], BOX, CUT)
    assert one["size_ratio"] > 2 * DEFAULTS["size_ratio_threshold"] and one["label"] == 3


def test_classify_decides_each_statistic_by_its_error():
    """clustered: both above by more than n_sigmas errors; non-clustered: either below by more;
    marginal otherwise; percolated: clustered and spanning; where the null percolates the size
    ratio decides nothing."""
    far, near = (3.0, 0.1), (2.1, 0.1)  # 10 and 1 errors above the threshold 2
    low = (1.2, 0.1)
    assert classify(*far, *far, 0.0) == 1
    assert classify(*far, *far, 1.0) == 2
    assert classify(*near, *far, 1.0) == 3 and classify(*far, *near, 0.0) == 3
    assert classify(*low, *near, 0.0) == 0 and classify(*far, *low, 1.0) == 0
    assert classify(3.0, np.inf, *far, 0.0) == 3  # one frame: no error, no decision
    assert classify(*low, *far, 0.0, null_spans=True) == 1
    assert classify(*far, *low, 0.0, null_spans=True) == 0
    assert classify(*near, *far, 0.0, settings={"n_sigmas": 0.5}) == 1


def test_bonded_pairs_raise_s_q_yet_stay_non_clustered():
    """An attractive homogeneous fluid has bonded neighbours: half the particles in random dimers
    (d = 1 h*) give S(q -> 0) = 1.5 and P_w peaking at size 2, yet both statistics stay below their
    thresholds: non-clustered."""
    rng = np.random.default_rng(17)
    frames = []
    for _ in range(10):
        centre = rng.uniform(0, 1, (250, 2)) * BOX
        angle = rng.uniform(0, 2 * np.pi, 250)
        half = 0.5 * np.column_stack([np.cos(angle), np.sin(angle)])
        frames.append(
            np.mod(np.concatenate([centre + half, centre - half, rng.uniform(0, 1, (500, 2)) * BOX]), BOX)
        )
    out = analyse_frames(np.stack(frames), BOX, CUT)
    assert out["s_q"][0] == pytest.approx(1.5, abs=4 * out["s_q_err"][0])
    assert out["mass_peak_size"] == 2 and out["label"] == 0
