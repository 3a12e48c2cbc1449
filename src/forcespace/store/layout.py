"""The store's format, store-1: a directory tree with a JSON index (docs/contracts.md "store").

    STORE/store.json          the index: format, commit, runs (parameters, fingerprint), files
    STORE/files/<path>        a results file (path relative to results/), whole or reduced
    STORE/snakemake/<path>.json  Snakemake's provenance record of that file (.snakemake/metadata)

Every path in the store is relative, so that git holds it on any machine. What a results file
becomes is decided by its path alone (`kind_of`): the big per-snapshot files (a run's pair data,
its tilings) are dropped, their reductions kept.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

from forcespace.errors import UserError

#: store-1: the first format (bump when a reader of an older store would misread this one)
STORE_VERSION = "store-1"
INDEX = "store.json"
FILES = "files"
RECORDS = "snakemake"

#: a run's state key in file names
KEY = r"phi[0-9.]+_sigma[0-9.e+-]+"

#: what each results file becomes in the store, by path (relative to results/); first match wins
#:   segment      a strain segment: its samples and attributes, its snapshots counted, not kept
#:   end_state    a segment's end state: kept whole where a continuation starts from it, else dropped
#:   series       a run's sim.nc: its time series and attributes (the rheology's input), no snapshots
#:   dropped      pair data and tilings of every snapshot, the run's and each segment's (their
#:                reductions are the clusters and coarse files of each segment, kept whole, and the
#:                run's clusters, coarse and potential files); written back as a placeholder
#:   figure       (set by the export, not by the path) a figure's run's tiles.nc and sim.nc: its
#:                time series and its first and last snapshots, the ones the figures draw
#:   joined       (set by the export) a run's clusters and coarse files, the joins of its segments'
#:                ones (kept whole): no stored file, the import joins them again, value for value
#:   skipped      logs and in-flight checkpoints: no rule's input, not kept
#:   whole        everything else (stage outputs, MD states, claims, figures, costs), byte for byte
KINDS = (
    ("end_state", re.compile(rf"sim/seg\d+/{KEY}\.end\.nc")),
    ("segment", re.compile(rf"sim/seg\d+/{KEY}\.nc")),
    ("series", re.compile(rf"sim/{KEY}\.nc")),
    ("dropped", re.compile(rf"tiles/(seg\d+/)?{KEY}\.nc")),
    ("skipped", re.compile(r"(checkpoints|logs)/.*")),
    ("whole", re.compile(r".*")),
)


#: a run's files that are joins of its segments' reductions (kept once, per segment): stored as an
#: index entry only when the run's segment-0 file (the group) exists, and rebuilt by the import
JOINED = re.compile(rf"(clusters|coarse)/(lbin[0-9.]+/)?({KEY})\.nc")


def joined_from(path: str) -> str | None:
    """The stage directory (clusters, coarse) whose per-segment files `path` is joined from, or None."""
    match = JOINED.fullmatch(path)
    if match is None or (match.group(1) == "clusters" and match.group(2)):
        return None
    return match.group(1)


def kind_of(path: str) -> str:
    """The store kind of a results file from its path relative to results/ (`KINDS`)."""
    return next(kind for kind, pattern in KINDS if pattern.fullmatch(path))


def run_key(path: str) -> str | None:
    """The run a results file belongs to (its name is the run's key), or None (a study-level file)."""
    name = path.rsplit("/", 1)[-1]
    stem = name[: -len(".end.nc")] if name.endswith(".end.nc") else name.rsplit(".", 1)[0]
    return stem if re.fullmatch(KEY, stem) else None


def read_index(store) -> dict:
    """The index of the store at `store`; refuses a missing index or another format by name."""
    path = Path(store) / INDEX
    if not path.is_file():
        raise UserError(f"{path}: no store index (make one with store-export)")
    index = json.loads(path.read_text())
    if index.get("format") != STORE_VERSION:
        raise UserError(
            f"{path}: field format is {index.get('format')!r}, this version reads {STORE_VERSION!r}"
        )
    return index


def write_index(store, index: dict) -> Path:
    path = Path(store) / INDEX
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(index, indent=1, sort_keys=True) + "\n")
    return path


def store_size(store) -> dict:
    """Bytes in the store: {"total", "index", "per_run": {key: bytes}, "study": bytes} (a run's
    share is its segment, end-state and series files and its per-run stage files)."""
    root = Path(store)
    index = read_index(store)
    per_run = {key: 0 for key in index["runs"]}
    study, total = 0, (root / INDEX).stat().st_size
    for rel, entry in index["files"].items():
        if entry["kind"] in ("dropped", "joined"):
            continue
        size = entry["bytes"]
        total += size
        key = run_key(rel)
        if key in per_run:
            per_run[key] += size
        else:
            study += size
    records = (
        sum(p.stat().st_size for p in (root / RECORDS).rglob("*.json")) if (root / RECORDS).is_dir() else 0
    )
    return {
        "total": total + records,
        "index": (root / INDEX).stat().st_size,
        "per_run": per_run,
        "study": study,
        "records": records,
    }
