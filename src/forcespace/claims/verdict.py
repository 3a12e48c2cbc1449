"""Verdicts: a statistic's interval against a fixed threshold (docs/claims.md "Verdicts").

A statistic v with standard error e gives the interval [v - k e, v + k e] (k = n_sigmas); a count
gives its bounds directly. A test `v > t` is reproduced when the whole interval lies above t, not
reproduced when it lies below, and not resolved when it straddles t (error too large). A claim is
reproduced when all its parts are, not reproduced when any part is not, else not resolved. A part
whose input is missing or whose fit is not ok is not resolved, and says which.

A part that must hold at each of m state points (`tested_all`) is reproduced when every one is at
k (an intersection-union test: its false rate is at most that of one test) and not reproduced when
any one fails at k_m = `family_sigmas(k, m)` (Sidak), so that m chances to fail by noise make a
false "not reproduced" as often as one test at k does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from scipy.stats import norm

REPRODUCED, NOT_REPRODUCED, NOT_RESOLVED = 0, 1, 2
VERDICTS = {REPRODUCED: "reproduced", NOT_REPRODUCED: "not reproduced", NOT_RESOLVED: "not resolved"}
#: why a part is not resolved ("" when it is resolved)
ERROR_TOO_LARGE, INPUT_MISSING, FIT_NOT_OK = "error too large", "input missing", "fit not ok"
#: the tests a part can make: value above, below, |value| below or above the threshold; a count at
#: least it
TESTS = (">", "<", "|x| <", "|x| >", ">=")


@dataclass
class Row:
    """One tested part of a claim."""

    claim: str  # "a" .. "g"
    part: str  # "a1", ...
    statement: str  # what the paper says, in a line
    statistic: str  # what is computed, from which files
    units: str
    test: str  # one of TESTS
    threshold: float
    value: float = math.nan
    error: float = math.nan
    lower: float = math.nan  # the interval the verdict used
    upper: float = math.nan
    verdict: int = NOT_RESOLVED
    cause: str = ""  # ERROR_TOO_LARGE, INPUT_MISSING, FIT_NOT_OK or ""
    note: str = ""  # states used, per-state values, exclusions
    #: what the verdict tested, [(label, value, error)]: one entry, or one per state point of a test
    #: that must hold at each ('sigma=2', ...); empty when nothing was tested
    components: list = field(default_factory=list)

    @property
    def verdict_name(self) -> str:
        return VERDICTS[self.verdict]


def interval(value: float, error: float, n_sigmas: float) -> tuple[float, float]:
    """(value - n_sigmas error, value + n_sigmas error), in the unit of the statistic."""
    return value - n_sigmas * error, value + n_sigmas * error


def family_sigmas(n_sigmas: float, m: int) -> float:
    """k_m: the half-width at which the worst of m independent one-sided tests fails by chance as
    often as one test at n_sigmas (Sidak: 1 - (1 - alpha_m)^m = alpha, alpha = P(z > n_sigmas));
    k_1 = n_sigmas, k_6 = 2.67 at n_sigmas = 2. k_m dimensionless, in standard errors."""
    if m <= 1:
        return float(n_sigmas)
    alpha = norm.sf(n_sigmas)
    return float(norm.isf(-math.expm1(math.log1p(-alpha) / m)))


def family_interval(test: str, value: float, error: float, k: float, k_m: float) -> tuple[float, float]:
    """The interval of one of m state points that must each pass: its side towards "reproduced" at
    k, its side towards "not reproduced" at k_m >= k (for |x| tests, the whole interval at k_m). k and k_m
    in standard errors (dimensionless); the interval in the unit of the statistic."""
    lo, hi = interval(value, error, k)
    lo_m, hi_m = interval(value, error, k_m)
    if test in (">", ">="):
        return lo, hi_m
    if test == "<":
        return lo_m, hi
    return lo_m, hi_m


def decide(test: str, threshold: float, lower: float, upper: float) -> int:
    """The verdict of `test` against `threshold` for a statistic known to lie in [lower, upper]. threshold,
    lower and upper in the unit of the statistic (its value_units)."""
    if test not in TESTS:
        raise ValueError(f"unknown test {test!r}; known: {TESTS}")
    if not (math.isfinite(lower) and math.isfinite(upper)):
        return NOT_RESOLVED
    if test in ("|x| <", "|x| >"):  # the interval of |x|
        lower, upper = (0.0, max(-lower, upper)) if lower < 0 < upper else sorted((abs(lower), abs(upper)))
        test = test[-1]
    if test == ">":  # also |x| >
        return REPRODUCED if lower > threshold else NOT_REPRODUCED if upper < threshold else NOT_RESOLVED
    if test == ">=":
        return REPRODUCED if lower >= threshold else NOT_REPRODUCED if upper < threshold else NOT_RESOLVED
    return REPRODUCED if upper < threshold else NOT_REPRODUCED if lower > threshold else NOT_RESOLVED


def strain_factor(value: float, error: float, test: str, threshold: float, n_sigmas: float) -> float:
    """By how much the production strain must grow for value +- n_sigmas * error to clear the
    threshold, the value held and the error falling as strain^-1/2 (block and seed errors are those
    of a mean over independent blocks): (error / needed error)^2, at least 1; inf at the threshold. value,
    error and threshold in the statistic's unit; the factor dimensionless."""
    v = abs(value) if test.startswith("|x|") else value
    gap = abs(v - threshold)
    if not (math.isfinite(value) and math.isfinite(error)) or gap == 0:
        return math.inf
    return max(1.0, (n_sigmas * error / gap) ** 2)


def tested(row: Row, value: float, error: float, n_sigmas: float, note: str = "") -> Row:
    """Fill `row` with a statistic and its error and decide it. value and error in the row's units
    (value_units of docs/contracts.md "claims.nc")."""
    row.value, row.error = float(value), float(error)
    row.components = [("", row.value, row.error)]
    if not math.isfinite(row.value):
        return unresolved(row, ERROR_TOO_LARGE, f"the statistic is not finite. {note}".strip())
    if not (math.isfinite(row.error) and row.error >= 0):
        return unresolved(row, ERROR_TOO_LARGE, f"no error estimate (error = {row.error}). {note}".strip())
    row.lower, row.upper = interval(row.value, row.error, n_sigmas)
    return _decided(row, note)


def bounded(row: Row, value: float, lower: float, upper: float, note: str = "") -> Row:
    """Fill `row` with a statistic known within [lower, upper] (a count with uncertain members). value,
    lower and upper in the row's units (value_units of docs/contracts.md "claims.nc")."""
    row.value, row.lower, row.upper = float(value), float(lower), float(upper)
    row.error = (row.upper - row.lower) / 2
    row.components = [("", row.value, row.error)]
    return _decided(row, note)


def _decided(row: Row, note: str) -> Row:
    row.verdict = decide(row.test, row.threshold, row.lower, row.upper)
    row.cause = ERROR_TOO_LARGE if row.verdict == NOT_RESOLVED else ""
    row.note = note
    return row


def tested_all(row: Row, labels, values, errors, n_sigmas: float, note: str = "") -> Row:
    """The test must hold for every (value, error) of m: each is decided, reproduced at n_sigmas
    and not reproduced at k_m = `family_sigmas(n_sigmas, m)` (the module's doc), and the row reports
    the one that decides (the clearest failure; else an unresolved one; else the pass closest to
    the threshold). `labels`, `values`, `errors` (m,), one per state point; values and errors in the row's
    units."""
    if len(values) == 0:
        return unresolved(row, INPUT_MISSING, note or "no state point to test")
    k_m = family_sigmas(n_sigmas, len(values))
    parts = []
    for lab, v, e in zip(labels, values, errors, strict=True):
        r = tested(Row(row.claim, row.part, "", "", row.units, row.test, row.threshold), v, e, n_sigmas)
        if math.isfinite(r.lower) and math.isfinite(r.upper):  # an interval to widen
            r.lower, r.upper = family_interval(row.test, r.value, r.error, n_sigmas, k_m)
            _decided(r, "")
        parts.append((lab, r))
    listing = "; ".join(f"{lab}: {_pm(r.value, r.error)} ({r.verdict_name})" for lab, r in parts)
    verdicts = [r.verdict for _, r in parts]
    if NOT_REPRODUCED in verdicts:
        lab, decisive = max((p for p in parts if p[1].verdict == NOT_REPRODUCED), key=lambda p: _margin(p[1]))
    else:
        pick = [p for p in parts if p[1].verdict == NOT_RESOLVED] or parts
        lab, decisive = min(pick, key=lambda p: _margin(p[1]))
    row.value, row.error, row.lower, row.upper = (
        decisive.value,
        decisive.error,
        decisive.lower,
        decisive.upper,
    )
    row.components = [(lab, r.value, r.error) for lab, r in parts]
    row.verdict = max(verdicts, key=lambda v: (v == NOT_REPRODUCED, v == NOT_RESOLVED))
    row.cause = ERROR_TOO_LARGE if row.verdict == NOT_RESOLVED else ""
    if row.verdict == NOT_RESOLVED and any(r.cause != ERROR_TOO_LARGE for _, r in parts if r.cause):
        row.cause = next(r.cause for _, r in parts if r.cause)
    family = f"m = {len(values)}: reproduced at k = {n_sigmas:g}, not reproduced at k_m = {k_m:.3g}"
    row.note = "; ".join(
        x for x in (f"decided by {lab}", family if len(values) > 1 else "", listing, note) if x
    )
    return row


def _margin(row: Row) -> float:
    """Distance of a decided interval from the threshold (how close it came to the other side)."""
    if not (math.isfinite(row.lower) and math.isfinite(row.upper)):
        return -math.inf
    t = row.threshold
    if row.test == "|x| <":
        return t - max(abs(row.lower), abs(row.upper))
    if row.test == "|x| >":
        return min(abs(row.lower), abs(row.upper)) - t
    return min(abs(row.lower - t), abs(row.upper - t))


def unresolved(row: Row, cause: str, reason: str) -> Row:
    """A part that cannot be decided: input missing, fit not ok, or error too large, with why."""
    if cause not in (ERROR_TOO_LARGE, INPUT_MISSING, FIT_NOT_OK):
        raise ValueError(f"unknown cause {cause!r}")
    row.verdict, row.cause, row.note = NOT_RESOLVED, cause, reason
    return row


def combine(verdicts) -> int:
    """A claim's verdict from its parts' verdicts."""
    verdicts = list(verdicts)
    if NOT_REPRODUCED in verdicts:
        return NOT_REPRODUCED
    if not verdicts or NOT_RESOLVED in verdicts:
        return NOT_RESOLVED
    return REPRODUCED


def _pm(value: float, error: float) -> str:
    if not math.isfinite(value):
        return "NaN"
    if not math.isfinite(error) or error == 0:
        return f"{value:.4g}"
    return f"{value:.4g} ± {error:.2g}"


def format_value(row: Row) -> str:
    """The statistic as printed in the tables: value ± error, or value in [lower, upper] for counts."""
    if row.test == ">=" and math.isfinite(row.value):
        return f"{row.value:g} (bounds {row.lower:g} to {row.upper:g})"
    return _pm(row.value, row.error)
