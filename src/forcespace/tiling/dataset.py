"""The tiles.nc file, contract tiles-1 (docs/contracts.md "tiles.nc"): the dataset of the tilings of
every snapshot of a run (`build_tiles_dataset`), its reader (`read_tiles`) and one snapshot's
heights and lattice (`tile_block`); the tilings themselves are `forcespace.tiling.tiles`, as
simulate keeps its format in `simulate.dataset.py`.
"""

from __future__ import annotations

import numpy as np

from forcespace.units import HEIGHT_UNIT

TILES_CONTRACT = "tiles-1"
HEIGHT_CONVENTION = (
    "h_right - h_left = f_bal across each directed edge i -> j (f_bal the balanced force on i from j, "
    "no rotation); h* = h / (F0 sigma/sigma0); heights periodic, h ~ h + m lattice[0] + n lattice[1] "
    "for the box edges (Lx, 0), (shift, Ly)"
)


def build_tiles_dataset(tilings, snaps, sim_attrs, parameters, history):
    """The tiles.nc dataset (docs/contracts.md "tiles.nc" and the module docstring)."""
    import xarray as xr

    from forcespace.io import global_attrs
    from forcespace.units import height_scale

    sigma = float(sim_attrs["sigma"])
    scale = height_scale(sigma)

    def cat(blocks, shape, dtype=float):
        return np.concatenate(blocks).astype(dtype) if blocks else np.zeros((0,) + shape, dtype)

    per = {
        "closure_residual": ("1", "max height mismatch around dual cycles / mean |f_bal|"),
        "lattice_residual": ("1", "max |lattice - lattice from balanced virial| / max |virial lattice|"),
        "balance_residual": ("1", "max |sum_j f_bal_ij| / mean |f_bal|"),
        "unplaced_force_fraction": ("1", "sum |f| on interacting pairs that are not network edges / sum |f|"),
        "unrepresented_body_force_fraction": (
            "1",
            "sum |body force| on particles without network pairs / sum",
        ),
        "input_balance_residual": ("1", "max |body_force + sum_j f_ij| / mean |f| of the input"),
    }
    data = {
        "snapshot_strain": (("snapshot",), np.array([s.strain for s in snaps], float), {"units": "1"}),
        "box": (("snapshot", "xy"), np.array([s.box for s in snaps], float).reshape(-1, 2), {"units": "a"}),
        "lees_edwards_shift": (
            ("snapshot",),
            np.array([s.lees_edwards_shift for s in snaps], float),
            {"units": "a"},
        ),
        "vertex_count": (
            ("snapshot",),
            np.array([len(t.height) for t in tilings], np.int64),
            {"units": "1", "sample_dimension": "vertex", "long_name": "height vertices (voids) per snapshot"},
        ),
        "height_raw": (("vertex", "xy"), cat([t.height for t in tilings], (2,)), {"units": "F0"}),
        "lattice_raw": (
            ("snapshot", "lattice_vector", "xy"),
            np.array([t.lattice for t in tilings]).reshape(-1, 2, 2),
            {"units": "F0", "long_name": "height jump along box edges (Lx, 0) and (shift, Ly)"},
        ),
        "lattice_virial_raw": (
            ("snapshot", "lattice_vector", "xy"),
            np.array([t.lattice_virial for t in tilings]).reshape(-1, 2, 2),
            {"units": "F0", "long_name": "balanced virial stress times the box edges"},
        ),
        "hidden_particles": (
            ("snapshot",),
            np.array([t.hidden_particles for t in tilings], np.int64),
            {"units": "1"},
        ),
        "edge_count": (
            ("snapshot",),
            np.array([len(t.edge_pair) for t in tilings], np.int64),
            {"units": "1", "sample_dimension": "edge", "long_name": "force edges of the tiling per snapshot"},
        ),
        "edge_pair": (
            ("edge",),
            cat([t.edge_pair for t in tilings], (), np.int64),
            {"units": "1", "long_name": "interaction index within the snapshot"},
        ),
        "edge_vertex": (
            ("edge", "side"),
            cat([t.edge_vertex for t in tilings], (2,), np.int64),
            {"units": "1", "long_name": "vertex (within the snapshot) left and right of pair_i -> pair_j"},
        ),
        "edge_start": (
            ("edge", "xy"),
            cat([t.edge_start / scale for t in tilings], (2,)),
            {"units": HEIGHT_UNIT, "long_name": "height of the face left of pair_i -> pair_j"},
        ),
        "edge_vector": (
            ("edge", "xy"),
            cat([t.balanced_force[t.edge_pair] / scale for t in tilings], (2,)),
            {"units": HEIGHT_UNIT, "long_name": "balanced force on pair_i from pair_j (tile edge)"},
        ),
    }
    for name, (units, long_name) in per.items():
        data[name] = (
            ("snapshot",),
            np.array([getattr(t, name) for t in tilings], float),
            {"units": units, "long_name": long_name},
        )
    ds = xr.Dataset(data)
    ds["height"] = (
        ("vertex", "xy"),
        ds["height_raw"].values / scale,
        {"units": HEIGHT_UNIT, "long_name": "height vertex h*"},
    )
    ds["lattice"] = (
        ("snapshot", "lattice_vector", "xy"),
        ds["lattice_raw"].values / scale,
        {"units": HEIGHT_UNIT, "long_name": "tiling lattice vectors h*"},
    )
    ds.attrs.update(global_attrs("forcespace force tilings", parameters, sim_attrs.get("seed"), history))
    ds.attrs.update(
        contract=TILES_CONTRACT,
        phi=float(sim_attrs["phi"]),
        sigma=sigma,
        height_scale=scale,
        N=int(sim_attrs["N"]),
        height_convention=HEIGHT_CONVENTION,
    )
    return ds


def read_tiles(path):
    """Open and validate a tiles.nc (docs/contracts.md "tiles.nc": its variables, dimensions and
    units); errors name the file and the variable."""
    from forcespace.io import check_ragged, open_dataset

    required = {
        "vertex_count": ("snapshot",),
        "height": ("vertex", "xy"),
        "height_raw": ("vertex", "xy"),
        "lattice": ("snapshot", "lattice_vector", "xy"),
        "lattice_raw": ("snapshot", "lattice_vector", "xy"),
        "snapshot_strain": ("snapshot",),
        "closure_residual": ("snapshot",),
        "lattice_residual": ("snapshot",),
        "unplaced_force_fraction": ("snapshot",),
    }
    ds = open_dataset(path, required, attrs=("phi", "sigma", "height_scale", "N"))
    check_ragged(ds, path, "vertex_count", "vertex")
    if "edge_count" in ds:
        check_ragged(ds, path, "edge_count", "edge")
    return ds


def tile_block(ds, k, raw=False):
    """(heights (V, 2), lattice (2, 2)) of snapshot k of a tiles dataset, h* (F0 if raw)."""
    from forcespace.io import ragged_block

    name = "height_raw" if raw else "height"
    heights = ragged_block(ds, "vertex_count", k, [name])[name]
    lattice = ds["lattice_raw" if raw else "lattice"].values[k]
    return heights, lattice
