"""The minimal configuration contract (docs/contracts.md "configuration.nc"): one 2D state to start a
simulation from, positions, radii, box and Lees-Edwards shift, nothing else.

Written by `import-lfdem --conf` (or any other simulator's converter), read by `simulate --initial`,
which also takes a sim.nc (one of its snapshots). Conventions are sim.nc's: lengths in a (the small
radius, so the smallest radius is 1), x the flow direction, y the gradient direction, positions in
[0, Lx) x [0, Ly), the image above the box shifted by `lees_edwards_shift` in x.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from forcespace.errors import ContractError
from forcespace.io import global_attrs, open_dataset, write_dataset

CONTRACT_VERSION = "configuration-1"

#: the smallest radius is the length unit a; a file off by more than print rounding is in other units
RADIUS_UNIT_TOLERANCE = 1e-6


@dataclass
class Configuration:
    """Particles in a sheared periodic box (lengths in a)."""

    radius: np.ndarray  # (N,)
    position: np.ndarray  # (N, 2) in [0, Lx) x [0, Ly)
    box: np.ndarray  # (2,) Lx, Ly
    lees_edwards_shift: float  # x offset of the image above, in [0, Lx)
    strain: float = 0.0  # strain of the source state (0 when unknown)

    @property
    def phi(self) -> float:
        """Area fraction sum(pi a_i^2) / (Lx Ly)."""
        return float(np.sum(np.pi * self.radius**2) / (self.box[0] * self.box[1]))

    def as_initial(self) -> tuple:
        """(radius, box, positions, shift), the `initial` argument of simulate.run.simulate."""
        return self.radius, self.box, self.position, self.lees_edwards_shift


def validate(conf: Configuration, path) -> None:
    """Raise ContractError naming `path` and the variable when `conf` breaks the contract; a
    coordinate equal to its box side (rounding of a wrap) becomes 0.

    The contract: docs/contracts.md "configuration.nc".
    """
    r, x, box = conf.radius, conf.position, conf.box
    n = r.shape[0] if r.ndim == 1 else -1
    if r.ndim != 1 or n < 1:
        raise ContractError(path, "radius", f"must be a non-empty 1D array, has shape {r.shape}")
    if x.shape != (n, 2):
        raise ContractError(path, "position", f"has shape {x.shape}, expected ({n}, 2)")
    if box.shape != (2,):
        raise ContractError(path, "box", f"has shape {box.shape}, expected (2,)")
    for name, v in (
        ("radius", r),
        ("position", x),
        ("box", box),
        ("lees_edwards_shift", conf.lees_edwards_shift),
    ):
        if not np.all(np.isfinite(v)):
            raise ContractError(path, name, "contains non-finite values")
    if not np.all(box > 0):
        raise ContractError(path, "box", f"sides must be > 0, got {box.tolist()}")
    if not np.all(r > 0):
        raise ContractError(path, "radius", f"particle {int(np.argmin(r))} has radius {r.min()} <= 0")
    if abs(r.min() - 1) > RADIUS_UNIT_TOLERANCE:
        raise ContractError(
            path, "radius", f"smallest radius is {r.min():.9g}; lengths are in a, the small radius (1)"
        )
    # closed intervals: wrapping x - L floor(x / L) rounds to L for x just below 0 (folded below)
    outside = np.flatnonzero(np.any((x < 0) | (x > box), axis=1))
    if outside.size:
        k = int(outside[0])
        raise ContractError(
            path, "position", f"particle {k} at {x[k].tolist()} is outside [0, Lx) x [0, Ly) = {box.tolist()}"
        )
    if not 0 <= conf.lees_edwards_shift <= box[0]:
        raise ContractError(path, "lees_edwards_shift", f"{conf.lees_edwards_shift} is outside [0, Lx)")
    conf.position = np.where(x == box, 0.0, x)
    conf.lees_edwards_shift = 0.0 if conf.lees_edwards_shift == box[0] else float(conf.lees_edwards_shift)
    if not 0 < conf.phi < 1:
        raise ContractError(
            path, "radius", f"area fraction sum(pi a^2)/(Lx Ly) = {conf.phi:.4g} is not in (0, 1)"
        )


def configuration_dataset(
    conf: Configuration, parameters: dict, history: str, title: str, attrs: dict | None = None
) -> xr.Dataset:
    """The configuration-1 dataset of `conf` (validated); `attrs` are extra global attributes.

    Variables, dimensions and units: docs/contracts.md "configuration.nc".
    """
    validate(conf, "configuration")
    ds = xr.Dataset(
        {
            "radius": xr.Variable(("particle",), np.asarray(conf.radius, float), {"units": "a"}),
            "position": xr.Variable(("particle", "xy"), np.asarray(conf.position, float), {"units": "a"}),
            "box": xr.Variable(("xy",), np.asarray(conf.box, float), {"units": "a", "long_name": "Lx, Ly"}),
            "lees_edwards_shift": xr.Variable(
                (), float(conf.lees_edwards_shift), {"units": "a", "long_name": "x offset of the image above"}
            ),
        }
    )
    ds.attrs.update(global_attrs(title, parameters, None, history))
    ds.attrs.update(
        contract=CONTRACT_VERSION, N=int(conf.radius.size), phi=conf.phi, strain=float(conf.strain)
    )
    ds.attrs.update(attrs or {})
    return ds


def write_configuration(conf: Configuration, path, parameters: dict, history: str, title: str, attrs=None):
    """Validate and write `conf` atomically (nothing is left at `path` on error).

    Variables, dimensions and units: docs/contracts.md "configuration.nc".
    """
    return write_dataset(configuration_dataset(conf, parameters, history, title, attrs), path)


def read_configuration(path) -> Configuration:
    """Open and validate a configuration-1 file; errors name the file and the variable.

    Variables, dimensions and units: docs/contracts.md "configuration.nc".
    """
    required = {
        "radius": ("particle",),
        "position": ("particle", "xy"),
        "box": ("xy",),
        "lees_edwards_shift": (),
    }
    ds = open_dataset(path, required, attrs=("contract",))
    if ds.attrs["contract"] != CONTRACT_VERSION:
        raise ContractError(path, None, f"contract {ds.attrs['contract']!r}, expected {CONTRACT_VERSION!r}")
    conf = Configuration(
        radius=ds["radius"].values.astype(float),
        position=ds["position"].values.astype(float),
        box=ds["box"].values.astype(float),
        lees_edwards_shift=float(ds["lees_edwards_shift"].values),
        strain=float(ds.attrs.get("strain", 0.0)),
    )
    validate(conf, path)
    if "phi" in ds.attrs and abs(float(ds.attrs["phi"]) - conf.phi) > 1e-9 * conf.phi:
        raise ContractError(
            path, None, f"attribute phi = {ds.attrs['phi']} but the radii and box give {conf.phi}"
        )
    return conf


def _lfdem_hint(path: Path) -> str:
    """What to do with an LF_DEM text file (a configuration, or a run's data_/par_/int_/st_ files,
    plain or gzipped) given where a netCDF file belongs: convert it first."""
    name = path.name.removesuffix(".gz")
    if not name.endswith(".dat"):
        return ""
    return (
        "; an LF_DEM file? convert it first, `forcespace import-lfdem --conf FILE --out conf.nc` (an "
        "initial configuration) or `import-lfdem --data --par --int --st` (a run), and give --initial "
        "the .nc it writes"
    )


def read_initial(path, snapshot: int = -1) -> tuple[Configuration, dict | None]:
    """The state to start from: a configuration-1 file, or snapshot `snapshot` of a sim.nc.

    Returns (configuration, model) with `model` the sim.nc's model parameters (the "model" entry of
    its `parameters` attribute, under simulate.params.ModelParameters names), None for a
    configuration file. Of a sim.nc only the snapshot variables and `radius` are needed.

    The files: docs/contracts.md "configuration.nc" and docs/contracts.md "sim.nc"; radius (N,),
    position (N, 2) and box (2,) in a.
    """
    path = Path(path)
    if not path.exists():
        raise ContractError(path, None, "file does not exist")
    try:
        with xr.open_dataset(path, engine="netcdf4") as handle:
            contract = handle.attrs.get("contract")
    except (OSError, ValueError) as err:
        raise ContractError(path, None, f"not a readable netCDF file{_lfdem_hint(path)} ({err})") from err
    if contract == CONTRACT_VERSION:
        return read_configuration(path), None
    required = {
        "radius": ("particle",),
        "position": ("snapshot", "particle", "xy"),
        "box": ("snapshot", "xy"),
        "lees_edwards_shift": ("snapshot",),
        "snapshot_strain": ("snapshot",),
    }
    ds = open_dataset(path, required)
    count = ds.sizes["snapshot"]
    if count == 0:
        raise ContractError(path, "snapshot_strain", "the file holds no snapshot to start from")
    if not -count <= snapshot < count:
        raise ContractError(
            path, "snapshot_strain", f"snapshot {snapshot} out of range for {count} snapshots"
        )
    conf = Configuration(
        radius=ds["radius"].values.astype(float),
        position=ds["position"].values[snapshot].astype(float),
        box=ds["box"].values[snapshot].astype(float),
        lees_edwards_shift=float(ds["lees_edwards_shift"].values[snapshot]),
        strain=float(ds["snapshot_strain"].values[snapshot]),
    )
    validate(conf, path)
    try:
        model = json.loads(ds.attrs.get("parameters", "{}")).get("model")
    except (json.JSONDecodeError, AttributeError) as err:
        raise ContractError(
            path, None, f"global attribute 'parameters' is not a JSON object ({err})"
        ) from err
    return conf, model if isinstance(model, dict) else {}
