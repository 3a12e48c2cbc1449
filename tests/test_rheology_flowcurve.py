"""Flow-curve averages of one run: the time-averaged shear rate is total strain / total time for any
sampling of a shear rate that fluctuates between samples; the transient is discarded; flags."""

import numpy as np
import pytest

from forcespace.errors import ContractError
from forcespace.io import write_dataset
from forcespace.rheology.flowcurve import STATUS_FEW_SAMPLES, state_point_averages
from forcespace.rheology.synthetic import ar1
from forcespace.simulate.dataset import TIMESERIES, build_sim_dataset, read_timeseries


def _run(strain, time, shear_rate, sigma=2.0, jammed=0):
    n = len(strain)
    ts = {name: np.zeros(n) for name in TIMESERIES}
    ts.update(strain=strain, time=time, shear_rate=shear_rate, stress_xy=np.full(n, sigma))
    attrs = {"phi": 0.78, "sigma": sigma, "N": 2, "jammed": jammed}
    return build_sim_dataset(ts, [], np.ones(2), attrs, {}, 0, "test")


def test_time_average_with_irregular_samples_of_a_fluctuating_rate():
    """A shear rate on a fine time grid (the integrator's steps), recorded at irregular steps: the sampled
    values alone do not give the time average (a step crossing a strain mark is likelier when gammadot is
    high), the strain and time columns give it exactly."""
    rng = np.random.default_rng(11)
    gd_fine = np.exp(0.8 * ar1(400_000, 0.5, rng))  # intermittent: fluctuates faster than the sampling
    t_fine = np.arange(gd_fine.size) * 0.01
    strain_fine = np.concatenate([[0.0], np.cumsum(gd_fine[:-1] * 0.01)])
    # recorded at the first step past every 0.05 of strain, as a simulator does: irregular in strain and time
    idx = np.unique(np.searchsorted(strain_fine, np.arange(0.05, strain_fine[-1], 0.05)))
    ds = _run(strain_fine[idx], t_fine[idx], gd_fine[idx])
    transient = 20.0
    res = state_point_averages(ds, transient)
    keep = strain_fine[idx] > transient
    s, t = strain_fine[idx][keep], t_fine[idx][keep]
    exact = (s[-1] - s[0]) / (t[-1] - t[0])
    assert res["shear_rate"] == pytest.approx(exact, rel=1e-12)
    assert res["n_samples"] == keep.sum()
    assert "increments" in res["weighting_rule"]
    # the recorded instantaneous values are a strain- and step-biased sample of the rate
    assert abs(np.mean(gd_fine[idx][keep]) - exact) > 10 * res["shear_rate_err"]
    # the error is the block error of the interval rates, consistent with the scatter of halves
    halves = [(s[m] - s[a]) / (t[m] - t[a]) for a, m in ((0, len(s) // 2), (len(s) // 2, -1))]
    assert abs(halves[0] - halves[1]) < 5 * np.sqrt(2) * res["shear_rate_err"]


def test_flags_and_bad_attributes():
    n = 50
    strain = np.linspace(0, 1.0, n)
    ds = _run(strain, strain / 0.5, np.full(n, 0.5), jammed=1)
    res = state_point_averages(ds, 0.9)
    assert res["status"] & 1 and res["status"] & STATUS_FEW_SAMPLES  # jammed, 5 samples after 0.9
    res = state_point_averages(ds, 2.0)  # nothing after the transient
    assert res["n_samples"] == 0 and res["status"] == 1 | STATUS_FEW_SAMPLES
    ds.attrs["sigma"] = -1.0
    with pytest.raises(ContractError, match="sigma = -1.0"):
        state_point_averages(ds, 0.1, path="x.nc")
    with pytest.raises(ContractError, match="transient_strain must be >= 0"):
        state_point_averages(_run(strain, strain, np.ones(n)), -1.0)


def test_time_series_reader_names_file_and_variable(tmp_path):
    n = 20
    strain = np.linspace(0, 1.0, n)
    path = write_dataset(_run(strain, strain, np.ones(n)).drop_vars("pressure"), tmp_path / "bad.nc")
    with pytest.raises(ContractError, match=r"bad.nc: variable 'pressure': is missing"):
        read_timeseries(path)
    (tmp_path / "junk.nc").write_text("not netCDF")
    with pytest.raises(ContractError, match="junk.nc: not a readable netCDF file"):
        read_timeseries(tmp_path / "junk.nc")
    good = write_dataset(_run(strain, strain, np.ones(n)), tmp_path / "good.nc")
    ds = read_timeseries(good)
    assert "position" not in ds and ds.attrs["phi"] == 0.78 and ds.sizes["sample"] == n
