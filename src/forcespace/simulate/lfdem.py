"""Import an LF_DEM run (data_, par_, int_, optional st_ files) into a sim.nc, or an LF_DEM initial
configuration (--conf) into a configuration file (docs/contracts.md "configuration.nc").

LF_DEM writes 2D runs in its x-z plane (y out of plane, Ly = 0, gradient z); here (x, y) = LF_DEM's
(x, z). Its "repulsion units" are ours (lengths a, forces F0, stresses sigma0, rates gammadot0), so
values are copied, not scaled. Positions, centred at 0 in LF_DEM, are shifted by half a box into
[0, L). Pair forces become vectors on i from j: -(lubrication + contact + repulsive normal) n plus
the tangential parts as written, n the unit normal from i to j. The files carry no body forces, so
the one-body drag is recomputed from force balance, body_i = -sum_j f_ij; the drag from the par
velocities, -a_i (U_i - U_inf(r_i)), is kept as `lfdem_drag` for checks: it equals the recomputed one
to print precision on every particle without a contact, but not on a few in contact, where the int
file lacks part of the forces (most likely the contact dashpots; see `drag_check`).
Files may be plain or gzipped (detected by their magic bytes).
"""

from __future__ import annotations

import builtins
import gzip
import json
import re
import shlex
from pathlib import Path

import numpy as np
import xarray as xr

from forcespace.errors import ContractError
from forcespace.simulate.simfile import Snapshot, build_sim_dataset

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

# columns needed, by the start of their header description
PAR_COLUMNS = {
    "index": "particle index",
    "radius": "radius",
    "position": "position",
    "velocity": "velocity",
    "angular_velocity": "angular velocity",
}
INT_COLUMNS = {
    "i": "particle 1 label",
    "j": "particle 2 label",
    "state": "contact state",
    "normal": "normal vector",
    "gap": "dimensionless gap",
    "lub_normal": "normal part of the lubrication force",
    "lub_tangential": "tangential part of the lubrication force",
    "contact_normal": "norm of the normal part of the contact force",
    "contact_tangential": "tangential part of the contact force",
    "repulsive_normal": "norm of the normal repulsive force",
}
DATA_COLUMNS = {
    "time": "time",
    "strain": "cumulated shear strain",
    "shear_rate": "shear rate",
    "viscosity": "viscosity",
    "viscosity_contact": "Viscosity(contact)",
    "viscosity_dashpot": "Viscosity(dashpot)",
    "viscosity_hydro": "Viscosity(hydro)",
    "viscosity_repulsion": "Viscosity(repulsion)",
    "n1_viscosity": "N1 viscosity",
    "pressure": "particle pressure",
    "min_gap": "min gap",
    "contact_number": "contact number",
    "frictional_contact_number": "frictional contact number",
    "interaction_number": "number of interaction",
    "kn": "kn",
    "kt": "kt",
    "kr": "kr",
}
ST_PARTS = ("total", "contact", "dashpot", "hydro", "repulsion")
# LF_DEM tensor order (xx, xy, xz, yz, yy, zz) -> our (xx, xy, yy) = LF_DEM (xx, xz, zz)
ST_COMPONENTS = {"xx": 0, "xy": 2, "yy": 5}


# --------------------------------------------------------------------------- parsing


def read_lines(path) -> list[str]:
    """Lines of a plain or gzipped text file (gzip detected by its magic bytes)."""
    path = Path(path)
    if not path.is_file():
        raise ContractError(path, None, "LF_DEM file does not exist")
    with open(path, "rb") as handle:
        magic = handle.read(2)
    opener = gzip.open if magic == b"\x1f\x8b" else open
    try:
        with opener(path, "rt", encoding="ascii") as handle:
            return handle.read().splitlines()
    except (OSError, UnicodeDecodeError, EOFError) as err:
        raise ContractError(path, None, f"cannot read as LF_DEM text ({err})") from err


class LFDEMFile:
    """One LF_DEM output file: header values, column map, and numeric blocks (one per snapshot).

    `header` holds the `# key value` lines, `columns` maps each header description to its
    0-based column slice, `blocks` is a list of (meta, rows, first_line) with `meta` from the
    `# key : value` lines before each block (strain, shear disp, ...) and `rows` a float array.
    """

    def __init__(self, path):
        self.path = Path(path)
        self.header: dict[str, str] = {}
        self.columns: dict[str, slice] = {}
        self.blocks: list[tuple[dict, np.ndarray, int]] = []
        self._parse(read_lines(path))

    def _parse(self, lines):
        meta, rows, first = {}, [], 0
        ncol = 0
        for number, line in enumerate(lines, start=1):
            text = line.strip()
            if not text:
                continue
            if text.startswith("#"):
                body = text[1:].strip()
                col = re.match(r"^(\d+)(?:-(\d+))?:\s*(.*)$", body)
                if col:
                    lo = builtins.int(col.group(1))
                    hi = builtins.int(col.group(2) or lo)
                    self.columns[col.group(3).strip()] = slice(lo - 1, hi)
                    ncol = max(ncol, hi)
                elif ":" in body:  # per-snapshot meta line
                    if rows:
                        self._close(meta, rows, first, ncol)
                        meta, rows = {}, []
                    key, _, value = body.partition(":")
                    meta[key.strip()] = self._number(value.strip(), number, key.strip())
                else:
                    key, _, value = body.partition(" ")
                    self.header[key] = value.strip()
                continue
            if not rows:
                first = number
            rows.append((number, text.split()))
        if rows:
            self._close(meta, rows, first, ncol)
        if not self.columns:
            raise ContractError(self.path, None, "no column descriptions ('#1: ...') in the header")

    def _number(self, token, line, field):
        try:
            return float(token)
        except ValueError:
            raise ContractError(self.path, field, f"line {line}: value {token!r} is not a number") from None

    def _close(self, meta, rows, first, ncol):
        for number, tokens in rows:
            # data_ lines may carry trailing columns beyond the description (e.g. "28-30")
            if len(tokens) < ncol:
                raise ContractError(
                    self.path, None, f"line {number}: has {len(tokens)} columns, header describes {ncol}"
                )
        try:
            values = np.array([tokens[:ncol] for _, tokens in rows], dtype=float)
        except ValueError:
            names = {c: name for name, s in self.columns.items() for c in range(s.start, s.stop)}
            for number, tokens in rows:
                for c, token in enumerate(tokens[:ncol]):
                    try:
                        float(token)
                    except ValueError:
                        field = f"column {c + 1} ({names.get(c, '?')})"
                        raise ContractError(
                            self.path, field, f"line {number}: value {token!r} is not a number"
                        ) from None
            raise
        if not np.all(np.isfinite(values)):
            bad = np.argwhere(~np.isfinite(values))[0]
            raise ContractError(
                self.path, f"column {bad[1] + 1}", f"line {rows[bad[0]][0]}: non-finite value"
            )
        self.blocks.append((dict(meta), values, first))

    def column(self, description: str) -> slice:
        """Column slice of the header description starting with `description` (exact match first)."""
        if description in self.columns:
            return self.columns[description]
        for name, s in self.columns.items():
            if name.startswith(description):
                return s
        raise ContractError(self.path, description, "column is missing from the header")

    def header_float(self, key: str) -> float:
        if key not in self.header:
            raise ContractError(self.path, key, f"header line '# {key} ...' is missing")
        return self._number(self.header[key].split()[0], "header", key)

    def meta(self, block: int, key: str) -> float:
        meta, _, first = self.blocks[block]
        if key not in meta:
            raise ContractError(
                self.path, key, f"snapshot starting at line {first}: '# {key} : ...' is missing"
            )
        return meta[key]


def read_parameter_file(path) -> dict:
    """LF_DEM parameter file (`key = value;`, C comments) as a dict of strings."""
    text = "\n".join(read_lines(path))
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    params = {}
    for statement in text.split(";"):
        statement = re.sub(r"(#|//).*", "", statement).strip()
        if "=" in statement:
            key, _, value = statement.partition("=")
            params[key.strip()] = value.strip()
    return params


# --------------------------------------------------------------------------- geometry


def lees_edwards_wrap(position, box, shift):
    """Wrap positions into [0, Lx) x [0, Ly); crossing y moves x by the image shift."""
    pos = np.array(position, dtype=float)
    k = np.floor(pos[:, 1] / box[1])
    pos[:, 1] -= k * box[1]
    pos[:, 0] -= k * shift
    pos[:, 0] -= np.floor(pos[:, 0] / box[0]) * box[0]
    return pos


def minimum_image(position, i, j, box, shift):
    """Minimum-image vectors from i to j under Lees-Edwards (image above shifted by +shift in x)."""
    d = position[j] - position[i]
    k = np.round(d[:, 1] / box[1])
    d[:, 0] -= k * shift
    d[:, 1] -= k * box[1]
    d[:, 0] -= np.round(d[:, 0] / box[0]) * box[0]
    return d


def lfdem_drag(radius, velocity, position_lfdem, shear_rate):
    """One-body Stokes drag -a_i (U_i - U_inf(r_i)) in F0, U_inf = (gammadot z, 0) in LF_DEM's frame."""
    rel = np.array(velocity, dtype=float)
    rel[:, 0] -= shear_rate * position_lfdem[:, 1]
    return -radius[:, None] * rel


def halfulp(values):
    """Half a unit of the 6th significant digit (LF_DEM prints %g): the rounding of printed values."""
    v = np.abs(np.asarray(values, dtype=float))
    out = np.zeros_like(v)
    nz = v > 0
    out[nz] = 0.5 * 10.0 ** (np.floor(np.log10(v[nz])) - 5)
    return out


def drag_check(body_force, drag) -> dict:
    """Regression of the recomputed body force on LF_DEM's drag: slope (with its standard error)
    and correlation over all components."""
    x, y = np.ravel(drag), np.ravel(body_force)
    slope = float(x @ y / (x @ x))
    resid = y - slope * x
    slope_err = float(np.sqrt(resid @ resid / (len(x) - 1) / (x @ x)))
    corr = float(np.corrcoef(x, y)[0, 1]) if np.std(x) > 0 and np.std(y) > 0 else float("nan")
    return {"slope": slope, "slope_err": slope_err, "correlation": corr}


def infer_missing_normal_forces(snap: Snapshot, drag, rounding) -> tuple[np.ndarray, tuple[int, float]]:
    """Normal forces on contact pairs that make every particle balance LF_DEM's drag.

    The int file misses a purely normal force on a few contact pairs (found on the sample: 4 to 17
    barely touching pairs per snapshot, all attractive, most likely dashpots of separating
    contacts). A particle is unbalanced where |drag - body| exceeds `rounding` (N, 2), what the
    printed digits allow; the minimum-norm least-squares normal forces on the contact pairs between
    two unbalanced particles absorb their residuals, and forces within the rounding are dropped.
    Returns lambda per interaction (F0, compressive positive: the force on i is -lambda n), and the
    number of particles left above their rounding bound with the largest |drag - body| left (F0)."""
    import scipy.sparse as sps
    from scipy.sparse.linalg import lsqr

    n = len(drag)
    missing = snap.body_force - drag  # sum over j of the missing forces on i
    contact = snap.contact_state > 0
    lam = np.zeros(len(snap.pair_i))
    bad = np.any(np.abs(missing) > rounding, axis=1)
    cand = np.flatnonzero(contact & bad[snap.pair_i] & bad[snap.pair_j])  # a pair force unbalances both
    if cand.size:
        nrm = snap.separation[cand] / np.linalg.norm(snap.separation[cand], axis=1)[:, None]
        rows = np.concatenate([2 * snap.pair_i[cand], 2 * snap.pair_i[cand] + 1,
                               2 * snap.pair_j[cand], 2 * snap.pair_j[cand] + 1])  # fmt: skip
        vals = np.concatenate([-nrm[:, 0], -nrm[:, 1], nrm[:, 0], nrm[:, 1]])
        cols = np.tile(np.arange(cand.size), 4)
        a = sps.csr_matrix((vals, (rows, cols)), shape=(2 * n, cand.size))
        lam[cand] = lsqr(a, missing.ravel(), atol=1e-14, btol=1e-14, iter_lim=100 * cand.size)[0]
        tol = np.maximum(rounding[snap.pair_i[cand]].max(axis=1), rounding[snap.pair_j[cand]].max(axis=1))
        lam[cand] = np.where(np.abs(lam[cand]) <= tol, 0.0, lam[cand])  # fits only the rounding
    nrm_all = snap.separation / np.linalg.norm(snap.separation, axis=1)[:, None]
    extra = np.zeros((n, 2))
    np.add.at(extra, snap.pair_i, -lam[:, None] * nrm_all)
    np.add.at(extra, snap.pair_j, lam[:, None] * nrm_all)
    left = np.abs(missing - extra)
    return lam, (builtins.int(np.count_nonzero(np.any(left > rounding, axis=1))), float(left.max(initial=0)))


# --------------------------------------------------------------------------- import


def _snapshot(par: LFDEMFile, inter: LFDEMFile, k: int, n: int, box: np.ndarray):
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

    if abs(inter.meta(k, "cumulated strain") - meta_strain) > 1e-9 * max(1.0, abs(meta_strain)):
        raise ContractError(
            inter.path,
            "cumulated strain",
            f"snapshot {k} is at strain {inter.meta(k, 'cumulated strain')}, par file at {meta_strain}",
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
        strain=meta_strain, box=box.copy(), lees_edwards_shift=float(shift), position=position,
        body_force=body, pair_i=i, pair_j=j, separation=minimum_image(position, i, j, box, shift), gap=gap,
        force_lubrication=f_lub, force_repulsive=f_rep, force_contact=f_con,
        contact_state=CONTACT_STATE_MAP[state],
    )  # fmt: skip
    # what the 6 printed digits allow for |drag - body| on each particle (F0)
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
    extra = dict(
        radius=radius, velocity=velocity, drag=lfdem_drag(radius, velocity, position_lfdem, shear_rate),
        rounding=rounding,
        angular_velocity=rows[:, par.column(PAR_COLUMNS["angular_velocity"])][:, 1],  # about LF_DEM's y
        shear_rate=shear_rate, repulsive_norm=q[:, c["repulsive_normal"].start], lfdem_state=state,
    )  # fmt: skip
    return snap, extra


def _timeseries(data: LFDEMFile, n: int):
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


def import_lfdem(data, par, int, st=None, parameters=None, infer_missing=False) -> xr.Dataset:  # noqa: A002
    """Read LF_DEM's data_, par_, int_ (and optional st_ and parameter) files into a sim dataset.

    infer_missing: add to `force_lubrication` the normal forces on contact pairs that the int file
    lacks, inferred from LF_DEM's drag (`infer_missing_normal_forces`), so that the recomputed
    body forces equal the one-body drag; stored separately as `lfdem_inferred_normal_force`.

    Lengths in a, forces in F0, stresses in sigma0 (LF_DEM's repulsion units are ours). Raises
    ContractError naming the file, field and line for missing columns, non-numeric values or
    inconsistent particle counts.
    """
    inter_path = int
    data_f, par_f, int_f = LFDEMFile(data), LFDEMFile(par), LFDEMFile(inter_path)
    st_f = LFDEMFile(st) if st is not None else None
    files = [f for f in (data_f, par_f, int_f, st_f) if f is not None]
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
    if len(par_f.blocks) != len(int_f.blocks):
        raise ContractError(
            int_f.path, None, f"has {len(int_f.blocks)} snapshots, {par_f.path.name} has {len(par_f.blocks)}"
        )
    if not par_f.blocks:
        raise ContractError(par_f.path, None, "holds no snapshot")

    pairs = [_snapshot(par_f, int_f, k, n, box) for k in range(len(par_f.blocks))]
    radius = pairs[0][1]["radius"]
    for k, (_, ex) in enumerate(pairs):
        if not np.array_equal(ex["radius"], radius):
            raise ContractError(par_f.path, "radius", f"changes between snapshot 0 and {k}")
    ts, col = _timeseries(data_f, n)

    params = read_parameter_file(parameters) if parameters is not None else {}
    target = {par_f.meta(k, "target stress") for k in range(len(par_f.blocks))}
    if len(target) != 1:
        raise ContractError(par_f.path, "target stress", f"changes between snapshots: {sorted(target)}")
    sigma = target.pop()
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
    model = _model_parameters(params, col, sigma, radius, pairs)
    files_used = dict(data=data, par=par, int=inter_path, st=st, parameters=parameters)
    files_used = {k: str(v) for k, v in files_used.items() if v is not None}
    attrs = {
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
        "unbalanced_before_inference": np.array(before),
    }
    attrs.update({f"lfdem_{key}": value for key, value in params.items()})
    history = "forcespace import-lfdem " + " ".join(f"--{k} {shlex.quote(v)}" for k, v in files_used.items())
    parameters_json = {"phi": attrs["phi"], "sigma": sigma, "n": n, "model": model, "lfdem": params}
    title = "LF_DEM run imported by forcespace"
    ds = build_sim_dataset(ts, [s for s, _ in pairs], radius, attrs, parameters_json, None, history, title)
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
        for part, values in _stress_tensors(st_f, ts["strain"]).items():
            note = f"LF_DEM {part} stress tensor (st_; includes the lubrication stresslet that force induces)"
            extra[f"lfdem_stress_{part}"] = (("sample", "tensor_component"), values, "sigma0", note)
        ds = ds.assign_coords(tensor_component=("tensor_component", list(ST_COMPONENTS), {"units": "1"}))
    for name, (dims, values, units, long_name) in extra.items():
        ds[name] = xr.Variable(dims, values, {"units": units, "long_name": long_name})
    ds["lfdem_contact_state"] = ds["lfdem_contact_state"].astype(np.int32)
    return ds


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


# --------------------------------------------------------------------------- initial configuration

#: header fields of LF_DEM's initial-configuration files that the import needs
CONF_HEADER = ("np1", "np2", "lx", "ly", "lz")
CONF_COLUMNS = ("x", "y", "z", "radius")


def read_conf(path) -> tuple:
    """LF_DEM's initial-configuration format as a forcespace.simulate.configuration.Configuration.

    Two header lines, `# np1 np2 vf lx ly lz vf1 vf2 disp` and then their values, then one line per
    particle: x y z radius (2D: y = 0, positions in [0, Lx) x [0, Lz)). x and z become our x and y,
    disp (the initial Lees-Edwards shift) our lees_edwards_shift modulo Lx. Returns (configuration,
    header values); errors name the file and line (file:line)."""
    from forcespace.simulate.configuration import Configuration, validate

    lines = read_lines(path)
    at = lambda number: f"{path}:{number}"  # noqa: E731
    if len(lines) < 2 or not all(lines[k].lstrip().startswith("#") for k in (0, 1)):
        raise ContractError(
            at(1),
            None,
            "expected LF_DEM's two header lines, '# np1 np2 vf lx ly lz vf1 vf2 disp' and its values",
        )
    names, tokens = lines[0].lstrip()[1:].split(), lines[1].lstrip()[1:].split()
    missing = [key for key in CONF_HEADER if key not in names]
    if missing:
        raise ContractError(at(1), None, f"header names {names} lack {missing}")
    if len(tokens) != len(names):
        raise ContractError(at(2), None, f"{len(tokens)} header values for the {len(names)} names of line 1")
    header = {}
    for key, token in zip(names, tokens, strict=True):
        try:
            header[key] = float(token)
        except ValueError:
            raise ContractError(at(2), key, f"header value {token!r} is not a number") from None
    for key in ("np1", "np2"):
        if not (header[key] >= 0 and float(header[key]).is_integer()):
            raise ContractError(at(2), key, f"is {header[key]}, not a particle count")
    n = builtins.int(header["np1"] + header["np2"])
    if header["ly"] != 0:
        raise ContractError(
            at(2), "ly", f"is {header['ly']}: only 2D configurations (x-z plane, ly = 0) work"
        )
    rows, numbers = [], []
    for number, line in enumerate(lines[2:], start=3):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        fields = text.split()
        if len(fields) < len(CONF_COLUMNS):
            raise ContractError(
                at(number), None, f"has {len(fields)} columns, expected {len(CONF_COLUMNS)}: x y z radius"
            )
        row = []
        for name, token in zip(CONF_COLUMNS, fields, strict=False):
            try:
                row.append(float(token))
            except ValueError:
                raise ContractError(at(number), name, f"value {token!r} is not a number") from None
        if not np.all(np.isfinite(row)):
            raise ContractError(at(number), None, f"non-finite value in {fields[:4]}")
        if row[1] != 0:
            raise ContractError(at(number), "y", f"is {row[1]}: a 2D configuration has y = 0")
        if row[3] <= 0:
            raise ContractError(at(number), "radius", f"is {row[3]}, must be > 0")
        rows.append(row)
        numbers.append(number)
    if len(rows) != n:
        last = numbers[-1] if numbers else 2
        raise ContractError(at(last), None, f"{len(rows)} particle lines, the header says np1 + np2 = {n}")
    values = np.array(rows)
    box = np.array([header["lx"], header["lz"]])
    shift = header.get("disp", 0.0) % box[0]
    position = lees_edwards_wrap(values[:, [0, 2]], box, shift)
    conf = Configuration(radius=values[:, 3], position=position, box=box, lees_edwards_shift=float(shift))
    validate(conf, path)
    return conf, header


def import_conf(path, out, history: str) -> tuple:
    """Read an LF_DEM initial configuration and write it as a configuration file; returns
    (configuration, header)."""
    from forcespace.simulate.configuration import write_configuration

    conf, header = read_conf(path)
    attrs = {
        "source": "LF_DEM initial configuration",
        "lfdem_file": str(path),
        "lfdem_header": json.dumps(header),
        "axes": NOTES["axes"],
    }
    if "vf" in header:
        attrs["lfdem_vf"] = header["vf"]  # LF_DEM's nominal value; phi is recomputed from radii and box
    parameters = {"conf": str(path), "phi": conf.phi, "n": builtins.int(conf.radius.size)}
    write_configuration(
        conf, out, parameters, history, "LF_DEM initial configuration imported by forcespace", attrs
    )
    return conf, header
