"""Parity with LF_DEM (the C++ code the paper's data came from) on its sample run.

Started from the sample's first snapshot (phi = 0.78, sigma/sigma0 = 2, N = 500), the first
evaluation's shear rate and stress parts must match LF_DEM's first data line within 1%: this
fixes the model and the normalisations (stresses 6 pi (dipoles + stresslets) / (Lx Lz) + solvent).
"""

import glob
import gzip
import io

import numpy as np
import pytest

from forcespace.simulate import evaluate_configuration
from forcespace.simulate.params import IntegratorParameters, ModelParameters, RunParameters
from tests.support.lfdem import lfdem_sample, requires_sample

pytestmark = requires_sample  # every test starts from the sample's first snapshot
SAMPLE = lfdem_sample()
L = 51.6458


def _rows(stem, first_block_only):
    rows, started = [], False
    with gzip.open(glob.glob(str(SAMPLE / f"{stem}_*.dat.gz"))[0], "rt") as fh:
        for line in fh:
            if line.startswith("#"):
                if started and first_block_only:
                    break
                continue
            if line.strip():
                started = True
                rows.append([float(x) for x in line.split()])
    return np.array(rows)


def first_snapshot():
    """(radius, box, positions in [0, L)^2, shift): LF_DEM's x-z plane is our x-y."""
    par = _rows("par", True)
    return par[:, 1], np.array([L, L]), np.c_[par[:, 2] + L / 2, par[:, 4] + L / 2], 0.0


@pytest.mark.parametrize("rotation_stresslet, tol", [("YH", 1e-2), ("YM", 1e-3)])
def test_first_step_matches_lfdem(rotation_stresslet, tol):
    data = _rows("data", False)
    st = _rows("st", False)
    gd, eta, eta_hydro, eta_rep = data[0, 2], data[0, 3], data[0, 6], data[0, 7]
    radius, box, pos, shift = first_snapshot()
    res = evaluate_configuration(
        radius, box, pos, shift, 2.0, ModelParameters(rotation_stresslet=rotation_stresslet)
    )
    g = res["shear_rate"]
    assert g == pytest.approx(gd, rel=tol)
    assert res["viscosity"] == pytest.approx(eta, rel=tol)
    assert res["stress_hydro"][1] / g == pytest.approx(eta_hydro, rel=tol)
    assert res["stress_repulsive"][1] / g == pytest.approx(eta_rep, rel=tol)
    # full tensors (LF_DEM columns xx, xy, xz, yz, yy, zz; its z is our y)
    for cols, part in ((slice(21, 27), "stress_hydro"), (slice(27, 33), "stress_repulsive")):
        ref = st[0, cols][[0, 2, 5]]
        assert res[part] == pytest.approx(ref, rel=tol, abs=tol * np.abs(ref).max())
    # imposed stress recovered
    assert res["stress"][1] == pytest.approx(2.0, rel=1e-12)


@pytest.mark.slow
def test_first_strain_follows_lfdem_shear_rate():
    """From the same snapshot, the shear rate over the first 0.3 strain follows LF_DEM's series:
    the mean over each 0.1 window agrees within LF_DEM's own steady-state fluctuation (std of
    its shear rate after strain 1), which is what a chaotic trajectory can promise."""
    from forcespace.simulate.run import simulate

    data = _rows("data", False)
    params = RunParameters(
        phi=0.78,
        sigma=2.0,
        strain=0.3,
        transient_strain=10.0,
        sample_interval=0.01,
        integrator=IntegratorParameters(),
    )
    ds = simulate(params, initial=first_snapshot(), progress=io.StringIO())
    ours_strain, ours = ds["strain"].values, ds["shear_rate"].values
    fluct = data[data[:, 1] > 1.0, 2].std()
    for lo in (0.0, 0.1, 0.2):
        a = ours[(ours_strain >= lo) & (ours_strain < lo + 0.1)].mean()
        b = data[(data[:, 1] >= lo) & (data[:, 1] < lo + 0.1), 2].mean()
        assert abs(a - b) < fluct, (lo, a, b, fluct)
