"""Value-for-value comparison of two results trees: the check that a refactoring changed nothing.

Every netCDF file under one tree must exist under the other with the same dimensions, variables,
dtypes, variable attributes and values (bit for bit; NaN equals NaN) and the same global
attributes, except those that record when, with which version or how fast a file was made:
`history`, `forcespace_version`, and the measured wall times (`wall_seconds`, `ckpt_wall_seconds`,
`seconds`, `seconds_per_snapshot`, `timing_*`). Files are read raw (no masking or scaling), so a change of
fill value or encoding is a difference too.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import netCDF4
import numpy as np

#: global attributes that may differ between two runs of the same code on the same inputs
VOLATILE_ATTRS = re.compile(
    r"^(history|forcespace_version|wall_seconds|ckpt_wall_seconds|seconds|seconds_per_snapshot|timing_.*)$"
)


def _equal(x, y) -> bool:
    x, y = np.asarray(x), np.asarray(y)
    if x.shape != y.shape or x.dtype != y.dtype:
        return False
    if x.dtype.kind in "fc":
        return bool(np.array_equal(x, y, equal_nan=True))
    return bool(np.array_equal(x, y))


def _attrs(obj) -> dict:
    return {k: obj.getncattr(k) for k in obj.ncattrs()}


def _compare_group(a, b, where: str) -> list[str]:
    diffs = []
    if {k: len(v) for k, v in a.dimensions.items()} != {k: len(v) for k, v in b.dimensions.items()}:
        diffs.append(f"{where}: dimensions differ")
    attrs_a, attrs_b = ({k: v for k, v in _attrs(x).items() if not VOLATILE_ATTRS.match(k)} for x in (a, b))
    for key in sorted(set(attrs_a) | set(attrs_b)):
        if key not in attrs_a or key not in attrs_b or not _equal(attrs_a[key], attrs_b[key]):
            diffs.append(f"{where}: global attribute {key!r} differs")
    for name in sorted(set(a.variables) | set(b.variables)):
        if name not in a.variables or name not in b.variables:
            diffs.append(f"{where}: variable {name!r} only in one file")
            continue
        va, vb = a.variables[name], b.variables[name]
        va.set_auto_maskandscale(False)
        vb.set_auto_maskandscale(False)
        if va.dimensions != vb.dimensions:
            diffs.append(f"{where}: variable {name!r} has dimensions {va.dimensions} against {vb.dimensions}")
        elif not _equal(va[...], vb[...]):
            diffs.append(f"{where}: variable {name!r} values differ")
        attrs_va, attrs_vb = _attrs(va), _attrs(vb)
        if attrs_va.keys() != attrs_vb.keys() or not all(_equal(x, attrs_vb[k]) for k, x in attrs_va.items()):
            diffs.append(f"{where}: attributes of variable {name!r} differ")
    for name in sorted(set(a.groups) | set(b.groups)):
        if name not in a.groups or name not in b.groups:
            diffs.append(f"{where}: group {name!r} only in one file")
        else:
            diffs += _compare_group(a.groups[name], b.groups[name], f"{where}/{name}")
    return diffs


def compare_files(a, b) -> list[str]:
    """Differences between two netCDF files (empty when identical up to VOLATILE_ATTRS)."""
    with netCDF4.Dataset(a) as da, netCDF4.Dataset(b) as db:
        return _compare_group(da, db, str(Path(a).name))


def compare_trees(a, b) -> tuple[int, list[str]]:
    """(number of netCDF files compared, differences) between results trees `a` and `b`."""
    a, b = Path(a), Path(b)
    files_a = {p.relative_to(a) for p in a.rglob("*.nc")}
    files_b = {p.relative_to(b) for p in b.rglob("*.nc")}
    diffs = [f"{rel}: only in {a}" for rel in sorted(files_a - files_b)]
    diffs += [f"{rel}: only in {b}" for rel in sorted(files_b - files_a)]
    for rel in sorted(files_a & files_b):
        diffs += [f"{rel.parent}/{d}" for d in compare_files(a / rel, b / rel)]
    return len(files_a & files_b), diffs


def add_compare_arguments(parser) -> None:
    parser.add_argument("before", help="a results tree (or one netCDF file)")
    parser.add_argument("after", help="the results tree (or netCDF file) to compare with it")


def run_compare(args) -> int:
    """Compare two results trees value for value (every netCDF file, variable and attribute).

    Only history, version and measured wall-time attributes may differ. Exit code 1 lists the
    differences, 0 means identical.
    """
    if Path(args.before).is_file():
        n, diffs = 1, compare_files(args.before, args.after)
    else:
        n, diffs = compare_trees(args.before, args.after)
    if n == 0:
        print(f"compare: no netCDF files under {args.before}", file=sys.stderr)
        return 1
    for d in diffs:
        print(d)
    print(f"compare: {n} netCDF files, {len(diffs)} differences")
    return 1 if diffs else 0


COMMANDS = {"compare": (add_compare_arguments, run_compare)}
