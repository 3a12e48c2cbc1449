"""The two errors every stage raises on bad input; `python -m forcespace` prints either as one line
naming the file, field and value, and exits with code 2 (forcespace.cli)."""

from __future__ import annotations


class UserError(Exception):
    """Bad input from the user (an option, a config value, a missing file)."""


class ContractError(ValueError):
    """A netCDF file (or the data meant for one) breaks its contract (docs/contracts.md)."""

    def __init__(self, path, variable, message):
        self.path, self.variable = str(path), variable
        where = f"{self.path}: variable {variable!r}" if variable else self.path
        super().__init__(f"{where}: {message}")
