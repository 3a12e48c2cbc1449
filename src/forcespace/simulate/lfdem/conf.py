"""Import an LF_DEM initial configuration (`import-lfdem --conf`) into a configuration file
(docs/contracts.md "configuration.nc").

LF_DEM's initial-configuration format: two header lines, `# np1 np2 vf lx ly lz vf1 vf2 disp` and
then their values, then one line per particle, x y z radius (2D: y = 0, positions in
[0, Lx) x [0, Lz)). The axes are those of the run import (`forcespace.simulate.lfdem.importer`):
x and z become our x and y.
"""

from __future__ import annotations

import builtins
import json

import numpy as np

from forcespace.errors import ContractError
from forcespace.simulate.lfdem.files import read_lines
from forcespace.simulate.lfdem.importer import NOTES, lees_edwards_wrap

#: header fields of LF_DEM's initial-configuration files that the import needs
CONF_HEADER = ("np1", "np2", "lx", "ly", "lz")
CONF_COLUMNS = ("x", "y", "z", "radius")


def read_conf(path) -> tuple:
    """LF_DEM's initial-configuration format as a forcespace.simulate.configuration.Configuration.

    Two header lines, `# np1 np2 vf lx ly lz vf1 vf2 disp` and then their values, then one line per
    particle: x y z radius (2D: y = 0, positions in [0, Lx) x [0, Lz)). x and z become our x and y,
    disp (the initial Lees-Edwards shift) our lees_edwards_shift modulo Lx. Returns (configuration,
    header values); errors name the file and line (file:line).

    The configuration's radius (N,), position (N, 2) and box (2,) in a (docs/contracts.md "configuration.nc").
    """
    from forcespace.simulate.configuration import Configuration, validate

    lines = read_lines(path)
    at = lambda number: f"{path}:{number}"  # noqa: E731
    header = _conf_header(lines, at)
    n = builtins.int(header["np1"] + header["np2"])
    if header["ly"] != 0:
        raise ContractError(
            at(2), "ly", f"is {header['ly']}: only 2D configurations (x-z plane, ly = 0) work"
        )
    values = _conf_particles(lines, at, n)
    box = np.array([header["lx"], header["lz"]])
    shift = header.get("disp", 0.0) % box[0]
    position = lees_edwards_wrap(values[:, [0, 2]], box, shift)
    conf = Configuration(radius=values[:, 3], position=position, box=box, lees_edwards_shift=float(shift))
    validate(conf, path)
    return conf, header


def _conf_header(lines, at) -> dict:
    """The two header lines (names, then values) as a dict of floats, with whole particle counts."""
    if len(lines) < 2 or not all(lines[k].lstrip().startswith("#") for k in (0, 1)):
        raise ContractError(
            at(1),
            None,
            "expected LF_DEM's two header lines, '# np1 np2 vf lx ly lz vf1 vf2 disp' and its values",
        )
    names, tokens = lines[0].lstrip()[1:].split(), lines[1].lstrip()[1:].split()
    missing = [key for key in CONF_HEADER if key not in names]
    if missing:
        raise ContractError(at(1), None, f"header names {names} lack {missing}")
    if len(tokens) != len(names):
        raise ContractError(at(2), None, f"{len(tokens)} header values for the {len(names)} names of line 1")
    header = {}
    for key, token in zip(names, tokens, strict=True):
        try:
            header[key] = float(token)
        except ValueError:
            raise ContractError(at(2), key, f"header value {token!r} is not a number") from None
    for key in ("np1", "np2"):
        if not (header[key] >= 0 and float(header[key]).is_integer()):
            raise ContractError(at(2), key, f"is {header[key]}, not a particle count")
    return header


def _conf_particles(lines, at, n: int) -> np.ndarray:
    """The particle lines (x y z radius, y = 0, radius > 0) as an (n, 4) array; comments and blank
    lines are skipped, and there must be exactly n of them."""
    rows, numbers = [], []
    for number, line in enumerate(lines[2:], start=3):
        text = line.strip()
        if not text or text.startswith("#"):
            continue
        fields = text.split()
        if len(fields) < len(CONF_COLUMNS):
            raise ContractError(
                at(number), None, f"has {len(fields)} columns, expected {len(CONF_COLUMNS)}: x y z radius"
            )
        row = []
        for name, token in zip(CONF_COLUMNS, fields, strict=False):
            try:
                row.append(float(token))
            except ValueError:
                raise ContractError(at(number), name, f"value {token!r} is not a number") from None
        if not np.all(np.isfinite(row)):
            raise ContractError(at(number), None, f"non-finite value in {fields[:4]}")
        if row[1] != 0:
            raise ContractError(at(number), "y", f"is {row[1]}: a 2D configuration has y = 0")
        if row[3] <= 0:
            raise ContractError(at(number), "radius", f"is {row[3]}, must be > 0")
        rows.append(row)
        numbers.append(number)
    if len(rows) != n:
        last = numbers[-1] if numbers else 2
        raise ContractError(at(last), None, f"{len(rows)} particle lines, the header says np1 + np2 = {n}")
    return np.array(rows)


def import_conf(path, out, history: str) -> tuple:
    """Read an LF_DEM initial configuration and write it as a configuration file; returns
    (configuration, header).

    The file written: docs/contracts.md "configuration.nc".
    """
    from forcespace.simulate.configuration import write_configuration

    conf, header = read_conf(path)
    attrs = {
        "source": "LF_DEM initial configuration",
        "lfdem_file": str(path),
        "lfdem_header": json.dumps(header),
        "axes": NOTES["axes"],
    }
    if "vf" in header:
        attrs["lfdem_vf"] = header["vf"]  # LF_DEM's nominal value; phi is recomputed from radii and box
    parameters = {"conf": str(path), "phi": conf.phi, "n": builtins.int(conf.radius.size)}
    write_configuration(
        conf, out, parameters, history, "LF_DEM initial configuration imported by forcespace", attrs
    )
    return conf, header
