"""Snakemake's provenance records of the stored files (its .snakemake/metadata), carried along.

Snakemake decides a rerun from a file's record (the rule's parameters, input list, code and
software stack) and its modification time against its inputs' and the rule's script's. The store
keeps each file's record as it was, so that on another machine the same triggers fire: a raised
simulate.strain changes the last segment's end, a rerun trigger, as it does where the study ran.
The records name files relative to the workflow directory; a record's file name is the file's
path in urlsafe base64, cut into parts of at most 254 characters (Snakemake's own layout).
"""

from __future__ import annotations

import os
from base64 import urlsafe_b64encode
from pathlib import Path

METADATA = Path(".snakemake") / "metadata"
PART = 254


def record_path(workdir, path: str) -> Path:
    """Where Snakemake keeps the record of `path` (relative to the workflow directory)."""
    b64 = urlsafe_b64encode(path.encode()).decode()
    parts = [b64[i : i + PART] for i in range(0, len(b64), PART)]
    return Path(workdir, METADATA, *parts)


def read_record(workdir, path: str) -> bytes | None:
    """The Snakemake record of `path` (relative to the workflow directory) as stored, or None when it has
    none."""
    record = record_path(workdir, path)
    return record.read_bytes() if record.is_file() else None


def write_record(workdir, path: str, record: bytes) -> None:
    """Write `record` as the Snakemake record of `path` (relative to the workflow directory), atomically."""
    target = record_path(workdir, path)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_name(target.name + ".tmp")
    tmp.write_bytes(record)
    os.replace(tmp, target)
