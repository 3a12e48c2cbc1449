"""A synthetic potential.nc of known LJ + Gaussian parameters, for the md tests."""

import numpy as np
import xarray as xr

from forcespace.io import global_attrs, write_dataset
from forcespace.potential.model import MODEL
from forcespace.units import HEIGHT_UNIT

#: the synthetic potential of known parameters used by all md tests
KNOWN = {"eps": 1.0, "s": 1.0, "A": 0.5, "h0": 2.0, "w": 0.3}


def write_potential(path, phi=0.76, sigma=2.0, **params):
    """A potential.nc following the contract (fit of the LJ + Gauss model with known parameters)."""
    p = {**KNOWN, **params}
    values = np.array([p[k] for k in MODEL.names], dtype=float)
    h = np.linspace(1.1, 5.0, 40)
    v = MODEL.V(h, *values)
    ds = xr.Dataset(
        {
            "g": ("h", np.exp(-v), {"units": "1"}),
            "g_err": ("h", np.full_like(h, 0.01), {"units": "1"}),
            "V": ("h", v, {"units": "1"}),
            "V_err": ("h", np.full_like(h, 0.01), {"units": "1"}),
            "fit_parameters": ("parameter", values, {"units": "mixed"}),
            "fit_parameters_err": ("parameter", 0.01 * np.abs(values), {"units": "mixed"}),
            "fit_covariance": (("parameter", "parameter_b"), np.diag((0.01 * values) ** 2), {"units": "1"}),
            # the rest of the potential stage's contract (forcespace.potential.dataset.read_potential)
            "V_q": ("q", np.zeros(8), {"units": "1"}),
            "lowq_coefficients": ("power", np.zeros(3), {"units": "1"}),
        },
        coords={
            "h": ("h", h, {"units": HEIGHT_UNIT}),
            "parameter": ("parameter", list(MODEL.names), {"units": "1"}),
            "parameter_b": ("parameter_b", list(MODEL.names), {"units": "1"}),
            "q": ("q", np.linspace(0.1, 3.0, 8), {"units": "1/h*"}),
        },
        attrs={
            **global_attrs("synthetic potential", p, 1, "test"),
            "phi": phi,
            "sigma": sigma,
            "l_bin": 1.1,
            "fit_chi2_reduced": 1.0,
            "fit_h_min": float(h[0]),
            "fit_h_max": float(h[-1]),
        },
    )
    write_dataset(ds, path)
    return path
