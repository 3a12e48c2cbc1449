"""netCDF data contracts (docs/contracts.md): write atomically, read with validation.

Every file carries CF-1.10 style global attributes `title`, `forcespace_version`, `parameters`
(JSON of every parameter that made it), `seed` and `history`, and a `units` attribute on every
variable. Variable-length per-snapshot data uses the CF contiguous ragged array form: a count
variable whose `sample_dimension` attribute names the flattened dimension.
"""

from __future__ import annotations

import contextlib
import contextvars
import datetime
import json
import os
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from forcespace import __version__
from forcespace.errors import ContractError

# --------------------------------------------------------------------------- writing

#: the `python -m forcespace` command line being run, set by forcespace.cli.main, recorded in every
#: file written under it (attribute `command`) so that any output can be rerun on its own
COMMAND: contextvars.ContextVar[list[str] | None] = contextvars.ContextVar("command", default=None)

# The attribute that marks an imported study's stand-in for a file the store dropped (its value says why).
PLACEHOLDER = "store_placeholder"


def is_placeholder(path) -> bool:
    """Whether the netCDF file at `path` is a store placeholder (it holds no data, only the reason)."""
    with xr.open_dataset(path) as ds:
        return PLACEHOLDER in ds.attrs


def command_line(stage: str, argv=None) -> str:
    """The command being run, as text for `history`: the `python -m forcespace` argv set by
    forcespace.cli.main (also when a rule script runs the stage in-process), else `stage` and `argv`."""
    run = COMMAND.get()
    words = run if run is not None else [stage, *map(str, argv or [])]
    return "python -m forcespace " + " ".join(words)


def global_attrs(title: str, parameters: Mapping, seed: int | None, history: str) -> dict:
    """The global attributes every forcespace file carries. The parameters are stored as JSON, each in its
    schema key's unit; see the global attributes of docs/contracts.md "sim.nc"."""
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    attrs = {
        "Conventions": "CF-1.10",
        "title": title,
        "forcespace_version": __version__,
        "parameters": json.dumps(_jsonable(dict(parameters)), sort_keys=True),
        "seed": -1 if seed is None else int(seed),
        "history": f"{stamp} {history}",
    }
    if COMMAND.get() is not None:
        attrs["command"] = json.dumps(["python", "-m", "forcespace", *COMMAND.get()])
    return attrs


def _jsonable(obj):
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    return obj


def check_writable(path) -> Path:
    """Fail early, before any work, when `path` cannot be written."""
    path = Path(path)
    parent = path.parent if str(path.parent) else Path(".")
    if path.exists() and path.is_dir():
        raise ContractError(path, None, "output path is a directory")
    if not parent.exists():
        try:
            parent.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise ContractError(path, None, f"cannot create output directory: {err}") from err
    if not os.access(parent, os.W_OK):
        raise ContractError(path, None, f"output directory {parent} is not writable")
    return path


def write_dataset(ds: xr.Dataset, path) -> Path:
    """Write `ds` to netCDF4 at `path` atomically (temporary file in the same folder, rename).

    Every data variable must carry a `units` attribute: a missing one is a contract error.
    Each variable keeps its dims and units: the contract of each file (docs/contracts.md "sim.nc" and the
    others) lists them."""
    path = check_writable(path)
    for name, var in ds.variables.items():
        if "units" not in var.attrs and name not in ds.dims:
            raise ContractError(path, name, "has no 'units' attribute")
    for key in ("title", "forcespace_version", "parameters", "seed", "history"):
        if key not in ds.attrs:
            raise ContractError(path, None, f"global attribute {key!r} is missing")
    encoding = {
        name: {"zlib": True, "complevel": 1}
        for name, var in ds.data_vars.items()
        if var.dtype.kind in "fiu" and var.size > 1024
    }
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="netcdf4", format="NETCDF4", encoding=encoding)
    return path


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_path(path: Path):
    """A temporary path beside `path` that replaces it when the block succeeds and is removed when
    it fails, so a failed stage leaves no partial file. The file gets the mode of any file the
    user creates (0666 less the umask), not mkstemp's private 0600."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_text(text: str, path) -> Path:
    """Write a text file atomically (as `write_dataset`)."""
    path = check_writable(path)
    with atomic_path(path) as tmp:
        Path(tmp).write_text(text, encoding="utf-8")
    return path


# --------------------------------------------------------------------------- ragged arrays


def ragged_offsets(counts) -> np.ndarray:
    """Start index of each block in the flattened dimension (length len(counts) + 1). `counts` (B,) of the
    B blocks; offsets (B + 1,) int, dimensionless indices (the ragged layout of docs/contracts.md
    "tiles.nc")."""
    return np.concatenate([[0], np.cumsum(np.asarray(counts, dtype=np.int64))])


def ragged_block(ds: xr.Dataset, count_var: str, k: int, names: Sequence[str]) -> dict:
    """Arrays of block `k` of the ragged variables `names` counted by `count_var`. Each array (counts[k],
    ...) in the unit its variable's `units` attribute gives (the ragged layout of docs/contracts.md
    "tiles.nc")."""
    counts = ds[count_var].values
    if not -len(counts) <= k < len(counts):
        raise IndexError(f"block {k} out of range for {len(counts)} blocks")
    offsets = ragged_offsets(counts)
    k = k % len(counts)
    sl = slice(int(offsets[k]), int(offsets[k + 1]))
    return {name: ds[name].values[sl] for name in names}


# --------------------------------------------------------------------------- reading


def open_dataset(path, required: Mapping[str, tuple[str, ...]] = (), attrs: Sequence[str] = ()):
    """Open a netCDF file and check that each `required` variable exists with the given dims.

    Returns the loaded dataset (file closed). Raises ContractError naming the file and variable.
    Each variable with its dims and units as the file's contract gives them (docs/contracts.md "sim.nc" and
    the others)."""
    path = Path(path)
    if not path.exists():
        raise ContractError(path, None, "file does not exist")
    try:
        with xr.open_dataset(path, engine="netcdf4") as handle:
            ds = handle.load()
    except (OSError, ValueError) as err:
        raise ContractError(path, None, f"not a readable netCDF file ({err})") from err
    for name, dims in dict(required).items():
        if name not in ds.variables and PLACEHOLDER in ds.attrs:
            raise ContractError(
                path, name, f"is missing: the file is a placeholder ({ds.attrs[PLACEHOLDER]})"
            )
        if name not in ds.variables:
            raise ContractError(path, name, "is missing")
        if dims is not None and tuple(ds[name].dims) != tuple(dims):
            raise ContractError(path, name, f"has dims {ds[name].dims}, expected {tuple(dims)}")
        if ds[name].dtype.kind == "f" and not np.all(np.isfinite(ds[name].values)):
            raise ContractError(path, name, "contains non-finite values")
    for key in attrs:
        if key not in ds.attrs:
            raise ContractError(path, None, f"global attribute {key!r} is missing")
    return ds


def require_dims(ds: xr.Dataset, path, variables: dict) -> xr.Dataset:
    """Each of `variables` ({name: dims}) present with its dims; NaN allowed (a flagged state point
    carries NaN). A ContractError names the file and the variable. Dims as the file's contract gives them
    (docs/contracts.md "sim.nc" and the others); `ds` returned unchanged."""
    for name, dims in variables.items():
        if name not in ds.variables:
            raise ContractError(path, name, "is missing")
        if tuple(ds[name].dims) != tuple(dims):
            raise ContractError(path, name, f"has dims {ds[name].dims}, expected {tuple(dims)}")
    return ds


def check_ragged(ds: xr.Dataset, path, count_var: str, sample_dim: str) -> None:
    """ContractError unless the counts `count_var` (B,) of `ds` (at `path`) are >= 0 and sum to the length
    of `sample_dim` (the ragged layout of docs/contracts.md "tiles.nc")."""
    counts = ds[count_var].values
    if np.any(counts < 0):
        raise ContractError(path, count_var, "has negative counts")
    n = ds.sizes.get(sample_dim, 0)
    if int(counts.sum()) != n:
        raise ContractError(path, count_var, f"sums to {int(counts.sum())}, but {sample_dim} has {n}")
