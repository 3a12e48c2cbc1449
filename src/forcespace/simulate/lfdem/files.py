"""LF_DEM's text files as written: plain or gzipped lines, the header / column-description /
snapshot-block structure of its data_, par_, int_ and st_ files (`LFDEMFile`), its parameter file,
the columns the import reads, and the precision of printed values (`halfulp`).

Readers only: the conversion into forcespace's conventions is `forcespace.simulate.lfdem.importer`
(runs) and `forcespace.simulate.lfdem.conf` (initial configurations). Errors name the file, the
field and the line (`ContractError`).
"""

from __future__ import annotations

import builtins
import gzip
import re
from pathlib import Path

import numpy as np

from forcespace.errors import ContractError

# columns needed, by the start of their header description
PAR_COLUMNS = {
    "index": "particle index",
    "radius": "radius",
    "position": "position",
    "velocity": "velocity",
    "angular_velocity": "angular velocity",
}
INT_COLUMNS = {
    "i": "particle 1 label",
    "j": "particle 2 label",
    "state": "contact state",
    "normal": "normal vector",
    "gap": "dimensionless gap",
    "lub_normal": "normal part of the lubrication force",
    "lub_tangential": "tangential part of the lubrication force",
    "contact_normal": "norm of the normal part of the contact force",
    "contact_tangential": "tangential part of the contact force",
    "repulsive_normal": "norm of the normal repulsive force",
}
DATA_COLUMNS = {
    "time": "time",
    "strain": "cumulated shear strain",
    "shear_rate": "shear rate",
    "viscosity": "viscosity",
    "viscosity_contact": "Viscosity(contact)",
    "viscosity_dashpot": "Viscosity(dashpot)",
    "viscosity_hydro": "Viscosity(hydro)",
    "viscosity_repulsion": "Viscosity(repulsion)",
    "n1_viscosity": "N1 viscosity",
    "pressure": "particle pressure",
    "min_gap": "min gap",
    "contact_number": "contact number",
    "frictional_contact_number": "frictional contact number",
    "interaction_number": "number of interaction",
    "kn": "kn",
    "kt": "kt",
    "kr": "kr",
}
ST_PARTS = ("total", "contact", "dashpot", "hydro", "repulsion")
# LF_DEM tensor order (xx, xy, xz, yz, yy, zz) -> our (xx, xy, yy) = LF_DEM (xx, xz, zz)
ST_COMPONENTS = {"xx": 0, "xy": 2, "yy": 5}


def read_lines(path) -> list[str]:
    """Lines of a plain or gzipped text file (gzip detected by its magic bytes)."""
    path = Path(path)
    if not path.is_file():
        raise ContractError(path, None, "LF_DEM file does not exist")
    with open(path, "rb") as handle:
        magic = handle.read(2)
    opener = gzip.open if magic == b"\x1f\x8b" else open
    try:
        with opener(path, "rt", encoding="ascii") as handle:
            return handle.read().splitlines()
    except (OSError, UnicodeDecodeError, EOFError) as err:
        raise ContractError(path, None, f"cannot read as LF_DEM text ({err})") from err


class LFDEMFile:
    """One LF_DEM output file: header values, column map, and numeric blocks (one per snapshot).

    `header` holds the `# key value` lines, `columns` maps each header description to its
    0-based column slice, `blocks` is a list of (meta, rows, first_line) with `meta` from the
    `# key : value` lines before each block (strain, shear disp, ...) and `rows` a float array.
    """

    def __init__(self, path):
        self.path = Path(path)
        self.header: dict[str, str] = {}
        self.columns: dict[str, slice] = {}
        self.blocks: list[tuple[dict, np.ndarray, int]] = []
        self._parse(read_lines(path))

    def _parse(self, lines):
        meta, rows, first = {}, [], 0
        ncol = 0
        for number, line in enumerate(lines, start=1):
            text = line.strip()
            if not text:
                continue
            if text.startswith("#"):
                body = text[1:].strip()
                col = re.match(r"^(\d+)(?:-(\d+))?:\s*(.*)$", body)
                if col:
                    lo = builtins.int(col.group(1))
                    hi = builtins.int(col.group(2) or lo)
                    self.columns[col.group(3).strip()] = slice(lo - 1, hi)
                    ncol = max(ncol, hi)
                elif ":" in body:  # per-snapshot meta line
                    if rows:
                        self._close(meta, rows, first, ncol)
                        meta, rows = {}, []
                    key, _, value = body.partition(":")
                    meta[key.strip()] = self._number(value.strip(), number, key.strip())
                else:
                    key, _, value = body.partition(" ")
                    self.header[key] = value.strip()
                continue
            if not rows:
                first = number
            rows.append((number, text.split()))
        if rows:
            self._close(meta, rows, first, ncol)
        if not self.columns:
            raise ContractError(self.path, None, "no column descriptions ('#1: ...') in the header")

    def _number(self, token, line, field):
        try:
            return float(token)
        except ValueError:
            raise ContractError(self.path, field, f"line {line}: value {token!r} is not a number") from None

    def _close(self, meta, rows, first, ncol):
        for number, tokens in rows:
            # data_ lines may carry trailing columns beyond the description (e.g. "28-30")
            if len(tokens) < ncol:
                raise ContractError(
                    self.path, None, f"line {number}: has {len(tokens)} columns, header describes {ncol}"
                )
        try:
            values = np.array([tokens[:ncol] for _, tokens in rows], dtype=float)
        except ValueError:
            names = {c: name for name, s in self.columns.items() for c in range(s.start, s.stop)}
            for number, tokens in rows:
                for c, token in enumerate(tokens[:ncol]):
                    try:
                        float(token)
                    except ValueError:
                        field = f"column {c + 1} ({names.get(c, '?')})"
                        raise ContractError(
                            self.path, field, f"line {number}: value {token!r} is not a number"
                        ) from None
            raise
        if not np.all(np.isfinite(values)):
            bad = np.argwhere(~np.isfinite(values))[0]
            raise ContractError(
                self.path, f"column {bad[1] + 1}", f"line {rows[bad[0]][0]}: non-finite value"
            )
        self.blocks.append((dict(meta), values, first))

    def column(self, description: str) -> slice:
        """Column slice of the header description starting with `description` (exact match first)."""
        if description in self.columns:
            return self.columns[description]
        for name, s in self.columns.items():
            if name.startswith(description):
                return s
        raise ContractError(self.path, description, "column is missing from the header")

    def header_float(self, key: str) -> float:
        if key not in self.header:
            raise ContractError(self.path, key, f"header line '# {key} ...' is missing")
        return self._number(self.header[key].split()[0], "header", key)

    def meta(self, block: int, key: str) -> float:
        meta, _, first = self.blocks[block]
        if key not in meta:
            raise ContractError(
                self.path, key, f"snapshot starting at line {first}: '# {key} : ...' is missing"
            )
        return meta[key]


def read_parameter_file(path) -> dict:
    """LF_DEM parameter file (`key = value;`, C comments) as a dict of strings."""
    text = "\n".join(read_lines(path))
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    params = {}
    for statement in text.split(";"):
        statement = re.sub(r"(#|//).*", "", statement).strip()
        if "=" in statement:
            key, _, value = statement.partition("=")
            params[key.strip()] = value.strip()
    return params


def halfulp(values):
    """Half a unit of the 6th significant digit (LF_DEM prints %g): the rounding of printed values.

    values of any shape, e.g. (N, 2), in any units; returns that shape in those units.
    """
    v = np.abs(np.asarray(values, dtype=float))
    out = np.zeros_like(v)
    nz = v > 0
    out[nz] = 0.5 * 10.0 ** (np.floor(np.log10(v[nz])) - 5)
    return out
