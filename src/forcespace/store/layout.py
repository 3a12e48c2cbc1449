"""The store's format, store-3: a directory tree with a JSON index (docs/contracts.md "store").

    STORE/store.json          the index: format, commit, runs (parameters, fingerprint), files
    STORE/files/<path>.npz    a results file (path relative to results/), whole or reduced, packed
    STORE/snakemake/<path>.json  Snakemake's provenance record of that file (.snakemake/metadata)

Every path in the store is relative, so that git holds it on any machine. What a results file
becomes is decided by its path (`kind_of`) and by the export (the figures' runs, the files a stored
command makes again): the big per-snapshot files (a run's pair data, its tilings) are dropped, and
of every snapshot's reductions the store keeps what the claims and figures read.
store-2 differs from store-1 in the per-segment reductions (curves and counts, not MST lengths and
points), the run's potential-run outputs (made again on import) and the packing (one npz a file);
store-3 from store-2 in real-space dN_c/ds (a segment's moments, not each snapshot's), the end
state's time series (kept once, in the segments: `series_from`) and the MD (what the claims and
Fig. 10 read). Older stores read as they were written. A store-3 store may also hold a run's
in-flight checkpoint (kind checkpoint), so that a segment stopped midway continues on another
machine; a reader without that kind refuses the store by name.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

from forcespace.errors import UserError

#: the format written (bump when a reader of an older store would misread this one)
STORE_VERSION = "store-3"
#: the formats this version reads: store-1 (MST lengths, points and potential files kept whole)
READABLE = ("store-1", "store-2", "store-3")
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
#:   figure       (set by the export, not by the path) a figure's run's tiles.nc and sim.nc, and
#:                the segment's tiles.nc that holds the snapshot drawn: its time series and that
#:                snapshot (results/figure_runs.json names the runs and the snapshot)
#:   joined       (set by the export) a run's clusters and coarse files, the joins of its segments'
#:                ones (kept whole): no stored file, the import joins them again, value for value
#:   start_state  (store-2, set by the export) an end state read only as another run's step-up start:
#:                its radii, positions and box (store.reductions.start_state_of)
#:   curves       (store-2) a segment's clusters.nc: per snapshot N_c(s) on the grids (integers) and
#:                dN_c/ds* (float32) instead of the MST lengths (clusters.dataset.as_curves), and
#:                (store-3) real-space dN_c/ds as its moments (store.reductions.curves_of)
#:   counts       (store-2) a segment's coarse_segment.nc: its pair counts and point counts per l_bin,
#:                without the kept vertices (but for a figure's run, which keeps them: kind whole)
#:   rebuilt      (store-2, set by the export) a run's potential-run outputs (potential.nc and
#:                coarse.nc at every l_bin): no stored file, the import runs the stored command on
#:                the imported counts (deterministic)
#:   checkpoint   a run's in-flight checkpoint (the segment being made: its whole dynamic state),
#:                kept whole, so the segment resumes from it after an import; a finished segment
#:                removes its checkpoint, so only segments stopped midway have one
#:   skipped      logs and the rest of checkpoints/: no rule's input, not kept
#:   whole        everything else (stage outputs, MD states, claims, figures, costs), byte for byte
KINDS = (
    ("end_state", re.compile(rf"sim/seg\d+/{KEY}\.end\.nc")),
    ("segment", re.compile(rf"sim/seg\d+/{KEY}\.nc")),
    ("series", re.compile(rf"sim/{KEY}\.nc")),
    ("dropped", re.compile(rf"tiles/(seg\d+/)?{KEY}\.nc")),
    ("curves", re.compile(rf"clusters/seg\d+/{KEY}\.nc")),
    ("counts", re.compile(rf"coarse/seg\d+/{KEY}\.nc")),
    ("checkpoint", re.compile(rf"checkpoints/{KEY}\.ckpt\.nc")),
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
    suffix = next((s for s in (".end.nc", ".ckpt.nc") if name.endswith(s)), None)
    stem = name[: -len(suffix)] if suffix else name.rsplit(".", 1)[0]
    return stem if re.fullmatch(KEY, stem) else None


def read_index(store) -> dict:
    """The index of the store at `store`; refuses a missing index or another format by name. Its fields:
    docs/contracts.md "store"."""
    path = Path(store) / INDEX
    if not path.is_file():
        raise UserError(f"{path}: no store index (make one with store-export)")
    try:
        index = json.loads(path.read_text())
    except json.JSONDecodeError as err:
        raise UserError(f"{path}: not a store index ({err})") from err
    if index.get("format") not in READABLE:
        raise UserError(
            f"{path}: field format is {index.get('format')!r}, this version reads "
            f"{' and '.join(map(repr, READABLE))}"
        )
    for field in INDEX_FIELDS:
        if field not in index:
            raise UserError(f"{path}: field {field} is missing")
    for rel, entry in index["files"].items():
        for field in ENTRY_FIELDS[entry.get("kind")] if entry.get("kind") in ENTRY_FIELDS else ["kind"]:
            if field not in entry:
                raise UserError(f"{path}: files/{rel}: field {field} is missing")
        if entry["kind"] not in ENTRY_FIELDS:
            raise UserError(f"{path}: files/{rel}: field kind is {entry['kind']!r}, not a store kind")
        if entry["kind"] == "rebuilt" and entry["command"] not in index.get("commands", {}):
            raise UserError(f"{path}: files/{rel}: field command is {entry['command']!r}, not in commands")
    return index


#: the index's fields, and each file entry's by kind (a store that lacks one is refused by name)
INDEX_FIELDS = ("format", "commit", "runs", "files")
_STORED = ("kind", "order", "bytes", "sha256")
#: the kinds with a stored file
STORED_KINDS = (
    "end_state", "start_state", "segment", "series", "figure", "curves", "counts", "checkpoint", "whole",
)  # fmt: skip
ENTRY_FIELDS = {
    **{kind: _STORED for kind in STORED_KINDS},
    "dropped": ("kind", "order"),
    "joined": ("kind", "order"),
    "rebuilt": ("kind", "order", "command"),
}


def write_index(store, index: dict) -> Path:
    """Write `index` (docs/contracts.md "store") as the store's JSON index file; returns its path."""
    path = Path(store) / INDEX
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(index, indent=1, sort_keys=True) + "\n")
    return path


def store_size(store) -> dict:
    """Bytes in the store: {"total", "index", "per_run": {key: bytes}, "study": bytes, "records",
    "figures", "per_kind": {kind: bytes of the runs' files}} (a run's share is its segment, end-state
    and series files, its segments' reductions and its per-run stage files; "figures" the files kept
    for the snapshot a figure draws, entry field `drawn`: a few runs' of a study, not every run's)."""
    root = Path(store)
    index = read_index(store)
    per_run = {key: 0 for key in index["runs"]}
    study, figures, total = 0, 0, (root / INDEX).stat().st_size
    per_kind: dict = {}
    for rel, entry in index["files"].items():
        if "bytes" not in entry:  # dropped, joined, rebuilt: no stored file
            continue
        size = entry["bytes"]
        total += size
        key = run_key(rel)
        if entry.get("drawn"):
            figures += size
        elif key in per_run:
            per_run[key] += size
            per_kind[entry["kind"]] = per_kind.get(entry["kind"], 0) + size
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
        "figures": figures,
        "per_kind": per_kind,
    }


def losses(old: dict, new: dict) -> list[str]:
    """What the store index `new` has lost of `old` (both as read_index gives them), one line each:
    a run missing, a run at a lower final strain, or one whose segments are not old's continued
    (old's segment_ends a prefix of new's); a stored file missing (a checkpoint excepted: its
    segment may since have finished). Empty when `new` holds all of `old` and perhaps more."""
    lost = []
    for key, run in old["runs"].items():
        grown = new["runs"].get(key)
        if grown is None:
            lost.append(f"run {key}: missing")
        elif grown["final_strain"] < run["final_strain"] - 1e-9:
            lost.append(f"run {key}: final strain {grown['final_strain']:g} below {run['final_strain']:g}")
        elif grown["segment_ends"][: len(run["segment_ends"])] != run["segment_ends"]:
            lost.append(
                f"run {key}: segment ends {grown['segment_ends']} do not continue {run['segment_ends']}"
            )
    for rel, entry in old["files"].items():
        if entry["kind"] != "checkpoint" and rel not in new["files"]:
            lost.append(f"file {rel} ({entry['kind']}): missing")
    return lost
