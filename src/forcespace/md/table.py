"""LAMMPS `pair_style table` files for a central pair potential, cut and shifted.

The file is tabulated on a grid linear in r (keyword `R`) or in r^2 (`RSQ`) from r_min > 0 to
the cutoff r_c. Energies are shifted so that E(r_c) = 0 (LAMMPS's `pair_modify shift` does not
act on tables, so the shift lives in the file); forces F = -dV/dr are not shifted, so the force
jumps by F(r_c) at the cutoff (stated in the file header).

LAMMPS (`pair_style table linear N`) spline-interpolates the file onto its own N-point grid,
linear in r^2 from r_min^2 to r_c^2, and then interpolates E and F/r linearly in r^2. The error of
that last step, bounded by (delta r^2)^2 / 8 * max |d^2 y / d(r^2)^2|, dominates when the file
has at least as many points as the internal table: `linear_interpolation_bound` gives it.

The fitted potential is tabulated from `forcespace.potential.model.MODEL.energy_force` (V, F).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from forcespace.errors import ContractError
from forcespace.io import check_writable

SPACINGS = ("r", "rsq")


def grid(r_min: float, cutoff: float, n: int, spacing: str = "r") -> np.ndarray:
    """The n table radii from r_min to cutoff, evenly spaced in r or in r^2 (as LAMMPS computes them).

    r_min and cutoff in h*; returns (n,) radii in h*.
    """
    if spacing not in SPACINGS:
        raise ValueError(f"table spacing must be one of {SPACINGS}, got {spacing!r}")
    if not 0 < r_min < cutoff:
        raise ValueError(f"table range needs 0 < r_min < cutoff, got r_min={r_min}, cutoff={cutoff}")
    if n < 2:
        raise ValueError(f"a table needs at least 2 points, got {n}")
    i = np.arange(n)
    if spacing == "r":
        return r_min + i * (cutoff - r_min) / (n - 1)
    return np.sqrt(r_min**2 + i * (cutoff**2 - r_min**2) / (n - 1))


def tabulate(energy_force: Callable, r_min: float, cutoff: float, n: int, spacing: str = "r"):
    """Radii, shifted energies E = V - V(cutoff) and forces F of `energy_force(r) -> (V, F)`.

    Raises ValueError naming the first radius where V or F is not finite.

    r_min and cutoff in h*, energy_force maps r (n,) in h* to V (units of V*) and F (V*/h*); returns r, E, F,
    each (n,).
    """
    r = grid(r_min, cutoff, n, spacing)
    energy, force = (np.asarray(a, dtype=float) for a in energy_force(r))
    bad = ~(np.isfinite(energy) & np.isfinite(force))
    if bad.any():
        k = int(np.argmax(bad))
        raise ValueError(
            f"pair table: non-finite value at r = {r[k]:.6g} (row {k + 1}): E = {energy[k]}, F = {force[k]}"
        )
    v_cut, _ = (float(np.asarray(a).ravel()[0]) for a in energy_force(np.array([cutoff])))
    return r, energy - v_cut, force


def write_table(path, keyword: str, r, energy, force, spacing: str = "r", comments: str = "") -> Path:
    """Write one LAMMPS table section `keyword` (atomically); refuse non-finite values.

    r (n,) in h*, energy (n,) in units of V*, force (n,) in V*/h*.
    """
    path = check_writable(path)
    r, energy, force = (np.asarray(a, dtype=float) for a in (r, energy, force))
    for name, values in (("r", r), ("energy", energy), ("force", force)):
        bad = ~np.isfinite(values)
        if bad.any():
            k = int(np.argmax(bad))
            message = f"non-finite value {values[k]} in table row {k + 1} (r = {r[k]:.6g})"
            raise ContractError(path, name, message)
    if np.any(np.diff(r) <= 0) or r[0] <= 0:
        raise ContractError(path, "r", "table radii must be positive and increasing")
    flag = "R" if spacing == "r" else "RSQ"
    lines = [f"# {line}" for line in comments.splitlines()]
    lines += ["", keyword, f"N {len(r)} {flag} {r[0]:.16g} {r[-1]:.16g}", ""]
    rows = zip(r, energy, force, strict=True)
    lines += [f"{i + 1} {ri:.17g} {ei:.17g} {fi:.17g}" for i, (ri, ei, fi) in enumerate(rows)]
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(path)
    return path


def read_table(path, keyword: str):
    """Radii, energies and forces of section `keyword` of a LAMMPS table file, validated.

    Raises ContractError naming the file, the quantity and the row of the first bad value.

    Returns r (n,) in h*, energy (n,) in units of V*, force (n,) in V*/h*.
    """
    path = Path(path)
    if not path.exists():
        raise ContractError(path, None, "table file does not exist")
    lines = path.read_text().splitlines()
    try:
        start = next(k for k, line in enumerate(lines) if line.strip() == keyword)
    except StopIteration:
        raise ContractError(path, keyword, "table keyword not found") from None
    header = lines[start + 1].split()
    if len(header) < 2 or header[0] != "N":
        raise ContractError(path, keyword, f"expected 'N n ...' after the keyword, got {lines[start + 1]!r}")
    n = int(header[1])
    rows = [line.split() for line in lines[start + 2 :] if line.strip() and not line.startswith("#")][:n]
    if len(rows) != n or any(len(row) != 4 for row in rows):
        raise ContractError(path, keyword, f"expected {n} rows of 'index r energy force'")
    data = np.array([[float(v) for v in row[1:]] for row in rows])
    for col, name in enumerate(("r", "energy", "force")):
        bad = ~np.isfinite(data[:, col])
        if bad.any():
            k = int(np.argmax(bad))
            raise ContractError(path, name, f"non-finite value {data[k, col]} in table row {k + 1}")
    return data[:, 0], data[:, 1], data[:, 2]


def linear_interpolation_bound(energy_force: Callable, r, r_min: float, cutoff: float, n_internal: int):
    """Bounds on |E_lammps - E| and |F_lammps - F| at radii r for `pair_style table linear n_internal`.

    LAMMPS interpolates E and F/r linearly in u = r^2 on n_internal points; the error of linear
    interpolation is at most (delta u)^2 / 8 * max |y''(u)| over the enclosing interval. The second
    derivatives are evaluated by finite differences on a fine sub-grid of each interval.

    r (k,), r_min and cutoff in h*, energy_force as for `tabulate`; returns two (k,) bounds, in units of V*
    and V*/h*.
    """
    r = np.atleast_1d(np.asarray(r, dtype=float))
    du = (cutoff**2 - r_min**2) / (n_internal - 1)
    k = np.clip(np.floor((r**2 - r_min**2) / du).astype(int), 0, n_internal - 2)
    lo = r_min**2 + k * du
    sub = lo[:, None] + du * np.linspace(0.0, 1.0, 9)[None, :]
    h = du / 8.0
    u = np.concatenate([sub - h, sub, sub + h], axis=1).clip(min=r_min**2 * 0.999)
    energy, force = energy_force(np.sqrt(u))
    fr = force / np.sqrt(u)
    m = sub.shape[1]

    def second(y):
        return np.abs(y[:, 2 * m :] - 2.0 * y[:, m : 2 * m] + y[:, :m]) / h**2

    bound_e = du**2 / 8.0 * second(energy).max(axis=1)
    bound_f = du**2 / 8.0 * second(fr).max(axis=1) * r
    return bound_e, bound_f
