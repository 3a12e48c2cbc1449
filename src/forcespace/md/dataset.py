"""The md stage's files, contracts in docs/contracts.md: a run's netCDF file
(`build_run_dataset`, `read_run`), a bisection's boundary.nc (`build_boundary_dataset`,
`read_boundary`, `bisect_runs`) and state.nc (`build_state`, `read_md_state`). The labels' meaning
is `LABELS`; how a run is labelled is `forcespace.md.state`, how a run's file is made from the
LAMMPS dump and log `forcespace.md.trajectory`, the bisection `forcespace.md.adaptive`.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import xarray as xr

from forcespace.errors import ContractError
from forcespace.io import global_attrs, open_dataset, require_dims
from forcespace.units import HEIGHT_UNIT

LABELS = {0: "non_clustered", 1: "clustered", 2: "percolated", 3: "marginal"}

# --------------------------------------------------------------------------- a run's file


def build_run_dataset(dump, stage, thermo, averages, frame_time, meta, variables, n, t_star, seed, history):
    """A run's netCDF dataset (docs/contracts.md "MD runs"): the dump's frames
    (`md.trajectory.read_dump`), the log's stage per sample, the thermo series and production
    averages `md.trajectory.convert` made from the log, the in.lmp parameters `meta` and the log's
    LAMMPS `variables`.

    Its variables: position (frame, particle, xy) and box (xy,) in h*, frame_time (frame,) in tau, the thermo
    series (sample,) in eps_well and tau.
    """
    area = float(np.prod(dump["box"]))
    eps, tau = float(meta["eps_well"]), float(meta["tau"])
    ds = xr.Dataset(
        {
            "position": (("frame", "particle", "xy"), dump["position"], {"units": HEIGHT_UNIT}),
            "frame_step": ("frame", dump["step"], {"units": "1"}),
            "frame_time": ("frame", frame_time, {"units": "tau", "long_name": "time since production start"}),
            "box": ("xy", dump["box"], {"units": HEIGHT_UNIT}),
            "stage": ("sample", stage, {"units": "1", "flag_values": np.array([-1, 0, 1]),
                                                   "flag_meanings": "minimize anneal production"}),
            **thermo,
            **averages,
        },
        attrs=global_attrs(
            "force-space NVT MD run (LAMMPS)",
            {**meta, "n": n, "temperature": t_star, "seed": seed, "variables": variables},
            seed,
            history,
        ),
    )  # fmt: skip
    ds.attrs.update(
        {"phi": meta["phi"] if meta["phi"] is not None else np.nan,
         "sigma": meta["sigma"] if meta["sigma"] is not None else np.nan,
         "N": n, "density": n / area, "temperature": t_star, "eps_well": eps, "tau": tau,
         "anneal_rate": meta["anneal_rate"],
         "r_well": meta["r_well"], "cutoff": meta["cutoff"], "h0": meta["fit_parameters"]["h0"],
         "A": meta["fit_parameters"]["A"], "s": meta["fit_parameters"]["s"],
         "potential_fit_status": meta.get("potential_fit_status", "ok"),
         "potential_fit_model": meta.get("potential_fit_model", "lj_gauss")}
    )  # fmt: skip
    return ds


def read_run(path) -> xr.Dataset:
    """Open a run's netCDF file, checking positions, box and the attributes the classifier needs.

    position (frame, particle, xy) and box (xy,) in h*, thermo on (sample,) in eps_well and tau
    (docs/contracts.md "MD runs").
    """
    ds = open_dataset(
        path,
        required={"position": ("frame", "particle", "xy"), "box": ("xy",)},
        attrs=("N", "density", "temperature", "cutoff", "s", "h0", "A", "r_well"),
    )
    if ds.sizes["frame"] < 1:
        raise ContractError(path, "position", "has no frames")
    return ds


# --------------------------------------------------------------------------- boundary.nc


def build_boundary_dataset(runs, slow, order, cpu, found, t_cl, *, n, seed, threshold, threads, wall_seconds,
                           meta, parameters, history) -> xr.Dataset:  # fmt: skip
    """boundary.nc of a bisection (`forcespace.md.adaptive.run_bisect`). `runs` and `slow`:
    {T: (S(q) pre-peak analysis, settle record)} of the runs and the slow-anneal reruns; `order`:
    the temperatures in the order they were run; `cpu`: (process, T, CPU s) per LAMMPS process;
    `found`: the final bracket (t_lo, t_hi) or None, `t_cl` inside it; `meta`: in.lmp's
    parameters; `parameters`: the coarse temperatures and md.bisect.

    Its variables (docs/contracts.md "MD bisection: boundary.nc"): S(q) pre-peaks (temperature,),
    dimensionless, the temperatures in eps_well; CPU seconds on (lammps_process,).
    """
    coarse = parameters["coarse"]
    temps = sorted(runs)
    ds = xr.Dataset(
        {
            "s_q_peak": ("temperature", [runs[t][0]["s_q_peak"] for t in temps], {"units": "1"}),
            "s_q_peak_err": ("temperature", [runs[t][0]["s_q_peak_err"] for t in temps], {"units": "1"}),
            "settled": ("temperature", np.array([runs[t][1]["settled"] for t in temps], dtype=np.int8),
                        {"units": "1", "long_name": "production settled by its cap (1) or not (0)"}),
            "refined": ("temperature", np.array([t not in coarse for t in temps], dtype=np.int8),
                        {"units": "1"}),
            "run_order": ("temperature", np.array([order.index(t) for t in temps]), {"units": "1"}),
            "cpu_seconds": ("lammps_process", [c for _, _, c in cpu], {"units": "s"}),
            "process": ("lammps_process", [w for w, _, _ in cpu], {"units": "1"}),
            "process_temperature": ("lammps_process", [t for _, t, _ in cpu], {"units": "eps_well"}),
        },
        coords={"temperature": ("temperature", temps, {"units": "eps_well"})},
        attrs=global_attrs(
            "force-space MD: T_cl by bisection on a shared anneal", parameters, seed, history,
        ),
    )  # fmt: skip
    ds.attrs.update(
        N=n, density=n / float(np.prod(meta["box"])), seed=seed, t_cl=t_cl,
        t_lo=found[0] if found else math.nan, t_hi=found[1] if found else math.nan,
        s_q_threshold=threshold, runs=json.dumps([f"T{t:g}.nc" for t in temps]),
        slow_anneal_runs=json.dumps([f"T{t:g}_slow_anneal.nc" for t in sorted(slow)]),
        cpu_seconds_total=float(sum(c for _, _, c in cpu)), wall_seconds=wall_seconds,
        boundary=("bracketed" if found else "no crossing inside the coarse grid"),
        anneal_check=", ".join(
            f"T={t:g}: S(q) pre-peak {runs[t][0]['s_q_peak']:.3g} -> {slow[t][0]['s_q_peak']:.3g}"
            for t in sorted(slow)) or "-",
        lammps_threads=threads, lammps_cutoff=meta["cutoff"], lammps_timestep=meta["timestep"],
        lammps_skin=meta["skin"], lammps_table_points=meta["table_points"],
    )  # fmt: skip
    return ds


def read_boundary(path) -> xr.Dataset:
    """A bisection's boundary.nc (`md.adaptive.run_bisect`): T_cl and its bracket, the run files.

    Its variables (docs/contracts.md "MD bisection: boundary.nc"): S(q) pre-peaks (temperature,),
    dimensionless, the temperatures in eps_well; CPU seconds on (lammps_process,).
    """
    return open_dataset(path, attrs=("runs", "slow_anneal_runs", "t_cl"))


def bisect_runs(boundary) -> tuple[list[Path], list[Path]]:
    """The run files and slow-anneal run files of a boundary file (beside it).

    The runs and slow_anneal_runs attributes of a boundary.nc (docs/contracts.md "MD bisection: boundary.nc"),
    whose variables are on (temperature,) in eps_well.
    """
    ds = read_boundary(boundary)
    runs, slow = json.loads(ds.attrs["runs"]), json.loads(ds.attrs["slow_anneal_runs"])
    here = Path(boundary).parent
    return [here / r for r in runs], [here / r for r in slow]


# --------------------------------------------------------------------------- state.nc


SCALARS = {
    "cutoff": (HEIGHT_UNIT, "single-linkage cluster cutoff"),
    "mass_peak_size": ("1", "lower edge of the log2 size bin where P_w peaks"),
    "mass_peak_fraction": ("1", "P_w at its peak"),
    "weight_average_size": ("1", "weight-average cluster size sum n^2 / N"),
    "largest_fraction": ("1", "fraction of particles in the largest cluster"),
    "monomer_fraction": ("1", "fraction of particles without a neighbour within the cutoff"),
    "spanning_fraction": ("1", "fraction of frames with a box-spanning (wrapping) cluster"),
    "null_weight_average_size": ("1", "weight-average cluster size of uniform random points (null model)"),
    "null_monomer_fraction": ("1", "monomer fraction of uniform random points (null model)"),
    "null_spanning_fraction": ("1", "fraction of null-model frames with a box-spanning cluster"),
    "size_ratio": ("1", "weight-average cluster size over the null model's"),
    "s_q_peak": ("1", "largest shell-averaged S(q) for q <= q_max (low-q pre-peak)"),
    "s_q_peak_q": ("1/h*", "q of the low-q pre-peak"),
}


#: label of a state point not run, or of a run not settled by its cap (md.adaptive): never labelled
NOT_LABELLED = -1
#: settings of the LAMMPS runs recorded in state.nc (attributes md_*), from the runs' parameters
LAMMPS_SETTINGS = ("cutoff", "cutoff_rule", "timestep", "skin", "table_points", "table_energy_error",
                   "anneal_rate", "dump_interval", "tdamp")  # fmt: skip


def _unlabelled(template: dict, density: float, temperature: float) -> dict:
    """A state point without a label: every statistic NaN, label NOT_LABELLED."""
    out = {k: (np.full(np.shape(v), np.nan) if isinstance(v, (float, np.floating, np.ndarray)) else v)
           for k, v in template.items()}  # fmt: skip
    out.update(density=density, temperature=temperature, label=NOT_LABELLED, cutoff_rule="", n=0,
               n_frames=0, settled=NOT_LABELLED)  # fmt: skip
    out["q"], out["size_bin"] = template["q"], template["size_bin"]
    return out


def build_state(
    runs: list[dict],
    settings: dict,
    parameters: dict,
    history: str,
    slow_runs: list[dict] = (),
    holes: bool = False,
    boundaries: list[dict] = (),
) -> xr.Dataset:
    """The (density, temperature) grid of order parameters and labels of one potential.

    `slow_runs` are reruns of some grid points with a slower anneal: their labels go into
    `label_slow_anneal` (-1 where there is none), the count that agree into attribute
    `anneal_check`. A state.nc is one seed replica: every run (and rerun) must share one `seed`,
    its attribute `seed`. `holes`: the runs of a bisection (md.adaptive), each density at its own
    temperatures; the grid is their union and a point not run is NOT_LABELLED with NaN statistics.
    A run whose production did not settle by its cap (attribute `settled` 0) is never labelled
    either: its statistics stay (s_q_peak in `s_q_peak_at_cap`), its label and s_q_peak do not
    (claim (g) reads the pre-peaks). `boundaries`: the bisections' brackets and T_cl per density.

    Variables, dimensions and units: docs/contracts.md "state.nc".
    """
    densities = sorted({r["density"] for r in runs})
    temps = sorted({r["temperature"] for r in runs})
    grid = {(r["density"], r["temperature"]): r for r in runs}
    missing = [(d, t) for d in densities for t in temps if (d, t) not in grid]
    if len(grid) != len(runs) or (missing and not holes):
        raise ValueError(
            f"md-state: runs must form a full, unique density x temperature grid; missing {missing}"
        )
    for d, t in missing:
        grid[d, t] = _unlabelled(runs[0], d, t)
    at_cap = {}
    for key, r in list(grid.items()):
        settled = int(r.get("settled", r["attrs"].get("settled", 1) if "attrs" in r else 1))
        if settled == 0:
            at_cap[key] = r["s_q_peak"]
            grid[key] = {**r, "label": NOT_LABELLED, "s_q_peak": np.nan, "s_q_peak_err": np.nan}
        grid[key]["settled"] = settled
    seeds = sorted({int(r["attrs"].get("seed", -1)) for r in [*runs, *slow_runs]})
    if len(seeds) > 1:
        raise ValueError(f"md-state: the runs of one state.nc are one seed replica, got seeds {seeds}")
    first = runs[0]
    if any(len(r["q"]) != len(first["q"]) for r in runs):
        raise ValueError("md-state: runs of one potential must share the box and the S(q) shells")
    size_len = max(len(r["size_bin"]) for r in runs)
    shape = (len(densities), len(temps))
    data = {}
    for name, (units, long_name) in SCALARS.items():
        arr = np.array([[grid[d, t][name] for t in temps] for d in densities], dtype=float)
        data[name] = (("density", "temperature"), arr, {"units": units, "long_name": long_name})
        if f"{name}_err" in first:
            err = np.array([[grid[d, t][f"{name}_err"] for t in temps] for d in densities], dtype=float)
            data[f"{name}_err"] = (
                ("density", "temperature"),
                err,
                {"units": units, "long_name": "standard error"},
            )
    label = np.array([[grid[d, t]["label"] for t in temps] for d in densities], dtype=np.int8)
    data["label"] = (("density", "temperature"), label,
                     {"units": "1", "flag_values": np.array([NOT_LABELLED, *LABELS], dtype=np.int8),
                      "flag_meanings": "not_labelled " + " ".join(LABELS.values())})  # fmt: skip
    settled = np.array([[grid[d, t]["settled"] for t in temps] for d in densities], dtype=np.int8)
    data["settled"] = (("density", "temperature"), settled,
                       {"units": "1", "flag_values": np.array([-1, 0, 1], dtype=np.int8),
                        "flag_meanings": "not_run not_settled_at_its_cap settled"})  # fmt: skip
    cap = np.array([[at_cap.get((d, t), np.nan) for t in temps] for d in densities])
    at_cap_attrs = {"units": "1", "long_name": "S(q) pre-peak of a run not settled by its cap"}
    data["s_q_peak_at_cap"] = (("density", "temperature"), cap, at_cap_attrs)
    if boundaries:
        by_rho = {round(float(b["density"]), 9): b for b in boundaries}
        for name in ("t_cl", "t_lo", "t_hi"):
            values = [float(by_rho.get(round(float(d), 9), {}).get(name, np.nan)) for d in densities]
            long_name = f"bisection's {name} (md-bisect boundary file)"
            data[f"bisect_{name}"] = ("density", values, {"units": "eps_well", "long_name": long_name})
    slow = np.full(shape, -1, dtype=np.int8)
    slow_peak, slow_peak_err = np.full(shape, np.nan), np.full(shape, np.nan)
    factors = set()
    for r in slow_runs:
        key = (r["density"], r["temperature"])
        if key not in grid:
            raise ValueError(f"md-state: slow-anneal run at density {key[0]:g}, T {key[1]:g} is off the grid")
        a, b = densities.index(key[0]), temps.index(key[1])
        slow[a, b], slow_peak[a, b], slow_peak_err[a, b] = r["label"], r["s_q_peak"], r["s_q_peak_err"]
        factors.add(round(float(r["attrs"]["anneal_rate"]) / float(grid[key]["attrs"]["anneal_rate"]), 12))
    flags = {"units": "1", "flag_values": np.array([-1, *LABELS], dtype=np.int8),
             "flag_meanings": "not_run " + " ".join(LABELS.values()),
             "long_name": "label of the rerun with a slower anneal"}  # fmt: skip
    data["label_slow_anneal"] = (("density", "temperature"), slow, flags)
    data["s_q_peak_slow_anneal"] = (("density", "temperature"), slow_peak, {"units": "1"})
    data["s_q_peak_slow_anneal_err"] = (("density", "temperature"), slow_peak_err, {"units": "1"})
    rules = np.array([[grid[d, t]["cutoff_rule"] for t in temps] for d in densities], dtype=str)
    data["cutoff_rule"] = (("density", "temperature"), rules, {"units": "1"})
    for name in ("n", "n_frames"):
        arr = np.array([[grid[d, t][name] for t in temps] for d in densities], dtype=np.int64)
        data[name] = (("density", "temperature"), arr, {"units": "1"})

    def stack(key, length):
        out = np.full((*shape, length), np.nan)
        for a, d in enumerate(densities):
            for b, t in enumerate(temps):
                v = grid[d, t][key]
                out[a, b, : len(v)] = v
        return out

    sq_dims, pw_dims = ("density", "temperature", "q"), ("density", "temperature", "size_bin")
    data["s_q"] = (sq_dims, stack("s_q", len(first["q"])), {"units": "1", "long_name": "shell-averaged S(q)"})
    data["s_q_err"] = (sq_dims, stack("s_q_err", len(first["q"])), {"units": "1"})
    data["mass_weighted_distribution"] = (
        pw_dims,
        stack("p_w", size_len),
        {"units": "1", "long_name": "fraction of particles per log2 size bin"},
    )
    data["mass_weighted_distribution_err"] = (pw_dims, stack("p_w_err", size_len), {"units": "1"})
    attrs = first["attrs"]
    ds = xr.Dataset(
        data,
        coords={
            "density": ("density", densities, {"units": "1/h*^2", "long_name": "number density N / (Lx Ly)"}),
            "temperature": ("temperature", temps, {"units": "eps_well", "long_name": "target T*"}),
            "q": ("q", first["q"], {"units": "1/h*", "long_name": "shell centre"}),
            "size_bin": ("size_bin", 2 ** np.arange(size_len), {"units": "1", "long_name": "log2 bin edge"}),
        },
        attrs=global_attrs("force-space MD state diagram", parameters, attrs.get("seed"), history),
    )  # fmt: skip
    ds.attrs.update(
        {
            k: attrs[k]
            for k in (
                "phi",
                "sigma",
                "eps_well",
                "s",
                "h0",
                "A",
                "r_well",
                "potential_fit_status",
                "potential_fit_model",
            )
            if k in attrs
        }
    )
    ds.attrs.update({f"classifier_{k}": (str(v) if k == "cutoff" else v) for k, v in settings.items()})
    # the LAMMPS settings the runs were made with (in.lmp's parameters), and how T was placed
    try:
        protocol = json.loads(attrs.get("parameters", "{}"))
    except (TypeError, ValueError):
        protocol = {}
    ds.attrs.update({f"md_{k}": protocol[k] for k in LAMMPS_SETTINGS if k in protocol})
    ds.attrs["md_scheme"] = "bisect" if boundaries else "grid"
    if boundaries:
        ds.attrs["bisect_coarse"] = np.array(sorted({t for b in boundaries for t in b.get("coarse", [])}))
    ds.attrs["md_lammps_threads"] = int(attrs.get("lammps_threads", 1))
    checked = slow >= 0
    ds.attrs["anneal_check"] = (
        f"{int(np.sum(slow[checked] == label[checked]))} of {int(checked.sum())} labels unchanged with the "
        f"anneal rate times {', '.join(f'{f:g}' for f in sorted(factors)) or '-'}"
    )
    return ds


def read_md_state(path) -> xr.Dataset:
    """state.nc of one potential: labels, slow-anneal labels and S(q) pre-peaks on (density, T).

    Variables, dimensions and units: docs/contracts.md "state.nc".
    """
    grid = ("density", "temperature")
    names = ("label", "label_slow_anneal", "s_q_peak", "s_q_peak_err")
    variables = {"density": ("density",), "temperature": ("temperature",), **{name: grid for name in names}}
    return require_dims(
        open_dataset(path, attrs=("phi", "sigma", "classifier_s_q_threshold")), path, variables
    )
