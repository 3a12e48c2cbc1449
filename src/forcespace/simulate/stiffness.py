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
depend on kn (to the extent the packing does not). Over the production, n values of q (n the
production strain in units of LF_DEM's averaging strain 0.01, `memory_strain_avg`, over which it
takes the largest overlap as one value; so the rule does not depend on how densely a run is
sampled), the largest is a random variable; for Gaussian q it follows Gumbel's law, location
sqrt(2 ln n) and scale 1/sqrt(2 ln n) in units of std(q) above mean(q). The target is a bound, so
the rule puts the BOUND_QUANTILE (0.9) quantile of that largest value on it. With mean and std
over the trailing kn_window_strain of the transient,

    kn_target = (mean(q) + z std(q)) / overlap_target,   z = a - ln(-ln 0.9) / a,   a = sqrt(2 ln n)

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

#: strain over which the largest overlap counts as one value (LF_DEM's memory_strain_avg)
OVERLAP_STRAIN = 0.01


def production_values(strain: float, transient_strain: float) -> int:
    """n of the estimate: the production strain in units of OVERLAP_STRAIN."""
    return max(1, math.floor((strain - transient_strain) / OVERLAP_STRAIN + 1e-9))


#: the production's largest overlap is a random variable: the rule puts this quantile of it on the
#: target (the target is a bound, not an aim)
BOUND_QUANTILE = 0.9


def extreme_quantile(n: int) -> float:
    """z such that the largest of n standard Gaussian values stays below z with probability
    BOUND_QUANTILE: Gumbel's asymptote, location sqrt(2 ln n), scale 1/sqrt(2 ln n)."""
    if n < 2:
        return 0.0
    a = math.sqrt(2 * math.log(n))
    return a - math.log(-math.log(BOUND_QUANTILE)) / a


def tuning(model: ModelParameters, strain: float, transient_strain: float) -> bool:
    """Whether kn adapts at a sample taken at `strain`."""
    return model.contact_stiffness == "tuned" and model.kn_start_strain <= strain < transient_strain


def adapted_kn(model: ModelParameters, kn: float, ts: dict, production: int) -> float:
    """kn after one adaptation step, from the time series `ts` (strain, max_overlap and the kn in
    use at each sample) up to and including the sample just taken, for `production` values
    (production_values); the step relaxes by the strain since the previous sample (LF_DEM's
    dgamma, the strain since its previous adjustment)."""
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
    kn_target = (q.mean() + extreme_quantile(production) * q.std()) / model.overlap_target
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
    """1 when the production largest overlap exceeds (1 + overlap_tolerance) overlap_target."""
    return int(bool(largest > (1 + model.overlap_tolerance) * model.overlap_target))
