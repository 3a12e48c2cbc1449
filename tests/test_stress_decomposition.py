"""LF_DEM's stress decomposition (forcespace.simulate.lfdem.stress.lfdem_stress_parts) against LF_DEM.

LF_DEM books a touching pair's lubrication (its contact dashpot, of the same resistance) as a force
dipole under "contact", and gives each velocity component the lubrication stresslet of the lubricated
pairs only. The checks: the two formulas a touching pair's stress can be written in agree exactly at
contact (so the model is the same and only the bookkeeping differs), the four parts add up to the
total, they equal ours where nothing touches, and at LF_DEM's own configurations (the sample run's
snapshots, with LF_DEM's spring forces) they reproduce LF_DEM's st_ file part by part.
"""

import io
import math

import numpy as np
import pytest

from forcespace.simulate import lubrication as lub
from forcespace.simulate.dataset import read_sim, snapshot
from forcespace.simulate.lfdem.stress import LFDEM_PARTS, snapshot_lfdem_stress
from forcespace.simulate.params import IntegratorParameters, ModelParameters, RunParameters
from forcespace.simulate.run import simulate


def _dipole(d, f):
    return np.array([d[0] * f[0], 0.5 * (d[0] * f[1] + d[1] * f[0]), d[1] * f[1]])


@pytest.mark.parametrize("a0, a1", [(1.0, 1.0), (1.0, 1.4), (1.4, 1.0), (1.4, 1.4)])
def test_touching_pair_stresslet_is_its_lubrication_dipole(a0, a1):
    """At r = a_i + a_j the leading-order Jeffrey-Onishi functions satisfy, for any motion,
    S^GU_i + S^GU_j = sym(d f_i) (f_i the pair's lubrication force on i, d = r_j - r_i) with the
    physical Y^H rotation term, R_FE : E = -R_FU U_inf (U_inf the imposed flow at the centres) and
    S(E)_i + S(E)_j = sym(d (-R_FU U_inf)_i): LF_DEM's dashpot dipole -r F equals our stresslets."""
    rng = np.random.default_rng(7)
    c = lub.pair_coefficients(a0, a1)
    sq, lg = lub.gap_functions(0.0, 1e-3, 0.5, False, True)
    blocks = np.empty((4, 3, 3))
    for _ in range(5):
        th = rng.uniform(0, 2 * math.pi)
        nx, ny = math.cos(th), math.sin(th)
        d = (a0 + a1) * np.array([nx, ny])
        lub.pair_blocks(c, sq, lg, nx, ny, blocks)
        vi, vj = rng.normal(size=3), rng.normal(size=3)
        f_i = -(blocks[0] @ vi + blocks[1] @ vj)
        s = np.array(lub.stresslet_velocity(c, sq, lg, nx, ny, vi, vj, 6))
        ref = _dipole(d, f_i)
        assert np.allclose(s[:3] + s[3:], ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())
        # imposed simple shear u = y e_x, omega = -1/2 at unit rate, i at the origin
        u_i, u_j = np.array([0.0, 0.0, -0.5]), np.array([d[1], 0.0, -0.5])
        g_i = -(blocks[0] @ u_i + blocks[1] @ u_j)
        g_j = -(blocks[2] @ u_i + blocks[3] @ u_j)
        fe = np.array(lub.strain_forces(c, sq, lg, nx, ny))
        assert np.allclose(fe, np.r_[g_i, g_j], rtol=1e-12, atol=1e-12 * np.abs(fe).max())
        se = np.array(lub.stresslet_strain(c, sq, lg, nx, ny))
        ref = _dipole(d, g_i)
        assert np.allclose(se[:3] + se[3:], ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())


@pytest.fixture(scope="module")
def lfdem_import(lfdem_sim):
    return read_sim(lfdem_sim)


def test_lfdem_parts_at_lfdem_configurations(lfdem_import):
    """Each snapshot of LF_DEM's sample (phi = 0.78, sigma = 2; strains 0 to 2.5, up to 361
    contacts) re-evaluated in our model with LF_DEM's spring forces: the shear rate within 1 % and
    each of LF_DEM's parts (contact, dashpot, hydro, repulsion; xx, xy, yy) within 1 % of the imposed
    stress of LF_DEM's st_ row at that strain. The files print 6 digits: a position error of 1e-4 a
    moves a spring force by kn abar 1e-4 ~ 0.05 F0, about 0.3 % of the stress on 300 contacts.
    LF_DEM's rotation stresslet uses Y^M (model option rotation_stresslet = YM)."""
    ds = lfdem_import
    strain = ds["strain"].values
    model = ModelParameters(rotation_stresslet="YM")
    worst = 0.0
    for k in range(ds.sizes["snapshot"]):
        s = snapshot(ds, k)
        row = int(np.argmin(np.abs(strain - s.strain)))
        assert abs(strain[row] - s.strain) < 1e-9
        out = snapshot_lfdem_stress(s, ds["radius"].values, 2.0, model)
        assert out["shear_rate"] == pytest.approx(ds["shear_rate"].values[row], rel=1e-2)
        for part in LFDEM_PARTS:
            ref = ds[f"lfdem_stress_{part}"].values[row]
            diff = np.abs(out["lfdem"][part] - ref).max()
            worst = max(worst, diff)
            assert diff < 0.02, (s.strain, part, out["lfdem"][part], ref)
    assert worst > 0  # the comparison ran on contacts (a stale all-zero part would pass trivially)


@pytest.fixture(scope="module")
def dense_run():
    """phi = 0.8, sigma = 10, N = 150, implicit springs: contacts within a few percent strain."""
    p = RunParameters(
        phi=0.8, sigma=10.0, n=150, strain=0.05, transient_strain=0.0, sample_interval=0.005,
        snapshot_interval=0.01, integrator=IntegratorParameters(),
    )  # fmt: skip
    return simulate(p, progress=io.StringIO())


def test_parts_add_up_and_reproduce_the_step(dense_run):
    """Re-evaluated from a stored snapshot (springs from the stored contact forces, which include
    the implicit step's increment), the explicit evaluation has the step's non-affine velocities
    (the stored body force is -a_i v_i) and the imposed stress; LF_DEM's four parts add up to it
    and its repulsion and hydro + dashpot differ from ours by the touching pairs' lubrication only."""
    ds = dense_run
    radius = ds["radius"].values
    checked = 0
    for k in range(1, ds.sizes["snapshot"]):
        s = snapshot(ds, k)
        if not np.any(s.contact_state > 0):
            continue
        out = snapshot_lfdem_stress(s, radius, 10.0)
        v = out["velocity"][:, :2]
        body = -radius[:, None] * v
        assert np.allclose(body, s.body_force, rtol=0, atol=1e-7 * np.abs(s.body_force).max())
        parts = out["lfdem"]
        total = sum(parts[p] for p in LFDEM_PARTS)
        assert np.allclose(total, parts["total"], rtol=0, atol=1e-10 * np.abs(parts["total"]).max())
        assert parts["total"][1] == pytest.approx(10.0, rel=1e-10)
        ours = out["ours"]
        assert np.allclose(ours["hydro"] + ours["repulsive"] + ours["contact"], parts["total"], atol=1e-9)
        # contact absorbs the touching pairs' lubrication: LF_DEM's contact exceeds ours in xy
        assert parts["contact"][1] > ours["contact"][1]
        assert parts["hydro"][1] + parts["dashpot"][1] < ours["hydro"][1]
        checked += 1
    assert checked >= 2


def test_without_contacts_the_parts_are_ours(lfdem_import):
    """LF_DEM's first snapshot has no contact: contact and dashpot vanish, hydro and repulsion
    are our parts exactly (and LF_DEM's, as the parity test shows)."""
    ds = lfdem_import
    s = snapshot(ds, 0)
    assert not np.any(s.contact_state > 0)
    out = snapshot_lfdem_stress(s, ds["radius"].values, 2.0)
    parts, ours = out["lfdem"], out["ours"]
    assert np.all(parts["contact"] == 0) and np.all(parts["dashpot"] == 0)
    assert np.allclose(parts["hydro"], ours["hydro"], rtol=1e-12, atol=1e-14)
    assert np.allclose(parts["repulsion"], ours["repulsive"], rtol=1e-12, atol=1e-14)
