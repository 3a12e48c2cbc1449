"""Classify force-space MD runs as clustered, non-clustered, marginal or percolated (state.nc, its
format `forcespace.md.dataset.build_state`).

Order parameters per run, averaged over its production frames with block-average errors
(docs/physics.md "Force-space MD"):

- single-linkage clusters at a stated cutoff r_c (periodic minimum image): the mass-weighted
  cluster-size distribution P_w on log2 bins [2^k, 2^(k+1)) (fraction of particles in clusters of
  that size), the weight-average size n_w = sum n^2 / N, the largest-cluster and monomer fractions,
  and whether a cluster wraps around the periodic box (spans it);
- the null model: the same statistics of uniform random (Poisson) points at the run's N, box and
  cutoff, computed on `null_frames` frames (seeded); an ideal gas has clusters at any cutoff (at
  rho 0.2, r_c 1.5 h* its P_w peaks at size 2), so only the excess over it means aggregation:
  size_ratio = n_w / n_w(null);
- S(q) = |sum_j exp(-i q.r_j)|^2 / N on the box's reciprocal lattice, averaged in shells of width
  q_bin up to q_max ("low q", below the contact peak near 2 pi / r_well); its largest value is the
  low-q pre-peak.

Label, each statistic against its threshold in units of its error (`n_sigmas`): clustered when both
size_ratio > `size_ratio_threshold` and the pre-peak > `s_q_threshold` by more than n_sigmas
errors; non-clustered when either lies below its threshold by more than n_sigmas errors; marginal
otherwise (the run does not decide: a longer run or another seed could go either way). Percolated:
clustered, and a cluster spans the box in more than `spanning_threshold` of the frames. Both
thresholds are 2: independently placed clusters of weight-average size n_w have S(q -> 0) = n_w, so
2 is a gas of dimers, the smallest aggregate; and the homogeneous fluids of the default run (T* = 1)
reach size_ratio 1.1-1.45 and S(q) 1.04-1.24 (docs/physics.md). Where the null's clusters span the
box (uniform random points above continuum percolation, rho pi r_c^2 > 4.5) cluster sizes cannot
tell aggregation from randomness and S(q) decides alone; so a dense homogeneous fluid whose clusters
span the box trivially stays non-clustered.

r_c is `first_minimum` (first minimum of the run's g(r) after its main peak; if g has none below
the potential's cutoff, the bump centre h0 when the fit has a bump beyond the well, else 1.5 s,
the LJ liquid's first minimum), `bump_centre` (h0), or a number (h*).
"""

from __future__ import annotations

import functools
import json

import numpy as np
from numba import njit
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components
from scipy.spatial import cKDTree

from forcespace.errors import ContractError
from forcespace.md.dataset import LABELS, build_state, read_boundary, read_run
from forcespace.md.trajectory import block_average

DEFAULTS = {
    "cutoff": "first_minimum",
    "size_ratio_threshold": 2.0,
    "s_q_threshold": 2.0,
    "n_sigmas": 2.0,
    "null_frames": 20,
    "null_seed": 1,
    "q_max": 3.0,
    "q_bin": 0.25,
    "spanning_threshold": 0.5,
    "n_blocks": 5,
}


def _wrap(position, box):
    pos = np.mod(np.asarray(position, dtype=float), box)
    return np.where(pos >= box, 0.0, pos)  # mod can round up to exactly box


def clusters(position, box, cutoff: float):
    """Single-linkage clusters at distance `cutoff` in a periodic rectangular box.

    Returns (labels[n], sizes[n_clusters], wraps[n_clusters]): wraps is True when the cluster
    connects to its own periodic image (it spans the box in x or y).

    position (n, 2), box (2,) and cutoff in h*; labels (n,), sizes and wraps (n_clusters,).
    """
    box = np.asarray(box, dtype=float)
    if not 0 < cutoff < box.min() / 2:
        raise ValueError(f"cluster cutoff {cutoff} must lie in (0, box/2 = {box.min() / 2})")
    pos = _wrap(position, box)
    n = len(pos)
    pairs = cKDTree(pos, boxsize=box).query_pairs(cutoff, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    graph = coo_matrix((np.ones(len(i)), (i, j)), shape=(n, n)).tocsr()
    n_comp, labels = connected_components(graph, directed=False)
    sizes = np.bincount(labels, minlength=n_comp)
    # image shift of each bond: minimum image d = dx + L*shift, shift in {-1, 0, 1}
    dx = pos[j] - pos[i]
    shift = -np.round(dx / box).astype(int)
    # unwrap along a BFS forest: k[node] = k[pred] + shift(pred -> node); a bond whose shift
    # disagrees with k[j] - k[i] closes a loop around the torus
    root = n
    reps = np.unique(labels, return_index=True)[1]
    rows = np.concatenate([i, np.full(len(reps), root)])
    cols = np.concatenate([j, reps])
    forest = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(n + 1, n + 1)).tocsr()
    order, pred = breadth_first_order(forest, root, directed=False, return_predecessors=True)
    k = np.zeros((n + 1, 2), dtype=int)
    if len(i):
        # shift of the tree edge pred -> node, from either orientation of the bond
        key = np.concatenate([i * (n + 1) + j, j * (n + 1) + i])
        val = np.concatenate([shift, -shift])
        sort = np.argsort(key)
        key, val = key[sort], val[sort]
        nodes = order[1:]
        p = pred[nodes]
        tree = p != root
        loc = np.searchsorted(key, p[tree] * (n + 1) + nodes[tree])
        k[nodes[tree]] = val[loc]
        # sum the shifts along each path to the root by pointer jumping (log of the tree depth)
        ptr = np.full(n + 1, root)
        ptr[nodes] = p
        while np.any(ptr != root):
            k, ptr = k + k[ptr], ptr[ptr]
    mismatch = np.any(k[j] - k[i] != shift, axis=1) if len(i) else np.zeros(0, dtype=bool)
    wraps = np.zeros(n_comp, dtype=bool)
    wraps[np.unique(labels[i[mismatch]])] = True
    return labels, sizes, wraps


def size_bins(n: int) -> np.ndarray:
    """Lower edges 1, 2, 4, ... of the log2 size bins covering sizes 1..n.

    Sizes are particle counts (dimensionless); returns (K,) ints, K = floor(log2 n) + 1.
    """
    return 2 ** np.arange(int(np.floor(np.log2(max(n, 1)))) + 1)


def mass_weighted_distribution(sizes, n: int) -> np.ndarray:
    """Fraction of the n particles in clusters of each log2 size bin.

    sizes (n_clusters,) particle counts; returns (K,) fractions on `size_bins(n)`, dimensionless.
    """
    edges = size_bins(n)
    k = np.floor(np.log2(sizes)).astype(int)
    return np.bincount(k, weights=sizes, minlength=len(edges))[: len(edges)] / n


@njit(cache=True)
def _density_modes(pos, kx, ky, box):
    """rho_k = sum_j exp(-i q_k . r_j) at the lattice vectors q_k = 2 pi (kx_k / Lx, ky_k / Ly), one
    particle at a time: a single thread whatever BLAS would spawn (its threads spin on a busy core)."""
    mx, my = kx.max(), np.abs(ky).max()
    ex, ey = np.empty(mx + 1, np.complex128), np.empty(2 * my + 1, np.complex128)
    rho = np.zeros(len(kx), np.complex128)
    for j in range(pos.shape[0]):
        # exp(-i m q1 x) as powers of exp(-i q1 x): rounding grows as m eps, 1e-14 at q_max
        wx, wy = np.exp(-2j * np.pi * pos[j, 0] / box[0]), np.exp(-2j * np.pi * pos[j, 1] / box[1])
        ex[0], ey[my] = 1.0, 1.0
        for m in range(1, mx + 1):
            ex[m] = ex[m - 1] * wx
        for m in range(1, my + 1):
            ey[my + m] = ey[my + m - 1] * wy
            ey[my - m] = ey[my - m + 1] / wy
        for k in range(len(kx)):
            rho[k] += ex[kx[k]] * ey[ky[k] + my]
    return rho


def structure_factor(position, box, q_max: float, q_bin: float):
    """Shell-averaged S(q) for |q| <= q_max on the reciprocal lattice of a rectangular box.

    Returns (q_centres, S, n_vectors) for shells [m q_bin, (m + 1) q_bin); shells without a
    lattice vector are NaN. Only half of q space is used (S(q) = S(-q)).

    position (n, 2) and box (2,) in h*, q_max and q_bin in 1/h*; q_centres (shell,) in 1/h*, S (shell,)
    dimensionless, n_vectors (shell,) ints.
    """
    box = np.asarray(box, dtype=float)
    pos = np.asarray(position, dtype=float)
    n = len(pos)
    mx, my = (int(np.floor(q_max * L / (2 * np.pi))) for L in box)
    kx, ky = (a.ravel() for a in np.meshgrid(np.arange(0, mx + 1), np.arange(-my, my + 1), indexing="ij"))
    q = np.hypot(2 * np.pi * kx / box[0], 2 * np.pi * ky / box[1])
    keep = ((kx > 0) | ((kx == 0) & (ky > 0))) & (q <= q_max)
    s = np.abs(_density_modes(pos, kx[keep], ky[keep], box)) ** 2 / n
    n_shells = int(np.ceil(q_max / q_bin))
    shell = np.minimum((q[keep] / q_bin).astype(int), n_shells - 1)
    counts = np.bincount(shell, minlength=n_shells)
    with np.errstate(invalid="ignore"):
        s_shell = np.bincount(shell, weights=s, minlength=n_shells) / counts
    return (np.arange(n_shells) + 0.5) * q_bin, s_shell, counts


def pair_correlation(frames, box, r_max: float, dr: float = 0.05):
    """g(r) averaged over frames, radii in [0, r_max) with bins of width dr (periodic box).

    frames (frame, n, 2) and box (2,) in h*, r_max and dr in h*; returns r (bin,) in h* and g (bin,),
    dimensionless.
    """
    box = np.asarray(box, dtype=float)
    edges = np.arange(0.0, r_max + dr / 2, dr)
    hist = np.zeros(len(edges) - 1)
    for pos in frames:
        pos = _wrap(pos, box)
        tree = cKDTree(pos, boxsize=box)
        d = tree.sparse_distance_matrix(tree, r_max, output_type="ndarray")["v"]
        hist += np.histogram(d[d > 0], bins=edges)[0]
    n = frames.shape[1]
    ideal = len(frames) * n * (n - 1) / np.prod(box) * np.pi * (edges[1:] ** 2 - edges[:-1] ** 2)
    return 0.5 * (edges[1:] + edges[:-1]), hist / ideal


def first_minimum(r, g, window: int = 5):
    """First local minimum of g (running mean over `window` bins) after its global maximum, or None.

    r (bin,) in h*, g (bin,) dimensionless; returns r in h*.
    """
    gs = np.convolve(g, np.ones(window) / window, mode="same")
    p = int(np.argmax(gs))
    for k in range(p + 1, len(gs) - window):
        if gs[k] < gs[k - 1] and gs[k] <= gs[k + 1] and gs[k] < gs[p]:
            return float(r[k])
    return None


def choose_cutoff(spec, frames, box, attrs: dict) -> tuple[float, str]:
    """Cluster cutoff (h*) and the rule that gave it (see the module docstring).

    frames (frame, n, 2) and box (2,) in h*; `attrs` of the run: s, h0, r_well and cutoff in h*, A in units of
    V*.
    """
    s, h0, a, r_well, r_cut = (float(attrs[k]) for k in ("s", "h0", "A", "r_well", "cutoff"))
    has_bump = a > 0 and h0 > r_well
    if isinstance(spec, (int, float)) or _is_number(spec):
        return float(spec), "fixed"
    if spec == "bump_centre":
        if not has_bump:
            raise ValueError(
                f"cluster cutoff 'bump_centre': the fit has no bump beyond the well (A={a}, h0={h0})"
            )
        return h0, "bump_centre"
    if spec != "first_minimum":
        raise ValueError(f"cluster cutoff must be 'first_minimum', 'bump_centre' or a number, got {spec!r}")
    r, g = pair_correlation(frames, box, r_cut)
    r_min = first_minimum(r[r > 0.8 * s], g[r > 0.8 * s])
    if r_min is not None:
        return r_min, "first_minimum"
    return (h0, "bump_centre") if has_bump else (1.5 * s, "1.5s")


def _is_number(x) -> bool:
    try:
        float(x)
    except (TypeError, ValueError):
        return False
    return True


def poisson_null(n: int, box, cutoff: float, n_frames: int, seed: int) -> dict:
    """Cluster statistics of n uniform random points in the box at the same cutoff (the null model
    of the size condition): mean and standard error over n_frames independent frames. Seeded, so
    the runs of one N, box and cutoff share it (computed once per process).

    box (2,) and cutoff in h*; the statistics (weight-average size, monomer and spanning fractions) are
    dimensionless.
    """
    if n_frames < 2:
        raise ValueError(f"null_frames must be at least 2 for an error of the null, got {n_frames}")
    return dict(_poisson_null(int(n), tuple(float(x) for x in box), float(cutoff), int(n_frames), int(seed)))


@functools.lru_cache(maxsize=256)
def _poisson_null(n: int, box: tuple, cutoff: float, n_frames: int, seed: int) -> dict:
    box = np.asarray(box, dtype=float)
    rng = np.random.default_rng(seed)
    n_w, monomer, spans = [], [], []
    for _ in range(n_frames):
        _, sizes, wraps = clusters(rng.uniform(0.0, 1.0, (n, 2)) * box, box, cutoff)
        n_w.append(np.sum(sizes.astype(float) ** 2) / n)
        monomer.append(np.sum(sizes == 1) / n)
        spans.append(float(wraps.any()))
    out = {}
    for name, values in (("weight_average_size", n_w), ("monomer_fraction", monomer),
                         ("spanning_fraction", spans)):  # fmt: skip
        out[f"null_{name}"] = float(np.mean(values))
        out[f"null_{name}_err"] = float(np.std(values, ddof=1) / np.sqrt(n_frames))
    return out


def classify(
    size_ratio, size_ratio_err, s_q_peak, s_q_peak_err, spanning_fraction, null_spans=False, settings=None
) -> int:
    """Label of one run from its two statistics with their errors (see the module docstring).

    `null_spans`: the null model's clusters span the box at this cutoff (uniform random points above
    continuum percolation, rho pi r_c^2 > 4.5); cluster sizes then cannot tell aggregation from
    randomness, and S(q) decides alone.

    Scalars, dimensionless (one entry each of state.nc's (density, temperature) variables: docs/contracts.md
    "state.nc"); returns the label (int).
    """
    cfg = {**DEFAULTS, **(settings or {})}
    k = cfg["n_sigmas"]
    tests = [(s_q_peak, s_q_peak_err, cfg["s_q_threshold"])]
    if not null_spans:
        tests.append((size_ratio, size_ratio_err, cfg["size_ratio_threshold"]))
    # an infinite error (one frame) decides nothing; a NaN statistic neither
    above = [x - thr > k * err for x, err, thr in tests]
    below = [thr - x > k * err for x, err, thr in tests]
    if any(below):
        return 0
    if not all(above):
        return 3
    return 2 if spanning_fraction > cfg["spanning_threshold"] else 1


def analyse_frames(frames, box, cutoff: float, settings: dict | None = None) -> dict:
    """Order parameters of a set of frames (positions [frame, particle, xy]), the null model's
    statistics at the same N, box and cutoff, and the label.

    frames (frame, particle, xy) and box (2,) in h*, cutoff in h*; returns q (shell,) in 1/h*, s_q and p_w
    with errors on (shell,) and (size_bin,), dimensionless, and scalars (docs/contracts.md "state.nc").
    """
    cfg = {**DEFAULTS, **(settings or {})}
    frames = np.asarray(frames, dtype=float)
    n = frames.shape[1]
    per_frame = {k: [] for k in ("p_w", "s_q", "n_w", "largest", "monomer", "spans")}
    for pos in frames:
        _, sizes, wraps = clusters(pos, box, cutoff)
        per_frame["p_w"].append(mass_weighted_distribution(sizes, n))
        per_frame["n_w"].append(np.sum(sizes.astype(float) ** 2) / n)
        per_frame["largest"].append(sizes.max() / n)
        per_frame["monomer"].append(np.sum(sizes == 1) / n)
        per_frame["spans"].append(float(wraps.any()))
        q, s_q, counts = structure_factor(pos, box, cfg["q_max"], cfg["q_bin"])
        per_frame["s_q"].append(s_q)
    nb = cfg["n_blocks"]

    def avg(values):
        values = np.asarray(values)
        if values.ndim == 1:
            return block_average(values, nb)
        pairs = [block_average(values[:, m], nb) for m in range(values.shape[1])]
        return np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])

    out = {"cutoff": cutoff, "n_frames": len(frames), "q": q, "q_vectors": counts, "size_bin": size_bins(n)}
    out["p_w"], out["p_w_err"] = avg(per_frame["p_w"])
    valid = counts > 0
    s_mean, s_err = avg(np.asarray(per_frame["s_q"])[:, valid])
    out["s_q"], out["s_q_err"] = np.full(len(q), np.nan), np.full(len(q), np.nan)
    out["s_q"][valid], out["s_q_err"][valid] = s_mean, s_err
    for key, name in (("n_w", "weight_average_size"), ("largest", "largest_fraction"),
                      ("monomer", "monomer_fraction"), ("spans", "spanning_fraction")):  # fmt: skip
        out[name], out[f"{name}_err"] = avg(per_frame[key])
    peak = int(np.argmax(out["p_w"]))
    out["mass_peak_size"] = float(out["size_bin"][peak])
    out["mass_peak_fraction"], out["mass_peak_fraction_err"] = (
        float(out["p_w"][peak]),
        float(out["p_w_err"][peak]),
    )
    m = int(np.nanargmax(out["s_q"]))
    out["s_q_peak"], out["s_q_peak_err"], out["s_q_peak_q"] = out["s_q"][m], out["s_q_err"][m], float(q[m])
    out.update(poisson_null(n, box, cutoff, int(cfg["null_frames"]), int(cfg["null_seed"])))
    null, null_err = out["null_weight_average_size"], out["null_weight_average_size_err"]
    n_w, n_w_err = out["weight_average_size"], out["weight_average_size_err"]
    ratio = n_w / null
    out["size_ratio"], out["size_ratio_err"] = ratio, ratio * float(np.hypot(n_w_err / n_w, null_err / null))
    null_spans = out["null_spanning_fraction"] > cfg["spanning_threshold"]
    out["label"] = classify(ratio, out["size_ratio_err"], out["s_q_peak"], out["s_q_peak_err"],
                            out["spanning_fraction"], null_spans, cfg)  # fmt: skip
    return out


def analyse_run(path, settings: dict | None = None) -> dict:
    """Order parameters and label of one run's netCDF file (all its production frames).

    The statistics of `analyse_frames` (docs/contracts.md "state.nc").
    """
    cfg = {**DEFAULTS, **(settings or {})}
    ds = read_run(path)
    frames, box = ds["position"].values, ds["box"].values
    try:
        cutoff, rule = choose_cutoff(cfg["cutoff"], frames, box, ds.attrs)
        out = analyse_frames(frames, box, cutoff, cfg)
    except ValueError as err:
        raise ContractError(path, "position", str(err)) from err
    out.update(cutoff_rule=rule, n=int(ds.attrs["N"]), density=float(ds.attrs["density"]),
               temperature=float(ds.attrs["temperature"]), attrs=dict(ds.attrs))  # fmt: skip
    return out


def classify_runs(runs_paths, slow_paths, settings, parameters, history, log=print, boundaries=()):
    """state.nc of one potential: every run (and slow-anneal check run) analysed and labelled, one
    line per run to `log`. `boundaries`: the md-bisect boundary files whose runs these are (the grid
    then has holes, build_state).

    Variables, dimensions and units: docs/contracts.md "state.nc".
    """
    runs = [analyse_run(path, settings) for path in runs_paths]
    for r in runs:
        r["settled"] = int(r["attrs"].get("settled", 1))
    for path, r in zip(runs_paths, runs, strict=True):
        log(
            f"md-state: {path}: rho={r['density']:g} T={r['temperature']:g} cutoff={r['cutoff']:.3g} "
            f"({r['cutoff_rule']}) S_peak={r['s_q_peak']:.3g}+-{r['s_q_peak_err']:.2g} "
            f"n_w={r['weight_average_size']:.3g} null={r['null_weight_average_size']:.3g} "
            f"ratio={r['size_ratio']:.3g}+-{r['size_ratio_err']:.2g} spanning={r['spanning_fraction']:.2f} "
            f"-> {LABELS[r['label']]}"
        )
    slow = [analyse_run(path, settings) for path in slow_paths]
    for path, r in zip(slow_paths, slow, strict=True):
        peak = f"S_peak={r['s_q_peak']:.3g}+-{r['s_q_peak_err']:.2g} ratio={r['size_ratio']:.3g}"
        log(f"md-state: slow anneal {path}: {peak} -> {LABELS[r['label']]}")
    bounds = []
    for path in boundaries:
        b = read_boundary(path)
        bounds.append({k: b.attrs[k] for k in ("density", "t_cl", "t_lo", "t_hi")})
        bounds[-1]["coarse"] = json.loads(b.attrs["parameters"]).get("coarse", [])
    return build_state(runs, settings, parameters, history, slow, holes=bool(boundaries), boundaries=bounds)
