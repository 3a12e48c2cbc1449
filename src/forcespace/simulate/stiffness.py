"""The tuned contact stiffness (docs/contact_model.md "The tuned rule") and the production overlaps.

The paper tunes kn per state point so that the largest overlap stays below 3 % of a. LF_DEM's
scheme (System::adjustContactModelParameters, `auto_determine_knkt`) relaxes kn, once per output
interval after the strain `start_adjust`, toward

    kn_target = <kn> <delta_max> / overlap_target,    dkn = (kn_target - kn) dgamma / memory_strain_k

with <.> exponential averages of the instantaneous largest overlap delta_max over 0.01 strain.
That aims the *typical* largest overlap at the target, so the production run's largest overlap
(the extreme of delta_max over the whole production strain) ends well above it: at (0.78, 2),
N = 200, the largest of 300 production samples was 1.9 times their mean (docs/contact_model.md).
The rule here keeps LF_DEM's relaxation and aims the production's largest overlap instead. With
linear springs every overlap is F_n / (kn abar), so q = kn delta_max is a force scale that does not
depend on kn (to the extent the packing does not).

The estimator (the rule's second version, chosen by a seed scan: benchmarks/tuned_rule.py):
block maxima. The trailing kn_window_strain (0.6) of the transient is cut into blocks of
OVERLAP_STRAIN (0.01 strain, LF_DEM's averaging strain `memory_strain_avg`), aligned on multiples
of it, and each block's largest q is one value. The production's largest q is the largest of
n = production strain / OVERLAP_STRAIN such values. Blocks are defined on strain, so neither n nor
the values depend on how densely a run is sampled (with dense samples a block's value is the
largest of its samples, as the production's largest overlap is the largest of all its samples).
The block maxima are fitted with Gumbel's law by the method of moments (scale beta = sqrt(6) s /
pi, location mu = mean - 0.5772 beta, s their standard deviation), and the BOUND_QUANTILE (0.9)
quantile of the largest of n of them,

    x = mu + beta y,   y = ln n - ln(-ln 0.9)   (6.86 for n = 100),

would be the bound, were the fit exact. It is not: the window holds about 60 blocks. The standard
error of x by the method of moments (Kite's formula, independent blocks) is
se = s sqrt((1 + 1.1396 K + 1.1 K^2) / m), K = (y - 0.5772) sqrt(6) / pi, m the number of blocks
(0.74 s for m = 60, against x - mean = 4.9 s). The rule puts the one-sided 95 % upper confidence
limit of x on the target:

    kn_target = (x + CONFIDENCE_Z se) / overlap_target,   CONFIDENCE_Z = 1.645

Why this one (N = 100, strain 2, transient 1, 40 seeds at each of (0.76, 1) and (0.78, 5)): the
first version (mean + z std of the trailing 0.4 strain's samples, z from Gaussian q) ended above
the target in 18 of 40 and 9 of 35 flowing runs. Gumbel's exponential tail follows q's heavy tail
and the margin takes the fit's sampling error; over a 0.4 window that gave 10 of 40 and 3 of 34,
over 0.6 5 of 40 and 1 of 31 (6 of 71, consistent with one in ten), median 0.68 x target at both.
The whole transient (from kn_start_strain) would include the start's different overlaps (from
kn = 200 sigma and the random packing): evaluated on the first version's time series, without
the margin, its median at (0.76, 1) was 0.46 x target. The rule does not make a run predictable:
at N = 100 the production's largest overlap still ranges over 0.3-1.6 x target between seeds, a
third of the runs end below 0.6 x target, and q is not independent of kn (in the first version's
runs at (0.76, 1) the mean of q went about as kn^0.25 from the start to the production, which
mixes kn's effect with the packing's), so the estimate feeds back on itself. Nor are the blocks
independent (lag-1 autocorrelation of a window's block maxima, median over the scan's runs: 0.96
at (0.76, 1), 0.89 at (0.78, 5)), so Kite's error is a lower bound and 1.645 of it a margin
chosen by the scan, not derived. docs/contact_model.md has the tables.

kn (and kt = kt_ratio kn) adapts at every time-series sample from kn_start_strain to the end of the
transient, and is frozen for the production strain, so the production run has one model. The
schedule is in strain and the state is the run's time series (kn is one), so a resumed run adapts
exactly as an uninterrupted one.
"""

from __future__ import annotations

import bisect
import math

import numpy as np

from forcespace.simulate.params import ModelParameters

#: strain over which the largest overlap counts as one value (LF_DEM's memory_strain_avg): the block
#: of the block maxima, and the unit in which n counts the production strain
OVERLAP_STRAIN = 0.01


def production_values(strain: float, transient_strain: float) -> int:
    """n of the estimate: the production strain in units of OVERLAP_STRAIN. Strains dimensionless
    (gammadot0 t)."""
    return max(1, math.floor((strain - transient_strain) / OVERLAP_STRAIN + 1e-9))


#: the production's largest overlap is a random variable: the rule puts this quantile of it on the
#: target (the target is a bound, not an aim)
BOUND_QUANTILE = 0.9

#: the bound is the fitted quantile plus this many of its standard errors: the one-sided 95 % upper
#: confidence limit (the normal 0.95 quantile)
CONFIDENCE_Z = 1.645


def block_maxima(strain, q) -> np.ndarray:
    """The largest q in each block of OVERLAP_STRAIN strain (blocks aligned on its multiples) that
    holds a sample, in strain order; `strain` increasing.

    strain (n,) dimensionless, q (n,) in any units (overlaps: a); returns (blocks,) in q's units.
    """
    strain, q = np.asarray(strain, float), np.asarray(q, float)
    if len(q) == 0:
        return q
    block = np.floor(strain / OVERLAP_STRAIN + 1e-9).astype(np.int64)
    starts = np.concatenate(([0], np.flatnonzero(np.diff(block)) + 1))
    return np.maximum.reduceat(q, starts)


def gumbel_bound(x, n: int) -> float:
    """The bound on the largest of n values of which `x` are a sample (block maxima): the
    BOUND_QUANTILE quantile of the largest of n Gumbel values fitted to x by moments, plus
    CONFIDENCE_Z standard errors of that quantile (Kite's formula). The largest of x when x has
    fewer than 2 values or n < 2.

    x (blocks,) in any units (overlaps: a); the bound in those units.
    """
    x = np.asarray(x, float)
    m = len(x)
    if m < 2 or n < 2:
        return float(x.max())
    s = float(x.std(ddof=1))
    beta = math.sqrt(6) * s / math.pi
    y = math.log(n) - math.log(-math.log(BOUND_QUANTILE))
    quantile = float(x.mean()) + beta * (y - np.euler_gamma)
    k = (y - np.euler_gamma) * math.sqrt(6) / math.pi
    se = s * math.sqrt((1 + 1.1396 * k + 1.1 * k * k) / m)
    return quantile + CONFIDENCE_Z * se


def tuning(model: ModelParameters, strain: float, transient_strain: float) -> bool:
    """Whether kn adapts at a sample taken at `strain`: the tuned rule in the transient, LF_DEM's
    for the whole run past kn_start_strain (as LF_DEM adjusts past start_adjust). The strain is
    dimensionless (gammadot0 t)."""
    if model.contact_stiffness == "lfdem":
        return strain > model.kn_start_strain - 1e-9
    return model.contact_stiffness == "tuned" and model.kn_start_strain <= strain < transient_strain


#: LF_DEM's Averager relaxation strain (memory_strain_avg) and the bounds it keeps kn in (its
#: min_kn_auto_det and max_kn_auto_det defaults, F0/a)
LFDEM_AVERAGE_STRAIN = OVERLAP_STRAIN
LFDEM_KN_BOUNDS = (1.0e3, 1.0e6)


def lfdem_average(strain, x, start: float) -> float:
    """LF_DEM's Averager over the samples past `start`: sum x_i w_i / sum w_i with
    w_i = dg_i exp(-(g_n - g_i) / LFDEM_AVERAGE_STRAIN), dg_i the strain since the previous
    sample past `start` (for the first, its strain: LF_DEM's previous time starts at 0). The
    samples more than 40 relaxation strains back (weights below e^-40) are left out, which keeps
    a step's cost bounded in a long run.

    strain (n,) dimensionless, x (n,) in any units; the average in those units.
    """
    strain, x = np.asarray(strain, float), np.asarray(x, float)
    first = bisect.bisect_right(strain.tolist(), start - 1e-9)
    cut = bisect.bisect_left(strain.tolist(), strain[-1] - 40 * LFDEM_AVERAGE_STRAIN)
    k = max(first, cut)
    g = strain[k:]
    previous = strain[k - 1] if k > first else 0.0
    dg = np.diff(np.r_[previous, g])
    w = dg * np.exp(-(g[-1] - g) / LFDEM_AVERAGE_STRAIN)
    return float(np.sum(w * x[k:]) / np.sum(w)) if np.sum(w) > 0 else float(x[-1])


def lfdem_adapted_kn(model: ModelParameters, kn: float, ts: dict) -> float:
    """LF_DEM's System::adjustContactModelParameters at the sample just taken:
    kn += (kn_target - kn) dgamma / kn_memory_strain, kn_target = <kn> <delta_max> / overlap_target,
    <.> LF_DEM's exponential averages (lfdem_average) of the kn in use and of the largest overlap,
    dgamma the strain since its previous adjustment (0 before the first, so the first step relaxes
    over ~kn_start_strain / kn_memory_strain = 10 memory strains and overshoots; the bounds catch
    it), clamped to LFDEM_KN_BOUNDS. It aims the exponential average of the instantaneous largest
    overlap at the target, not the production's extreme (module docstring).

    kn in F0/a; `ts` holds (n,) series of strain, max_overlap (a) and kn (F0/a).
    """
    strain = ts["strain"]
    start = model.kn_start_strain
    kn_avg = lfdem_average(strain, ts["kn"], start)
    overlap_avg = lfdem_average(strain, ts["max_overlap"], start)
    previous = strain[-2] if len(strain) > 1 and strain[-2] > start - 1e-9 else 0.0
    kn = (
        kn
        + (kn_avg * overlap_avg / model.overlap_target - kn)
        * (strain[-1] - previous)
        / model.kn_memory_strain
    )
    return float(min(max(kn, LFDEM_KN_BOUNDS[0]), LFDEM_KN_BOUNDS[1]))


def adapted_kn(model: ModelParameters, kn: float, ts: dict, production: int) -> float:
    """kn after one adaptation step, from the time series `ts` (strain, max_overlap and the kn in
    use at each sample) up to and including the sample just taken, for `production` values
    (production_values); the step relaxes by the strain since the previous sample (LF_DEM's
    dgamma, the strain since its previous adjustment). LF_DEM's rule: lfdem_adapted_kn.

    kn in F0/a; `ts` holds (n,) series of strain, max_overlap (a) and kn (F0/a).
    """
    if model.contact_stiffness == "lfdem":
        return lfdem_adapted_kn(model, kn, ts)
    # the trailing window by bisection of the increasing strains: a step of the rule costs the
    # window's samples, not the run's so far (samples can be dense: 1e-5 strain apart)
    strain = ts["strain"]
    now = strain[-1]
    dstrain = now - strain[-2] if len(strain) > 1 else now
    first = max(
        bisect.bisect_right(strain, now - model.kn_window_strain - 1e-12),
        bisect.bisect_left(strain, model.kn_start_strain - 1e-12),
    )
    q = np.asarray(ts["max_overlap"][first:]) * np.asarray(ts["kn"][first:])
    if not q.max() > 0:  # no contact yet: nothing sets the scale
        return kn
    kn_target = gumbel_bound(block_maxima(strain[first:], q), production) / model.overlap_target
    return kn + (kn_target - kn) * min(1.0, dstrain / model.kn_memory_strain)


def production_overlaps(ts: dict, transient_strain: float) -> tuple[float, float]:
    """(largest, mean) overlap (a) over the samples after the transient: the largest of the samples'
    largest overlaps, and the mean of their mean overlaps (pairs in contact). NaN without samples."""
    strain = np.asarray(ts["strain"], float)
    after = strain >= transient_strain - 1e-12
    if not after.any():
        return float("nan"), float("nan")
    return float(np.max(np.asarray(ts["max_overlap"])[after])), float(
        np.mean(np.asarray(ts["mean_overlap"])[after])
    )


def overlap_above_target(model: ModelParameters, largest: float) -> int:
    """1 when the production largest overlap exceeds (1 + overlap_tolerance) overlap_target. The overlaps
    in a."""
    return int(bool(largest > (1 + model.overlap_tolerance) * model.overlap_target))
