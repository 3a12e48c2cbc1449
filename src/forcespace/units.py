"""Units of forcespace (docs/physics.md "Units").

Lengths are in a (the small radius), forces in F0 (the repulsion amplitude), stresses in
sigma0 = F0 / (6 pi a^2) and shear rates in gammadot0 = F0 / (6 pi eta0 a^2), so that
eta_r = (sigma / sigma0) / (gammadot / gammadot0). Heights of the force tiling are forces (F0);
the force-space analysis uses h* = h / (F0 * sigma_xy / sigma0).
"""

from __future__ import annotations


def height_scale(sigma: float) -> float:
    """Force that makes heights h* dimensionless: F0 * sigma / sigma0 (sigma in sigma0)."""
    if not sigma > 0:
        raise ValueError(f"sigma must be > 0, got {sigma!r}")
    return float(sigma)


#: unit of a dimensionless height h* (and of s*, l_bin), as netCDF `units` attributes spell it
HEIGHT_UNIT = "F0*sigma_xy/sigma0"
