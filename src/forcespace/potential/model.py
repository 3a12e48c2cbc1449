"""The LJ well + Gaussian bump model of the effective force-space potential (docs/physics.md
"Coarse-graining and potentials"), the one place its formula is written:

    V(h) = 4 eps [(s/h)^12 - (s/h)^6] + A exp(-(h - h0)^2 / (2 w^2))

Heights h, s, h0 and w are in h* (`forcespace.units.HEIGHT_UNIT`); V, eps and A are in the units of
V* = -ln g* (dimensionless). eps is the depth and s the length of the LJ well (its minimum -eps lies
at h = 2^(1/6) s), A, h0 and w the amplitude, centre and width of the bump. The well-only model is
A = 0, with h0 and w undefined (NaN) and dropping out.

`MODEL` (an `LJGauss`) holds the parameter names in the order of potential.nc's `parameter`
coordinate, their units, the default bounds of the fit and the names of attribute `fit_model`; its
methods are plain functions of arrays. Used by the fit (`forcespace.potential.fit`), the Fourier
transform (`forcespace.potential.fourier`), the LAMMPS inputs (`forcespace.md.inputs`), the claims
(`forcespace.claims.statistics`), the plots and the rule scripts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from forcespace.units import HEIGHT_UNIT


def _gauss(h, A, h0, w):
    """exp(-(h - h0)^2 / (2 w^2)), and 0 in the well-only model (A = 0, h0 and w undefined: NaN)."""
    with np.errstate(invalid="ignore"):
        return np.where(A == 0, 0.0, np.exp(-((h - h0) ** 2) / (2.0 * w * w)))


@dataclass(frozen=True)
class LJGauss:
    """The LJ + Gaussian model: parameters, units, default fit bounds and V, dV/dh, dV/dp.

    All methods take the parameters (eps, s, A, h0, w) as separate arguments (positionally in
    `names` order or by name) and heights h (h*) as anything array-like.
    """

    #: parameter names, in the order of potential.nc's `parameter` coordinate
    names: tuple[str, ...] = ("eps", "s", "A", "h0", "w")
    #: their units (netCDF spelling)
    units: tuple[str, ...] = ("1", HEIGHT_UNIT, "1", HEIGHT_UNIT, HEIGHT_UNIT)
    #: the right-hand side of V(h) (the text of attributes and file headers)
    formula: str = "4 eps [(s/h)^12 - (s/h)^6] + A exp(-(h - h0)^2 / (2 w^2))"
    #: default lower bounds of the fit; None ('auto') for the lengths s, h0 and w: a multiple of
    #: l_bin (`lower_over_l_bin`), since the coarse-grained structure scales with l_bin
    lower: tuple[float | None, ...] = (0.001, None, -20.0, None, None)
    #: default upper bounds of the fit
    upper: tuple[float, ...] = (50.0, 5.0, 20.0, 8.0, 3.0)
    #: the 'auto' lower bounds in units of l_bin, in `names` order (None: no 'auto' bound). s: g* = 0
    #: below l_bin, so the data do not see the LJ wall there; 0.75 keeps the wall (V = 0 at s) below
    #: l_bin but on its scale. h0 and w: 0.5 and 0.05 h* at the paper's l_bin 1.1, scaled with
    #: l_bin, so that a bump at 1.8 l_bin (the shoulder) lies inside the bounds at every l_bin
    lower_over_l_bin: tuple[float | None, ...] = (None, 0.75, None, 0.5 / 1.1, 0.05 / 1.1)
    #: attribute fit_model of potential.nc: the LJ + Gaussian model and the well alone (A = 0)
    full: str = "lj_gauss"
    well: str = "lj"
    #: the free parameters of the well-only model (A = 0, h0 and w undefined)
    well_names: tuple[str, ...] = ("eps", "s")

    @property
    def unit_map(self) -> dict[str, str]:
        """{name: unit} in `names` order."""
        return dict(zip(self.names, self.units, strict=True))

    def resolve_lower(self, lower, l_bin: float) -> list:
        """The lower bounds with each 'auto' (None) bound replaced by `lower_over_l_bin` l_bin."""
        lower = list(lower)
        for k, ratio in enumerate(self.lower_over_l_bin):
            if lower[k] is None and ratio is not None:
                lower[k] = ratio * l_bin
        return lower

    def V(self, h, eps, s, A, h0, w):
        """V(h) = 4 eps [(s/h)^12 - (s/h)^6] + A exp(-(h - h0)^2 / (2 w^2)) (units of V*).

        A = 0 is the well-only model: h0 and w may then be NaN (undefined) and drop out."""
        h = np.asarray(h, dtype=float)
        x6 = (s / h) ** 6
        return 4.0 * eps * (x6 * x6 - x6) + A * _gauss(h, A, h0, w)

    def dV_dh(self, h, eps, s, A, h0, w):
        """dV/dh (units of V* per h*); the pair force is -dV/dh (`force`)."""
        h = np.asarray(h, dtype=float)
        x6 = (s / h) ** 6
        gauss = _gauss(h, A, h0, w)
        with np.errstate(invalid="ignore"):
            bump = np.where(A == 0, 0.0, A * (h - h0) / (w * w) * gauss)
        return 4.0 * eps * (-12.0 * x6 * x6 + 6.0 * x6) / h - bump

    def force(self, h, eps, s, A, h0, w):
        """The pair force F(h) = -dV/dh."""
        return -self.dV_dh(h, eps, s, A, h0, w)

    def energy_force(self, h, eps, s, A, h0, w):
        """(V(h), F(h) = -dV/dh): the pair of a tabulated potential (`forcespace.md.table.tabulate`)."""
        return self.V(h, eps, s, A, h0, w), self.force(h, eps, s, A, h0, w)

    def jacobian(self, h, eps, s, A, h0, w):
        """dV/dp for p = (eps, s, A, h0, w), shape (len(h), 5); h0 and w must be finite."""
        h = np.asarray(h, dtype=float)
        x6 = (s / h) ** 6
        gauss = np.exp(-((h - h0) ** 2) / (2.0 * w * w))
        return np.stack(
            [
                4.0 * (x6 * x6 - x6),
                4.0 * eps * (12.0 * x6 * x6 - 6.0 * x6) / s,
                gauss,
                A * gauss * (h - h0) / (w * w),
                A * gauss * (h - h0) ** 2 / w**3,
            ],
            axis=-1,
        )

    def well_V(self, h, eps, s):
        """V of the well-only model, 4 eps [(s/h)^12 - (s/h)^6] (A = 0; h0, w undefined)."""
        return self.V(h, eps, s, 0.0, np.nan, np.nan)

    def well_jacobian(self, h, eps, s):
        """dV/dp of the well-only model for p = (eps, s), shape (len(h), 2)."""
        return self.jacobian(h, eps, s, 0.0, 1.0, 1.0)[:, :2]

    def scaled(self, x, params) -> np.ndarray:
        """The scaled curve V(x s) / eps against x = h / s (params in `names` order)."""
        eps, s = params[0], params[1]
        return self.V(np.asarray(x, dtype=float) * s, *params) / eps


#: the model of the effective potential
MODEL = LJGauss()
