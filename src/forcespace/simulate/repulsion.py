"""Electrostatic-like repulsion between surfaces (docs/physics.md "Repulsion"): |F_R| = A exp(-h / lambda).

A = F0 a_i a_j / (a_i + a_j) (LF_DEM, 0.5 F0 at contact of two small particles) or F0 (the
paper's unscaled form); h the surface gap in a, held at h = 0 in contact. Force on i from j is
-|F_R| n with n the unit vector from i to j.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def repulsive_magnitude(gap, a_i, a_j, length, scaled):
    """|F_R| (F0) at surface gap `gap` (a)."""
    amp = a_i * a_j / (a_i + a_j) if scaled else 1.0
    return amp * math.exp(-max(gap, 0.0) / length)
