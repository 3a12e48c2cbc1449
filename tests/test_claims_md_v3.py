"""Claim (g) on state.nc replicas labelled by the v3 classifier (md.state.classify: marginal points
near the crossing), through the claims stage in three directions, and how T_cl treats a marginal
point (it reads the pre-peaks, never the labels)."""

import math
import re

import numpy as np
import pytest
import xarray as xr

from forcespace.claims.claim_md import clustering_temperatures
from forcespace.claims.verdict import ERROR_TOO_LARGE, NOT_REPRODUCED, NOT_RESOLVED, REPRODUCED
from forcespace.cli import main
from forcespace.io import write_dataset
from forcespace.md.dataset import SCALARS, build_state
from forcespace.md.state import DEFAULTS, classify

THRESHOLD = DEFAULTS["s_q_threshold"]
TEMPS = (0.05, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0)
DENSITIES = (0.1, 0.2, 0.4)
ERR = 0.05  # block error of every statistic: points within 2 x 0.05 of a threshold are marginal


def _state(phi, t_cl, seed):
    """One seed replica as md-state writes it (build_state over run records): per density the S(q)
    pre-peak, and the size ratio with it, fall linearly through their thresholds at t_cl[density],
    x = threshold + 2 (t_cl - T); each run labelled by md.state.classify from its statistics."""
    q = 0.125 + 0.25 * np.arange(12)
    runs = []
    for rho, tc in zip(DENSITIES, t_cl, strict=True):
        for t in TEMPS:
            peak = THRESHOLD + 2.0 * (tc - t)
            ratio = DEFAULTS["size_ratio_threshold"] + 2.0 * (tc - t)
            s_q = np.ones(len(q))
            s_q[1] = peak
            run = {name: 1.0 for name in SCALARS} | {f"{n}_err": 0.01 for n in SCALARS if n != "cutoff"}
            run |= {
                "s_q_peak": peak, "s_q_peak_err": ERR, "s_q_peak_q": q[1], "size_ratio": ratio,
                "size_ratio_err": ERR, "label": classify(ratio, ERR, peak, ERR, 0.0),
                "cutoff_rule": "fixed", "n": round(rho * 900), "n_frames": 11, "q": q, "s_q": s_q,
                "s_q_err": np.full(len(q), ERR), "p_w": np.ones(1), "p_w_err": np.zeros(1),
                "size_bin": np.ones(1), "density": rho, "temperature": t,
                "attrs": {"phi": phi, "sigma": 2.0, "eps_well": 1.0, "s": 1.0, "h0": 2.0, "A": 0.1,
                          "r_well": 1.12, "anneal_rate": 0.01, "seed": seed,
                          "potential_fit_status": "ok", "potential_fit_model": "lj_gauss"},
            }  # fmt: skip
            runs.append(run)
    return build_state(runs, dict(DEFAULTS), {"runs": []}, "synthetic md-state")


def _files(root, t_dst, t_cst, scatter, seeds=(1, 3, 5), rng_seed=7):
    """state.nc replicas of the 0.8 and 0.76 potentials at the workflow's paths: T_cl = the planted
    value + scatter x N(0, 1) per seed and density (the spread between replicas)."""
    rng = np.random.default_rng(rng_seed)
    paths = []
    for phi, t in ((0.8, t_dst), (0.76, t_cst)):
        for seed in seeds:
            ds = _state(phi, t + scatter * rng.standard_normal(len(DENSITIES)), seed)
            paths.append(write_dataset(ds, root / "md" / f"phi{phi:g}_sigma2" / f"seed{seed}" / "state.nc"))
    return paths


def _g1(paths, out):
    argv = ["claims", "--md-states", *map(str, paths), "--out", str(out / "claims.nc"),
            "--markdown", str(out / "claims.md")]  # fmt: skip
    assert main(argv) == 0
    with xr.open_dataset(out / "claims.nc") as ds:
        k = [str(p) for p in ds["part"].values].index("g1")
        return {name: ds[name].values[k].item() for name in ("value", "error", "verdict", "cause", "note")}


def test_replicas_carry_marginal_labels_next_to_the_crossing():
    """The synthetic replicas are what the v3 classifier writes: clustered below T_cl - 0.05,
    non-clustered above T_cl + 0.05, marginal between (within 2 errors of the thresholds)."""
    ds = _state(0.8, (0.6, 0.6, 0.6), seed=1)
    labels = ds["label"].values[0]
    t = np.asarray(TEMPS)
    assert list(labels[t < 0.55]) == [1] * int(np.sum(t < 0.55))
    assert list(labels[t > 0.65]) == [0] * int(np.sum(t > 0.65))
    ds = _state(0.8, (0.52, 0.52, 0.52), seed=1)  # 0.5 sits 0.04 below T_cl: pre-peak 0.08 above
    assert ds["label"].values[0, TEMPS.index(0.5)] == 3


def test_t_cl_reads_the_pre_peaks_not_the_labels():
    """A marginal point enters T_cl with its pre-peak like any other: relabelling every point
    marginal leaves T_cl unchanged, and T_cl is the planted crossing."""
    ds = _state(0.8, (0.52, 0.7, 1.1), seed=1)
    t_cl = clustering_temperatures(ds)
    assert [t_cl[rho] for rho in DENSITIES] == pytest.approx([0.52, 0.7, 1.1], abs=1e-9)
    relabelled = ds.copy(deep=True)
    relabelled["label"][:] = 3
    assert clustering_temperatures(relabelled) == t_cl


def test_claim_g_with_marginal_points_in_three_directions(tmp_path):
    """Through the claims stage, three seeds per potential, marginal points next to every crossing:
    planted T_cl 0.7 at 0.8 and 0.5 at 0.76 (seed scatter 0.02): g1 = 0.2 > 0.05, reproduced;
    null, T_cl 0.6 at both: not reproduced; noise, the planted shift (T_cl 1.2 and 1.0) in a seed
    scatter of 0.5: not resolved (error too large). The note counts the marginal labels."""
    g1 = _g1(_files(tmp_path / "planted", 0.7, 0.5, 0.02), tmp_path / "o1")
    assert g1["verdict"] == REPRODUCED and g1["value"] == pytest.approx(0.2, abs=0.03), g1
    assert "labels marginal" in g1["note"] and "T_cl reads the pre-peaks, not the labels" in g1["note"]
    assert re.search(r"phi=0\.8 sigma=2: [1-9][0-9]* of 99 labels marginal", g1["note"]), g1["note"]
    g1 = _g1(_files(tmp_path / "null", 0.6, 0.6, 0.02), tmp_path / "o2")
    assert g1["verdict"] == NOT_REPRODUCED and abs(g1["value"]) + 2 * g1["error"] < 0.05, g1
    g1 = _g1(_files(tmp_path / "noise", 1.2, 1.0, 0.5), tmp_path / "o3")
    assert (g1["verdict"], g1["cause"]) == (NOT_RESOLVED, ERROR_TOO_LARGE) and g1["error"] > 0.1, g1
    assert math.isfinite(g1["value"])
