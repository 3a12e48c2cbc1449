"""Pair tables for LAMMPS: the model, the file, and what LAMMPS makes of it.

The table must reproduce the analytic V (cut and shifted) and F = -dV/dr at radii off its grid
within the error of LAMMPS's linear interpolation in r^2, as read back with `pair_write`; that
error must fall as the square of the grid spacing; non-finite values are refused by name.
"""

import subprocess

import numpy as np
import pytest

from forcespace.errors import ContractError
from forcespace.md.runner import run_lammps
from forcespace.md.table import grid, linear_interpolation_bound, read_table, tabulate, write_table
from forcespace.potential.model import MODEL
from tests.support.potentials import KNOWN

R_MIN, CUTOFF = 0.6, 4.0


def _model(r):
    return MODEL.energy_force(r, **KNOWN)


def test_tabulated_pair_is_the_model_and_minus_its_derivative():
    """The (V, F) pair the table is made of is the model's V and -dV/dr, exactly, and F = -dV/dr
    against a central difference."""
    r = np.linspace(0.7, 4.5, 301)
    v, f = _model(r)
    np.testing.assert_array_equal(v, MODEL.V(r, **KNOWN))
    np.testing.assert_array_equal(f, -MODEL.dV_dh(r, **KNOWN))
    np.testing.assert_array_equal(f, MODEL.force(r, **KNOWN))
    h = 1e-5
    numeric = -(_model(r + h)[0] - _model(r - h)[0]) / (2 * h)
    # central difference error h^2/6 |V'''|; |V'''| < 1e6 on [0.7, 4.5] for these parameters
    np.testing.assert_allclose(f, numeric, atol=1e6 * h**2 / 6 + 1e-8)
    # the LJ part alone: minimum -eps at 2^(1/6) s
    v_lj, f_lj = MODEL.energy_force(2 ** (1 / 6), 1.0, 1.0, 0.0, 2.0, 0.3)
    assert v_lj == pytest.approx(-1.0, abs=1e-14) and f_lj == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("spacing", ["r", "rsq"])
def test_table_file_is_cut_and_shifted_and_round_trips(tmp_path, spacing):
    r, e, f = tabulate(_model, R_MIN, CUTOFF, 500, spacing)
    np.testing.assert_allclose(r, grid(R_MIN, CUTOFF, 500, spacing))
    assert e[-1] == 0.0 and r[0] == pytest.approx(R_MIN) and r[-1] == pytest.approx(CUTOFF)
    v, force = _model(r)
    np.testing.assert_allclose(e, v - _model(np.array([CUTOFF]))[0][0], rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(f, force, rtol=1e-14)
    path = write_table(tmp_path / "pair.table", "K", r, e, f, spacing, "comment\nsecond line")
    r2, e2, f2 = read_table(path, "K")
    np.testing.assert_array_equal(r2, r)
    np.testing.assert_array_equal(e2, e)
    np.testing.assert_array_equal(f2, f)
    assert f"N 500 {'R' if spacing == 'r' else 'RSQ'}" in path.read_text()


def _pair_write(tmp_path, table, n_internal, r_lo, r_hi, m):
    (tmp_path / "in.pw").write_text(
        f"""units lj
dimension 2
atom_style atomic
region box block 0 20 0 20 -0.5 0.5
create_box 1 box
mass 1 1.0
pair_style table linear {n_internal}
pair_coeff 1 1 {table} K {CUTOFF}
pair_write 1 1 {m} r {r_lo} {r_hi} {table}.pw PW
"""
    )
    run_lammps(tmp_path / "in.pw", tmp_path / "log.pw", cwd=tmp_path)
    rows = [line.split() for line in (tmp_path / f"{table}.pw").read_text().splitlines()]
    data = np.array([row for row in rows if len(row) == 4 and not row[0].startswith("#")], dtype=float)
    return data[:, 1], data[:, 2], data[:, 3]


@pytest.mark.parametrize("spacing", ["rsq", "r"])
def test_lammps_reproduces_v_and_f_within_interpolation_error(tmp_path, spacing):
    """pair_write at 1777 radii off both grids against the analytic model.

    With an RSQ file of n points LAMMPS's internal nodes are the file nodes, so the error is that of
    linear interpolation in r^2 alone; with an R file the spline onto the internal nodes adds at
    most the linear-interpolation error of the file grid (bounded the same way, in r).
    """
    n = 1000
    r, e, f = tabulate(_model, R_MIN, CUTOFF, n, spacing)
    write_table(tmp_path / "pair.table", "K", r, e, f, spacing)
    rr, e_l, f_l = _pair_write(tmp_path, "pair.table", n, R_MIN + 0.0123, CUTOFF - 0.0071, 1777)
    v, force = _model(rr)
    v = v - _model(np.array([CUTOFF]))[0][0]
    bound_e, bound_f = linear_interpolation_bound(_model, rr, R_MIN, CUTOFF, n)
    if spacing == "r":
        # file grid in r: the same bound with u = r (spacing dr, second derivative in r)
        dr = (CUTOFF - R_MIN) / (n - 1)
        k = np.clip(((rr - R_MIN) / dr).astype(int), 0, n - 2)
        sub = R_MIN + (k[:, None] + np.linspace(0, 1, 9)[None, :]) * dr
        h = dr / 8
        d2e = np.abs(_model(sub + h)[0] - 2 * _model(sub)[0] + _model(sub - h)[0]) / h**2
        d2f = np.abs(_model(sub + h)[1] - 2 * _model(sub)[1] + _model(sub - h)[1]) / h**2
        bound_e = bound_e + dr**2 / 8 * d2e.max(axis=1)
        bound_f = bound_f + dr**2 / 8 * d2f.max(axis=1)
    roundoff = 1e-12 * (1 + np.abs(force))
    assert np.all(np.abs(e_l - v) <= bound_e + 1e-12 * (1 + np.abs(v)))
    assert np.all(np.abs(f_l - force) <= bound_f + roundoff)
    # the check has teeth: the errors are a sizeable part of the bound, not zero
    assert np.median(np.abs(f_l - force) / bound_f) > 0.1


def test_interpolation_error_falls_as_grid_spacing_squared(tmp_path):
    errors = []
    for n in (500, 1000):
        r, e, f = tabulate(_model, R_MIN, CUTOFF, n, "rsq")
        write_table(tmp_path / f"t{n}.table", "K", r, e, f, "rsq")
        rr, _, f_l = _pair_write(tmp_path, f"t{n}.table", n, 1.0, 3.9, 997)
        errors.append(np.abs(f_l - _model(rr)[1]).max())
    # linear interpolation: error ~ (delta r^2)^2, and delta halves (n - 1 = 499 -> 999)
    assert errors[0] / errors[1] == pytest.approx((999 / 499) ** 2, rel=0.25)


def test_non_finite_values_are_refused_with_their_radius(tmp_path):
    def bad(r):
        v, f = _model(r)
        return np.where(np.abs(r - 2.0) < 0.01, np.nan, v), f

    with pytest.raises(ValueError, match=r"non-finite value at r = 2 \(row 141\)"):
        tabulate(bad, R_MIN, CUTOFF, 341, "r")
    r, e, f = tabulate(_model, R_MIN, CUTOFF, 100, "r")
    f[7] = np.inf
    with pytest.raises(ContractError, match=r"pair\.table.*'force'.*row 8"):
        write_table(tmp_path / "pair.table", "K", r, e, f)
    assert not (tmp_path / "pair.table").exists()
    # a table file edited by hand: the reader names file, quantity and row
    good = write_table(tmp_path / "good.table", "K", r, e, np.nan_to_num(f, posinf=1.0))
    lines = good.read_text().splitlines()
    k = next(i for i, line in enumerate(lines) if line.startswith("12 "))
    lines[k] = "12 " + " ".join(lines[k].split()[1:3]) + " nan"
    good.write_text("\n".join(lines) + "\n")
    with pytest.raises(ContractError, match=r"good\.table.*'force'.*row 12"):
        read_table(good, "K")


def test_bad_grids_are_refused():
    with pytest.raises(ValueError, match="r_min"):
        grid(0.0, 4.0, 10)
    with pytest.raises(ValueError, match="spacing"):
        grid(0.5, 4.0, 10, "log")
    with pytest.raises(ValueError, match="at least 2"):
        grid(0.5, 4.0, 1)


def test_pair_write_helper_needs_lammps():
    """The LAMMPS binary of the pinned wheel is there (the tests above rely on it)."""
    from forcespace.md.runner import find_lmp, lammps_env

    out = subprocess.run([find_lmp(), "-h"], capture_output=True, text=True, env=lammps_env(), timeout=60)
    assert "pair_style" in out.stdout or "Large-scale Atomic/Molecular" in out.stdout
