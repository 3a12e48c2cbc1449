"""A netCDF file in the store as a compressed npz of its variables and a JSON of the rest (inside
the npz since store-2, beside it as .json in store-1).

HDF5 spends about 2 kB on each variable of a netCDF4 file, which in the small stage files (a
potential.nc holds some 30 short variables) is most of the file; zlib-compressed arrays with their
dimensions, attributes and encodings in JSON take half the bytes. Values are kept exactly (the
arrays as read without CF decoding, with their dtypes), so that the netCDF file written back reads
as the original did, value for value.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import xarray as xr

#: the encodings kept per variable (the rest, such as chunk sizes, is the writer's choice)
ENCODINGS = ("dtype", "zlib", "complevel", "shuffle")


def _jsonable(value):
    if isinstance(value, np.dtype):
        return {"numpy_dtype": value.str}
    if isinstance(value, np.ndarray):
        return {"array": value.tolist(), "dtype": value.dtype.str}
    if isinstance(value, np.generic):
        return {"scalar": value.item(), "dtype": value.dtype.str}
    if isinstance(value, bytes):
        return {"bytes": value.decode("latin-1")}
    return value


def _value(obj):
    if isinstance(obj, dict) and "numpy_dtype" in obj:
        return np.dtype(obj["numpy_dtype"])
    if isinstance(obj, dict) and "dtype" in obj:
        data = obj["array"] if "array" in obj else obj["scalar"]
        array = np.asarray(data, dtype=np.dtype(obj["dtype"]))
        return array if "array" in obj else array[()]
    if isinstance(obj, dict) and "bytes" in obj:
        return obj["bytes"].encode("latin-1")
    return obj


def _array(values: np.ndarray) -> np.ndarray:
    """An array npz holds without pickling: variable-length strings as fixed-width unicode; numbers
    byte-shuffled (byte k of every value, then byte k + 1: the exponents and high mantissa bytes of
    similar values line up, and zlib takes a fifth more off sorted MST lengths than unshuffled)."""
    if values.dtype.kind == "O":
        return np.asarray(values.tolist(), dtype=str) if values.size else np.zeros(values.shape, "U1")
    if values.dtype.kind in "fiu" and values.dtype.itemsize > 1:
        return (
            np.ascontiguousarray(values)
            .reshape(-1)
            .view(np.uint8)
            .reshape(-1, values.dtype.itemsize)
            .T.copy()
        )
    return values


def _unshuffled(stored: np.ndarray, dtype: str, shape) -> np.ndarray:
    return np.ascontiguousarray(stored.T).view(np.dtype(dtype)).reshape(shape)


def read_raw(source) -> xr.Dataset:
    """The netCDF file `source` as stored: no CF decoding, so that its values come back unchanged. Its
    variables keep the dims of the file's contract (docs/contracts.md "sim.nc" and the others) and the
    stored dtype, with no units applied."""
    with xr.open_dataset(source, decode_cf=False, mask_and_scale=False) as ds:
        return ds.load()


def pack(ds: xr.Dataset, target: Path) -> None:
    """Write `ds` (read_raw) as `target`.npz and `target`.json. Every variable of `ds` with its dims,
    dtype, attributes (units among them) and encoding, as docs/contracts.md "store" packs a file."""
    arrays, variables = {}, {}
    for k, (name, var) in enumerate(ds.variables.items()):
        arrays[f"v{k}"] = _array(var.values)
        variables[name] = {
            "key": f"v{k}",
            "dims": list(var.dims),
            "coord": name in ds.coords,
            "object": var.values.dtype.kind == "O",
            "shuffled": [var.values.dtype.str, list(var.shape)]
            if arrays[f"v{k}"] is not var.values
            else None,
            "attrs": {a: _jsonable(v) for a, v in var.attrs.items()},
            "encoding": {e: _jsonable(var.encoding[e]) for e in ENCODINGS if e in var.encoding},
        }
    meta = {"attrs": {a: _jsonable(v) for a, v in ds.attrs.items()}, "variables": variables}
    target.parent.mkdir(parents=True, exist_ok=True)
    # the metadata as a compressed member of the npz (store-2): a file's attributes (its parameters,
    # history and command) are text that zlib takes to a fifth, some 10 kB a segment file
    text = json.dumps(meta, sort_keys=True).encode()
    np.savez_compressed(
        target.with_name(target.name + ".npz"), **arrays, **{META: np.frombuffer(text, np.uint8)}
    )


#: the npz member that holds the metadata (store-2); store-1 kept it beside the npz, as .json
META = "meta"
PARTS = (".npz",)
PARTS_1 = (".npz", ".json")


def packed_files(target: Path) -> list[Path]:
    """The files of `target` packed: one npz (store-2), or an npz and a json (store-1)."""
    parts = PARTS_1 if target.with_name(target.name + ".json").is_file() else PARTS
    return [target.with_name(target.name + suffix) for suffix in parts]


def unpack(target: Path, out: Path, extra: list[Path] = ()) -> None:
    """Write the netCDF file packed as `target` to `out` (atomically); with `extra`, also the
    time series (variables on `sample`) that `target` lacks, those of the files packed as `extra`
    end to end (an end state's, kept once in its run's segments: store-3)."""
    ds, encoding = unpacked(target)
    parts = [unpacked(path) for path in extra]
    for name in parts[0][0].data_vars if parts else []:
        var = parts[0][0][name].variable
        if name not in ds.variables and var.dims == ("sample",):
            values = np.concatenate([part[name].values for part, _ in parts])
            ds[name], encoding[name] = xr.Variable(var.dims, values, var.attrs), parts[0][1][name]
    tmp = out.with_name(f".{out.name}.tmp")
    ds.to_netcdf(tmp, engine="netcdf4", format="NETCDF4", encoding=encoding)
    os.replace(tmp, out)


def unpacked(target: Path) -> tuple[xr.Dataset, dict]:
    """The dataset packed as `target` and its variables' encodings. The dataset's variables have the dims,
    dtypes and units attributes they were packed with (docs/contracts.md "store")."""
    with np.load(target.with_name(target.name + ".npz"), allow_pickle=False) as arrays:
        if META in arrays.files:
            meta = json.loads(arrays[META].tobytes().decode())
        else:  # store-1
            meta = json.loads(target.with_name(target.name + ".json").read_text())
        data, coords, encoding = {}, {}, {}
        for name, v in meta["variables"].items():
            values = arrays[v["key"]]
            if v.get("shuffled"):
                values = _unshuffled(values, *v["shuffled"])
            if v["object"]:
                values = values.astype(object)
            var = xr.Variable(v["dims"], values, {a: _value(x) for a, x in v["attrs"].items()})
            (coords if v["coord"] else data)[name] = var
            encoding[name] = {e: _value(x) for e, x in v["encoding"].items()}
    ds = xr.Dataset(data, coords=coords, attrs={a: _value(x) for a, x in meta["attrs"].items()})
    return ds, encoding
