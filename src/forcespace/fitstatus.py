"""Whether a fit is resolved: one rule for every fit of the workflow (docs/contracts.md "Fit status").

A fit is `ok` only when it converged, no free parameter sits at a bound of the optimiser, and every
free parameter is larger than its standard error. Otherwise its status says which rule it broke:

- `failed`: no converged fit (the values are NaN);
- `at_bound`: a parameter at a bound (the optimum is set by the bound, not by the data);
- `unresolved`: a parameter whose error is larger than its value (or not finite).

A fit that is not better than a simpler model is replaced by the simpler model where the workflow
has one (the well-only potential, `forcespace.potential.fit`); the selection is recorded beside it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

OK, FAILED, AT_BOUND, UNRESOLVED = "ok", "failed", "at_bound", "unresolved"
STATUSES = (OK, FAILED, AT_BOUND, UNRESOLVED)


def fit_status(
    names: Sequence[str], values: Sequence[float], errors: Sequence[float], at_bound: Sequence[str] = ()
) -> tuple[str, str]:
    """(status, reason) of a fit from its free parameters, their errors and those at a bound.

    The reason names every parameter that breaks a rule, with its value and error; it is '' when ok.
    `names`, `values`, `errors` (P,) of the P free parameters, each value and error in its parameter's unit
    (docs/contracts.md "potential.nc" for V*(h)'s, meanfield.nc's for the flow curve)."""
    bound = [n for n in names if n in set(at_bound)]
    if bound:
        return AT_BOUND, "parameters at a bound of the fit: " + ", ".join(bound)
    loose = [
        f"{n} = {v:.4g} +- {e:.3g}"
        for n, v, e in zip(names, values, errors, strict=True)
        if not (math.isfinite(v) and math.isfinite(e) and e <= abs(v))
    ]
    if loose:
        return UNRESOLVED, "error larger than the value: " + ", ".join(loose)
    return OK, ""
