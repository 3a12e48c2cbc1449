"""LF_DEM's own stiffness rule (`contact_stiffness: lfdem`, simulate.stiffness.lfdem_adapted_kn),
the comparison rule of docs/jam_protocol.md."""

import io
import math

import numpy as np
import pytest

from forcespace.simulate.params import ModelParameters, RunParameters
from forcespace.simulate.run import simulate
from forcespace.simulate.stiffness import (
    LFDEM_AVERAGE_STRAIN,
    LFDEM_KN_BOUNDS,
    adapted_kn,
    lfdem_average,
    tuning,
)
from tests.support.lfdem import requires_sample
from tests.support.scripts import load_script

TARGET = 0.03


class Averager:
    """LF_DEM's Averager.h, transcribed: the recursion the closed form must equal."""

    def __init__(self, relaxation):
        self.x, self.norm, self.tau, self.previous = 0.0, 1.0, relaxation, 0.0

    def update(self, x, time):
        dt = time - self.previous
        if dt == 0:
            return
        etn = math.exp(-dt / self.tau)
        inv = 1 / dt if self.norm == 1 else self.norm / (dt * self.norm + etn)
        self.x = inv * (x * dt + etn * self.x / self.norm)
        self.norm, self.previous = inv, time


def test_lfdem_average_is_lfdems_recursion():
    """The closed-form weighted average over the stored series equals LF_DEM's recursive one,
    updated at the same strains (irregular steps, a start past 0), to round-off."""
    rng = np.random.default_rng(3)
    strain = 0.2 + np.cumsum(rng.uniform(0.002, 0.012, 120))
    x = rng.lognormal(0, 0.5, strain.size)
    avg = Averager(LFDEM_AVERAGE_STRAIN)
    for k, (g, v) in enumerate(zip(strain, x, strict=True)):
        avg.update(v, g)
        series = np.r_[0.01, 0.1, strain[: k + 1]]  # two samples before the start: not averaged
        values = np.r_[99.0, 99.0, x[: k + 1]]
        assert lfdem_average(series, values, 0.2) == pytest.approx(avg.x, rel=1e-12)


def _drive(q, kn0, strains, start=0.2):
    """kn under LF_DEM's rule for a planted force scale: at each sample the largest overlap is
    q / kn (linear springs, a packing that does not change)."""
    model = ModelParameters(contact_stiffness="lfdem", overlap_target=TARGET, kn_start_strain=start)
    ts, kn = {"strain": [], "max_overlap": [], "kn": []}, kn0
    for g in strains:
        ts["strain"].append(g)
        ts["max_overlap"].append(q / kn)
        ts["kn"].append(kn)
        if tuning(model, g, 1.0):
            kn = adapted_kn(model, kn, ts, production=100)
    return kn, ts


@pytest.mark.parametrize("q", [60.0, 300.0])
def test_lfdem_rule_brings_the_average_largest_overlap_to_the_target(q):
    """With a planted q = kn delta_max the rule's fixed point is kn = q / target (the average
    largest overlap on the target): from kn = 4000 (overlap q / 4000, 0.015 and 0.075 a) it gets
    there within 1e-6 after 1.8 strain (90 memory strains); a rule aimed elsewhere (the tuned
    rule's extreme, or none) would not."""
    strains = np.round(np.arange(0.01, 2.0 + 1e-9, 0.01), 10)
    kn, ts = _drive(q, 4000.0, strains)
    assert kn == pytest.approx(q / TARGET, rel=1e-6)
    assert ts["max_overlap"][-1] == pytest.approx(TARGET, rel=1e-6)
    assert all(k == 4000.0 for g, k in zip(ts["strain"], ts["kn"], strict=True) if g <= 0.2 + 1e-9), (
        "no step before 0.2"
    )


def test_lfdem_rule_first_step_overshoots_into_the_lower_bound():
    """LF_DEM's first adjustment relaxes over the strain since 0 (0.2 = 10 memory strains): with
    the target at a third of kn it lands at 10/3 - 9 = -5.7 kn, and the lower bound (1000 F0/a)
    catches it, as LF_DEM's own run does (kn = 1000 from strain 0.2, N = 500, phi = 0.80,
    sigma = 20, docs/jam_protocol.md)."""
    q = 0.01 * 4000.0  # overlap 0.01 at kn = 4000: target kn 1333
    strains = [0.1, 0.19, 0.2]
    kn, _ = _drive(q, 4000.0, strains[:2])
    assert kn == 4000.0  # before start_adjust
    kn, _ = _drive(q, 4000.0, strains)  # LF_DEM's first step comes at its output at strain 0.2
    assert kn == LFDEM_KN_BOUNDS[0]


def test_lfdem_rule_in_a_run_adapts_through_the_production():
    """A short run (N = 60, sigma = 50, where the rule's kn lies above its lower bound): kn is
    200 sigma up to strain 0.2, then LF_DEM's rule moves it in the transient and again in the
    production (it is not frozen, unlike the tuned rule), and kt stays kt_ratio kn."""
    model = ModelParameters(contact_stiffness="lfdem", overlap_target=TARGET)
    params = RunParameters(phi=0.76, sigma=50.0, n=60, strain=0.8, transient_strain=0.4, seed=2, model=model)
    ds = simulate(params, progress=io.StringIO())
    strain, kn = ds["strain"].values, ds["kn"].values
    assert np.all(kn[strain <= 0.2 - 1e-9] == 10000.0)
    production = strain >= 0.4
    assert np.unique(kn[production]).size > 10, "the rule keeps adapting in the production"
    assert np.all((kn >= LFDEM_KN_BOUNDS[0]) | (strain <= 0.2 + 1e-9))
    assert ds.attrs["kt"] == pytest.approx(0.5 * ds.attrs["kn"])


def _jam_protocol():
    return load_script("benchmarks/jam_protocol.py")


def _settings(params: str) -> dict:
    """LF_DEM's parameter file as it reads it: comments out, `key = value;` statements."""
    import re

    bare = re.sub(r"/\*.*?\*/", "", params, flags=re.S)
    found = {}
    for key, value in re.findall(r"(\w+)\s*=\s*([^;]+);", bare):
        found.setdefault(key, []).append(value.strip())
    return found


@requires_sample
def test_an_lfdem_continuation_holds_kn_and_kt_and_keeps_the_rest():
    """The parameters of an LF_DEM continuation (benchmarks/jam_protocol.py --resume): the rule off,
    kn and kt set once each to the stopped run's values in repulsion units, and every other setting
    the first part's, its comments intact."""
    jam = _jam_protocol()
    first = _settings(jam.lfdem_parameters(3.0, 3e-4))
    params = jam.lfdem_parameters(3.0, 3e-4, stiffness=(1297.75, 1000.0))
    assert params.count("/*") == params.count("*/")
    again = _settings(params)
    assert again.pop("kn") == ["1297.75r"] and again.pop("kt") == ["1000.0r"]
    assert again.pop("auto_determine_knkt") == ["false"]
    assert first.pop("auto_determine_knkt") == ["true"]
    first.pop("kn"), first.pop("kt"), first.pop("overlap_target")
    assert again == first and first["disp_max"] == ["0.0003"]
