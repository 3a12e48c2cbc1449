"""Import an LF_DEM run (data_, par_, int_, optional st_ and parameter files) into a sim.nc.

LF_DEM writes 2D runs in its x-z plane (y out of plane, Ly = 0, gradient z); here (x, y) = LF_DEM's
(x, z). Its "repulsion units" are ours (lengths a, forces F0, stresses sigma0, rates gammadot0), so
values are copied, not scaled. Positions, centred at 0 in LF_DEM, are shifted by half a box into
[0, L). Pair forces become vectors on i from j: -(lubrication + contact + repulsive normal) n plus
the tangential parts as written, n the unit normal from i to j. The files carry no body forces, so
the one-body drag is recomputed from force balance, body_i = -sum_j f_ij; the drag from the par
velocities, -a_i (U_i - U_inf(r_i)), is kept as `lfdem_drag` for checks: it equals the recomputed one
to print precision on every particle without a contact, but not on a few in contact, where the int
file lacks part of the forces (most likely the contact dashpots; `forcespace.simulate.lfdem.balance`).
Files may be plain or gzipped (detected by their magic bytes; `forcespace.simulate.lfdem.files`).
"""

from __future__ import annotations

import builtins
import json
import shlex

import numpy as np
import xarray as xr

from forcespace.errors import ContractError
from forcespace.simulate.dataset import Snapshot, build_sim_dataset
from forcespace.simulate.lfdem.balance import drag_check, infer_missing_normal_forces, lfdem_drag
from forcespace.simulate.lfdem.files import (
    DATA_COLUMNS,
    INT_COLUMNS,
    PAR_COLUMNS,
    ST_COMPONENTS,
    ST_PARTS,
    LFDEMFile,
    halfulp,
    read_parameter_file,
)

#: LF_DEM contact states (0 none, 1 frictionless contact, 2 non-sliding, 3 sliding) -> ours
#: (0 none, 1 sticking, 2 sliding). A frictionless contact sits on its (zero) Coulomb bound: sliding.
CONTACT_STATE_MAP = np.array([0, 2, 1, 2], dtype=np.int32)

#: how each LF_DEM quantity was converted (stored as attributes of the imported file)
NOTES = {
    "repulsion_amplitude": "LF_DEM: F0 a_i a_j / (a_i + a_j) exp(-h / lambda)",
    "axes": "x = LF_DEM x (flow), y = LF_DEM z (gradient); LF_DEM y is out of plane",
    "position_origin": "LF_DEM positions + box/2, wrapped into [0, L) under Lees-Edwards",
    "contact_state_map": "LF_DEM 0 none -> 0; 1 frictionless contact -> 2 sliding (on its zero Coulomb "
    "bound); 2 non-sliding -> 1 sticking; 3 sliding -> 2 sliding",
    "stress_xy_hydro_note": "LF_DEM Viscosity(hydro) + Viscosity(dashpot), times the shear rate",
    "pressure_note": "1.5 x LF_DEM particle pressure (its trace/3 includes the out-of-plane yy = 0)",
    "frictional_fraction_note": "LF_DEM frictional contact number * N / 2 / number of interactions",
    "max_overlap_note": "max(0, -LF_DEM min reduced gap) in a: exact for two small particles; the surface "
    "overlap of larger pairs is up to (a_i + a_j)/2 times it",
    "body_force_note": "recomputed from force balance, body_i = -sum_j f_ij; lfdem_drag differs from it on "
    "some particles in contact, where LF_DEM's int file lacks part of the forces (likely the dashpots)",
    "restart_note": "tangential spring stretches of contacts are not in LF_DEM files: a restart starts "
    "them at zero",
}


# --------------------------------------------------------------------------- geometry


def lees_edwards_wrap(position, box, shift):
    """Wrap positions into [0, Lx) x [0, Ly); crossing y moves x by the image shift.

    position (N, 2), box (2,) and shift in a; returns (N, 2) in a.
    """
    pos = np.array(position, dtype=float)
    k = np.floor(pos[:, 1] / box[1])
    pos[:, 1] -= k * box[1]
    pos[:, 0] -= k * shift
    pos[:, 0] -= np.floor(pos[:, 0] / box[0]) * box[0]
    return pos


def minimum_image(position, i, j, box, shift):
    """Minimum-image vectors from i to j under Lees-Edwards (image above shifted by +shift in x).

    position (N, 2), box (2,) and shift in a, i and j (M,) ints; returns (M, 2) in a.
    """
    d = position[j] - position[i]
    k = np.round(d[:, 1] / box[1])
    d[:, 0] -= k * shift
    d[:, 1] -= k * box[1]
    d[:, 0] -= np.round(d[:, 0] / box[0]) * box[0]
    return d


# --------------------------------------------------------------------------- import


def import_lfdem(data, par, int, st=None, parameters=None, infer_missing=False) -> xr.Dataset:  # noqa: A002
    """Read LF_DEM's data_, par_, int_ (and optional st_ and parameter) files into a sim dataset.

    infer_missing: add to `force_lubrication` the normal forces on contact pairs that the int file
    lacks, inferred from LF_DEM's drag (`infer_missing_normal_forces`), so that the recomputed
    body forces equal the one-body drag; stored separately as `lfdem_inferred_normal_force`.

    Lengths in a, forces in F0, stresses in sigma0 (LF_DEM's repulsion units are ours). Raises
    ContractError naming the file, field and line for missing columns, non-numeric values or
    inconsistent particle counts.

    The dataset: docs/contracts.md "sim.nc".
    """
    inter_path = int
    data_f, par_f, int_f = LFDEMFile(data), LFDEMFile(par), LFDEMFile(inter_path)
    st_f = LFDEMFile(st) if st is not None else None
    n, box = _run_geometry(par_f, [f for f in (data_f, par_f, int_f, st_f) if f is not None])
    if len(par_f.blocks) != len(int_f.blocks):
        raise ContractError(
            int_f.path, None, f"has {len(int_f.blocks)} snapshots, {par_f.path.name} has {len(par_f.blocks)}"
        )
    if not par_f.blocks:
        raise ContractError(par_f.path, None, "holds no snapshot")
    pairs, radius = _snapshots(par_f, int_f, n, box)
    ts, col = _timeseries(data_f, n)
    params = read_parameter_file(parameters) if parameters is not None else {}
    sigma = _target_stress(par_f)
    balance = _force_balance(pairs, infer_missing)
    model = _model_parameters(params, col, sigma, radius, pairs)
    files_used = dict(data=data, par=par, int=inter_path, st=st, parameters=parameters)
    files_used = {k: str(v) for k, v in files_used.items() if v is not None}
    attrs = _run_attributes(par_f, n, sigma, col, model, files_used, balance, infer_missing)
    attrs.update({f"lfdem_{key}": value for key, value in params.items()})
    history = "forcespace import-lfdem " + " ".join(f"--{k} {shlex.quote(v)}" for k, v in files_used.items())
    parameters_json = {"phi": attrs["phi"], "sigma": sigma, "n": n, "model": model, "lfdem": params}
    title = "LF_DEM run imported by forcespace"
    ds = build_sim_dataset(ts, [s for s, _ in pairs], radius, attrs, parameters_json, None, history, title)
    return _add_lfdem_variables(ds, pairs, balance["inferred"], st_f, ts["strain"])


def _run_geometry(par_f: LFDEMFile, files: list[LFDEMFile]) -> tuple[int, np.ndarray]:
    """(N, box) of the run, after checking that every file describes the same 2D shear run."""
    n = builtins.int(par_f.header_float("np"))
    for f in files:
        for key in ("np", "VF", "Lx", "Lz"):
            ref = par_f.header_float(key)
            if f.header_float(key) != ref:
                raise ContractError(f.path, key, f"is {f.header[key]} but {par_f.path.name} says {ref}")
    if par_f.header_float("Ly") != 0:
        raise ContractError(par_f.path, "Ly", f"is {par_f.header['Ly']}: only 2D (x-z plane) runs work")
    if par_f.header.get("flow_type", "shear") != "shear":
        raise ContractError(par_f.path, "flow_type", f"is {par_f.header['flow_type']!r}, not 'shear'")
    box = np.array([par_f.header_float("Lx"), par_f.header_float("Lz")])
    return n, box


def _snapshots(par_f: LFDEMFile, int_f: LFDEMFile, n: int, box: np.ndarray):
    """(snapshot, extra) of every block, and the radii (the same in every snapshot)."""
    pairs = [_snapshot(par_f, int_f, k, n, box) for k in range(len(par_f.blocks))]
    radius = pairs[0][1]["radius"]
    for k, (_, ex) in enumerate(pairs):
        if not np.array_equal(ex["radius"], radius):
            raise ContractError(par_f.path, "radius", f"changes between snapshot 0 and {k}")
    return pairs, radius


def _target_stress(par_f: LFDEMFile) -> float:
    """The run's imposed stress (sigma0), the same in every snapshot."""
    target = {par_f.meta(k, "target stress") for k in range(len(par_f.blocks))}
    if len(target) != 1:
        raise ContractError(par_f.path, "target stress", f"changes between snapshots: {sorted(target)}")
    return target.pop()


def _force_balance(pairs, infer_missing: bool) -> dict:
    """Body forces against LF_DEM's drag per snapshot: the regression of the forces as printed
    (`checks`), the unbalanced particles before inference, and with `infer_missing` the inferred
    normal forces (added to the snapshots' lubrication and body forces) and what is left."""
    checks = [drag_check(s.body_force, ex["drag"]) for s, ex in pairs]  # of the forces as printed
    inferred, left, before = [], [], []
    for snap, ex in pairs:
        before.append(np.count_nonzero(np.any(np.abs(snap.body_force - ex["drag"]) > ex["rounding"], axis=1)))
        lam, rest = (0 * snap.gap, (-1, np.nan))
        if infer_missing:
            lam, rest = infer_missing_normal_forces(snap, ex["drag"], ex["rounding"])
        if infer_missing:
            f = -lam[:, None] * snap.separation / np.linalg.norm(snap.separation, axis=1)[:, None]
            snap.force_lubrication = snap.force_lubrication + f
            snap.body_force = snap.body_force.copy()
            np.add.at(snap.body_force, snap.pair_i, -f)
            np.add.at(snap.body_force, snap.pair_j, f)
        inferred.append(lam)
        left.append(rest)
    return {"checks": checks, "inferred": inferred, "left": left, "before": before}


def _run_attributes(par_f, n, sigma, col, model, files_used, balance, infer_missing) -> dict:
    """The imported file's attributes: the state point, the LF_DEM source, the stiffnesses, the
    model parameters, the conversion notes and the force-balance checks."""
    checks, inferred, left = balance["checks"], balance["inferred"], balance["left"]
    return {
        "phi": par_f.header_float("VF"),
        "sigma": sigma,
        "N": n,
        "jammed": 0,
        "source": "LF_DEM",
        "lfdem_version": par_f.header.get("LF_DEM", "").removeprefix("version").strip(),
        "lfdem_files": json.dumps(files_used),
        "kn": float(col["kn"][0]),
        "kt": float(col["kt"][0]),
        "kr": float(col["kr"][0]),
        **model,
        **NOTES,
        "drag_check_slope": np.array([c["slope"] for c in checks]),
        "drag_check_slope_err": np.array([c["slope_err"] for c in checks]),
        "drag_check_correlation": np.array([c["correlation"] for c in checks]),
        "inferred_missing_normal_forces": builtins.int(infer_missing),
        "inferred_pairs": np.array([np.count_nonzero(lam) for lam in inferred]),
        "unbalanced_after_inference": np.array([c for c, _ in left]),
        "drag_residual_after_inference": np.array([r for _, r in left]),
        "unbalanced_before_inference": np.array(balance["before"]),
    }


def _add_lfdem_variables(ds, pairs, inferred, st_f, strain) -> xr.Dataset:
    """The LF_DEM-only variables beside the sim.nc contract: drag, velocities, LF_DEM's contact
    states, the inferred normal forces and, with an st_ file, its stress tensors."""
    stack = lambda key: np.array([ex[key] for _, ex in pairs])  # noqa: E731
    sp, spx = ("snapshot", "particle"), ("snapshot", "particle", "xy")
    extra = {
        "lfdem_drag": (spx, stack("drag"), "F0", "one-body drag -a_i (U_i - U_inf(r_i)), LF_DEM velocities"),
        "velocity": (spx, stack("velocity"), "a*gammadot0", "velocity (LF_DEM frame: U_inf = gammadot z)"),
        "angular_velocity": (sp, stack("angular_velocity"), "gammadot0", "rotation rate about LF_DEM's y"),
        "snapshot_shear_rate": (("snapshot",), stack("shear_rate"), "gammadot0", "shear rate at snapshots"),
        "lfdem_contact_state": (("interaction",), np.concatenate([ex["lfdem_state"] for _, ex in pairs]), "1",
                                "LF_DEM contact state: 0 none, 1 frictionless, 2 non-sliding, 3 sliding"),
        "lfdem_inferred_normal_force": (("interaction",), np.concatenate(inferred), "F0",
                                        "normal force missing from the int file, inferred from the drag "
                                        "(compressive positive; included in force_lubrication)"),
    }  # fmt: skip
    if st_f is not None:
        for part, values in _stress_tensors(st_f, strain).items():
            note = f"LF_DEM {part} stress tensor (st_; includes the lubrication stresslet that force induces)"
            extra[f"lfdem_stress_{part}"] = (("sample", "tensor_component"), values, "sigma0", note)
        ds = ds.assign_coords(tensor_component=("tensor_component", list(ST_COMPONENTS), {"units": "1"}))
    for name, (dims, values, units, long_name) in extra.items():
        ds[name] = xr.Variable(dims, values, {"units": units, "long_name": long_name})
    ds["lfdem_contact_state"] = ds["lfdem_contact_state"].astype(np.int32)
    return ds


# --------------------------------------------------------------------------- one snapshot


def _snapshot(par: LFDEMFile, inter: LFDEMFile, k: int, n: int, box: np.ndarray):
    """Snapshot k as a simulate.dataset.Snapshot (positions, pair forces, body forces) and its extras
    (radii, velocities, LF_DEM's drag and the print rounding of |drag - body| per particle)."""
    p = _particles(par, k, n, box)
    q, c, i, j, state = _interactions(inter, k, n, p["strain"])
    radius, position, shift = p["radius"], p["position"], p["shift"]
    normal = q[:, c["normal"]][:, [0, 2]]
    normal /= np.linalg.norm(normal, axis=1)[:, None]  # printed to 6 digits
    abar = 0.5 * (radius[i] + radius[j])
    gap = q[:, c["gap"].start] * abar
    f_lub = -q[:, c["lub_normal"].start, None] * normal + q[:, c["lub_tangential"]][:, [0, 2]]
    f_con = -q[:, c["contact_normal"].start, None] * normal + q[:, c["contact_tangential"]][:, [0, 2]]
    f_rep = -q[:, c["repulsive_normal"].start, None] * normal
    f = f_lub + f_con + f_rep
    body = np.zeros((n, 2))
    np.add.at(body, i, -f)
    np.add.at(body, j, f)
    snap = Snapshot(
        strain=p["strain"], box=box.copy(), lees_edwards_shift=float(shift), position=position,
        body_force=body, pair_i=i, pair_j=j, separation=minimum_image(position, i, j, box, shift), gap=gap,
        force_lubrication=f_lub, force_repulsive=f_rep, force_contact=f_con,
        contact_state=CONTACT_STATE_MAP[state],
    )  # fmt: skip
    velocity, position_lfdem, shear_rate = p["velocity"], p["position_lfdem"], p["shear_rate"]
    rounding = _print_rounding(q, c, normal, i, j, radius, velocity, position_lfdem, shear_rate)
    extra = dict(
        radius=radius, velocity=velocity, drag=lfdem_drag(radius, velocity, position_lfdem, shear_rate),
        rounding=rounding,
        angular_velocity=p["rows"][:, par.column(PAR_COLUMNS["angular_velocity"])][:, 1],  # about LF_DEM's y
        shear_rate=shear_rate, repulsive_norm=q[:, c["repulsive_normal"].start], lfdem_state=state,
    )  # fmt: skip
    return snap, extra


def _particles(par: LFDEMFile, k: int, n: int, box: np.ndarray) -> dict:
    """Block k of the par file (`rows`): strain, radii, positions (LF_DEM's frame and ours,
    wrapped), velocities, shear rate and the Lees-Edwards shift."""
    meta_strain = par.meta(k, "cumulated strain")
    _, rows, first = par.blocks[k]
    if rows.shape[0] != n:
        raise ContractError(
            par.path, "np", f"snapshot starting at line {first} has {rows.shape[0]} particles, np = {n}"
        )
    index = rows[:, par.column(PAR_COLUMNS["index"]).start]
    if not np.array_equal(index, np.arange(n)):
        raise ContractError(
            par.path, PAR_COLUMNS["index"], f"snapshot at line {first}: indices are not 0..{n - 1}"
        )
    radius = rows[:, par.column(PAR_COLUMNS["radius"]).start]
    xyz = rows[:, par.column(PAR_COLUMNS["position"])]
    vel = rows[:, par.column(PAR_COLUMNS["velocity"])]
    if xyz.shape[1] != 3 or vel.shape[1] != 3:
        raise ContractError(par.path, PAR_COLUMNS["position"], "expected three components (x, y, z)")
    position_lfdem = xyz[:, [0, 2]]
    velocity = vel[:, [0, 2]]
    shear_rate = par.meta(k, "shear rate")
    shift = par.meta(k, "shear disp") % box[0]
    position = lees_edwards_wrap(position_lfdem + 0.5 * box, box, shift)
    return dict(
        strain=meta_strain, rows=rows, radius=radius, position_lfdem=position_lfdem, velocity=velocity,
        shear_rate=shear_rate, shift=shift, position=position,
    )  # fmt: skip


def _interactions(inter: LFDEMFile, k: int, n: int, strain: float):
    """Block k of the int file, checked against the par file's strain and N: (rows, column slices,
    i, j, LF_DEM contact state)."""
    if abs(inter.meta(k, "cumulated strain") - strain) > 1e-9 * max(1.0, abs(strain)):
        raise ContractError(
            inter.path,
            "cumulated strain",
            f"snapshot {k} is at strain {inter.meta(k, 'cumulated strain')}, par file at {strain}",
        )
    _, q, qfirst = inter.blocks[k]
    c = {key: inter.column(desc) for key, desc in INT_COLUMNS.items()}
    i = q[:, c["i"].start].astype(np.int64)
    j = q[:, c["j"].start].astype(np.int64)
    for name, idx in ((INT_COLUMNS["i"], i), (INT_COLUMNS["j"], j)):
        if idx.size and (idx.min() < 0 or idx.max() >= n):
            bad = np.argmax((idx < 0) | (idx >= n))
            raise ContractError(inter.path, name, f"line {qfirst + bad}: label {idx[bad]} outside [0, {n})")
    state = q[:, c["state"].start].astype(np.int64)
    if state.size and (state.min() < 0 or state.max() > 3):
        bad = np.argmax((state < 0) | (state > 3))
        raise ContractError(
            inter.path, INT_COLUMNS["state"], f"line {qfirst + bad}: state {state[bad]} not in 0..3"
        )
    return q, c, i, j, state


def _print_rounding(q, c, normal, i, j, radius, velocity, position_lfdem, shear_rate):
    """What the 6 printed digits allow for |drag - body| on each particle (N, 2; F0): the rounding
    of the drag's velocities and of every pair force on the particle."""
    dn = halfulp(normal) + np.abs(normal) * halfulp(normal).sum(axis=1, keepdims=True)
    f_n = q[:, c["lub_normal"].start] + q[:, c["contact_normal"].start] + q[:, c["repulsive_normal"].start]
    df = sum(halfulp(q[:, c[key].start]) for key in ("lub_normal", "contact_normal", "repulsive_normal"))
    df = df[:, None] * np.abs(normal) + np.abs(f_n)[:, None] * dn
    df += halfulp(q[:, c["lub_tangential"]][:, [0, 2]]) + halfulp(q[:, c["contact_tangential"]][:, [0, 2]])
    z = position_lfdem[:, 1]
    dvx = halfulp(velocity[:, 0]) + np.abs(z) * halfulp(shear_rate) + abs(shear_rate) * halfulp(z)
    rounding = radius[:, None] * np.stack([dvx, halfulp(velocity[:, 1])], axis=1)
    np.add.at(rounding, i, df)
    np.add.at(rounding, j, df)
    return rounding


# --------------------------------------------------------------------------- time series, st_, model


def _timeseries(data: LFDEMFile, n: int):
    """The sim.nc time series from the data_ file (LF_DEM's viscosities times the shear rate),
    and its columns."""
    if len(data.blocks) != 1:
        raise ContractError(data.path, None, f"expected one table, found {len(data.blocks)}")
    rows = data.blocks[0][1]
    col = {key: rows[:, data.column(desc).start] for key, desc in DATA_COLUMNS.items()}
    gd = col["shear_rate"]
    n_frictional = col["frictional_contact_number"] * n / 2  # LF_DEM's numbers are per particle (2 Nc / N)
    with np.errstate(invalid="ignore", divide="ignore"):
        frictional_fraction = np.where(
            col["interaction_number"] > 0, n_frictional / col["interaction_number"], 0.0
        )
    ts = {
        "strain": col["strain"],
        "time": col["time"],
        "shear_rate": gd,
        "viscosity": col["viscosity"],
        "stress_xy": col["viscosity"] * gd,
        # LF_DEM's dashpot is the lubrication resistance at contact: hydrodynamic here
        "stress_xy_hydro": (col["viscosity_hydro"] + col["viscosity_dashpot"]) * gd,
        "stress_xy_repulsive": col["viscosity_repulsion"] * gd,
        "stress_xy_contact": col["viscosity_contact"] * gd,
        "normal_stress_difference_1": col["n1_viscosity"] * gd,
        # LF_DEM's pressure is -(xx + yy + zz)/3 with the out-of-plane yy = 0
        "pressure": 1.5 * col["pressure"],
        "frictional_fraction": frictional_fraction,
        # LF_DEM's min gap is reduced (2r/(a_i+a_j) - 2): overlap in a for a pair of small particles
        "max_overlap": np.maximum(0.0, -col["min_gap"]),
    }
    return ts, col


def _stress_tensors(st: LFDEMFile, strain: np.ndarray) -> dict:
    """The (xx, xy, yy) components of each stress tensor of the st_ file, per sample."""
    rows = st.blocks[0][1] if len(st.blocks) == 1 else None
    if rows is None:
        raise ContractError(st.path, None, f"expected one table, found {len(st.blocks)}")
    st_strain = rows[:, st.column("cumulated strain").start]
    if st_strain.shape != strain.shape or np.max(np.abs(st_strain - strain), initial=0) > 1e-9:
        raise ContractError(st.path, "cumulated strain", "does not match the data file's strain column")
    out = {}
    for part in ST_PARTS:
        s = st.column(f"{part} stress tensor")
        if s.stop - s.start != 6:
            raise ContractError(st.path, f"{part} stress tensor", "expected six components")
        out[part] = rows[:, s][:, list(ST_COMPONENTS.values())]
    return out


def _infer_repulsive_length(snaps_extra) -> float:
    """lambda from |F_R| = a_i a_j / (a_i + a_j) exp(-h / lambda), h the surface gap in a."""
    values = []
    for snap, ex in snaps_extra:
        ai, aj = ex["radius"][snap.pair_i], ex["radius"][snap.pair_j]
        amp = ai * aj / (ai + aj)
        ok = (snap.gap > 0.01) & (ex["repulsive_norm"] > 1e-4 * amp)
        values.append(-snap.gap[ok] / np.log(ex["repulsive_norm"][ok] / amp[ok]))
    values = np.concatenate(values) if values else np.zeros(0)
    return float(np.median(values)) if values.size else float("nan")


def _model_parameters(params: dict, col: dict, sigma: float, radius, pairs) -> dict:
    """Model parameters under the simulator's names (forcespace.simulate.params.ModelParameters),
    from the LF_DEM parameter file where given, else from the data (kn, kt, radii, repulsion)."""
    kn = float(col["kn"][0])
    model = {
        "kn_per_sigma": kn / sigma,
        "kt_ratio": float(col["kt"][0]) / kn if kn > 0 else float("nan"),
        "size_ratio": float(radius.max() / radius.min()),
        "repulsion_scaled": 1,
        "repulsion_length": _infer_repulsive_length(pairs),
    }
    names = {
        "repulsive_length": "repulsion_length",
        "lub_max_gap": "lub_max_gap",
        "lub_reduce_parameter": "lub_regularization",
        "mu_static": "mu",
    }
    for lfdem_name, ours in names.items():
        if lfdem_name in params:
            model[ours] = float(params[lfdem_name])
    if "lubrication_model" in params:
        model["lubrication_model"] = params["lubrication_model"]
    return model
