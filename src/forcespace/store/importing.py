"""store-import: a store into a workflow's results/, as Snakemake sees a finished study.

Before a file is written, every run's stored fingerprint is checked against this simulator's: a
store whose runs this code would not reproduce is refused, naming the runs and both fingerprints.
Then every file comes back (a dropped one as a placeholder that says where its reductions are)
with its Snakemake record, and the files get modification times in their stored order, ending now:
each is newer than its inputs, as where the study ran, and than the scripts of a fresh clone (whose
modification times are those of the clone). A dry run then schedules only what the store lacks.
"""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path

import xarray as xr

from forcespace.errors import UserError
from forcespace.io import PLACEHOLDER, global_attrs, write_dataset
from forcespace.store import layout, packing, records
from forcespace.store.fingerprint import simulator_fingerprint
from forcespace.store.reductions import with_mean_curves

#: the modification times of the imported files are this far apart, in their stored order
MTIME_STEP_NS = 1_000_000


def check_fingerprints(index: dict, store) -> None:
    """Refuse a store whose runs this simulator would not reproduce (UserError naming each run)."""
    differ = []
    for key, run in sorted(index["runs"].items()):
        current = simulator_fingerprint(run["parameters"])
        if current != run["fingerprint"]:
            differ.append(
                f"{key} (stored {run['fingerprint']}, commit {run['commit']}; this simulator {current})"
            )
    if differ:
        raise UserError(
            f"store {store}: this simulator would not reproduce the stored trajectory of run "
            f"{'; run '.join(differ)}: continue the study with the stored commit"
        )


def placeholder(path: Path, rel: str, store) -> None:
    """A dropped file's stand-in: an empty netCDF whose attributes say what it was."""
    ds = xr.Dataset()
    ds.attrs.update(global_attrs("forcespace store placeholder", {"store": str(store)}, None, "store-import"))
    held = (
        "its replica's state.nc holds its labels"
        if rel.startswith("md/")
        else "its snapshots' reductions are the run's clusters, coarse and potential files"
    )
    ds.attrs[PLACEHOLDER] = (
        f"{rel} was dropped by the store ({layout.STORE_VERSION}): {held}; rerun its rule to make it again"
    )
    write_dataset(ds, path)


def rejoin(results: Path, rel: str, target: Path) -> None:
    """A run's clusters or coarse file, joined again from its segments' files (imported before it:
    the stored order is that of the modification times, and a join is newer than its inputs). The joined
    file as docs/contracts.md "clusters.nc" or "coarse.nc" gives it, written at `target`."""
    import re

    key, stage = layout.run_key(rel), layout.joined_from(rel)
    paths = sorted(
        results.glob(f"{stage}/seg*/{key}.nc"), key=lambda p: int(re.sub(r"\D", "", p.parent.name))
    )
    if stage == "clusters":
        from forcespace.clusters.dataset import join_clusters, read_clusters

        segments = [read_clusters(p) for p in paths]
        out = join_clusters(segments, paths, {"segments": len(paths)}, "store-import")
    else:
        from forcespace.potential.segments import join_segments, run_coarse

        run = join_segments(paths, {})
        l_bins = [f"{v:g}" for v in run["l_bin"].values]
        wanted = rel.split("/")[1][len("lbin") :] if rel.count("/") == 2 else l_bins[0]
        if wanted not in l_bins:
            raise UserError(f"store-import: {rel}: no l_bin {wanted} in the segments' files {paths[0]}")
        out = run_coarse(run, l_bins.index(wanted), {"segments": len(paths)}, "store-import")
    write_dataset(out, target)


def rebuild(command: list[str], stored_prefix: str, prefix: str, workdir: Path, store) -> None:
    """Run a stored command (`export.rebuilt_command`) in `workdir`, its paths moved from the
    study's results directory to this one; its inputs were imported before it (stored order)."""
    import contextlib

    from forcespace.cli import main

    argv = [
        f"{prefix}/{a[len(stored_prefix) + 1 :]}" if a.startswith(f"{stored_prefix}/") else a for a in command
    ]
    with contextlib.chdir(workdir):
        code = main(argv)
    if code != 0:
        raise UserError(
            f"store {store}: the stored command {' '.join(command)} failed here (exit code {code})"
        )


def date_directories(results, written) -> None:
    """Give every directory below `results` that holds a file of `written` the modification time of
    its newest file: a directory output (md_bisect's rho directories) is then as new as its contents,
    as where the study ran, and not older than the inputs imported after it was created."""
    results = Path(results).resolve()
    newest: dict[Path, int] = {}
    for target in written:
        stamp = Path(target).stat().st_mtime_ns
        for parent in Path(target).resolve().parents:
            if parent == results or results not in parent.parents:
                break
            newest[parent] = max(newest.get(parent, stamp), stamp)
    for directory, stamp in newest.items():
        os.utime(directory, ns=(stamp, stamp))


def import_study(store, results, workdir=None, force=False, log=print) -> dict:
    """Write the store at `store` into `results` (and its records into `workdir`/.snakemake). Returns the
    store's index (docs/contracts.md "store")."""
    store, results = Path(store), Path(results)
    workdir = Path(workdir) if workdir is not None else results.parent
    index = layout.read_index(store)
    check_fingerprints(index, store)
    results.mkdir(parents=True, exist_ok=True)
    prefix = results.resolve().relative_to(workdir.resolve()).as_posix()
    present = [rel for rel in index["files"] if (results / rel).exists()]
    if present and not force:
        raise UserError(
            f"--results {results} already holds {len(present)} of the store's files (e.g. {present[0]}): "
            "import into a fresh clone, or pass --force to overwrite them"
        )
    written, commands_run = [], set()
    for rel, entry in sorted(index["files"].items(), key=lambda item: item[1]["order"]):
        target = results / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        if entry["kind"] == "dropped":
            placeholder(target, rel, store)
        elif entry["kind"] == "joined":
            rejoin(results, rel, target)
        elif entry["kind"] == "rebuilt":  # one command makes all its outputs, at its first
            if entry["command"] not in commands_run:
                command = index["commands"][entry["command"]]
                rebuild(command, index.get("results", prefix), prefix, workdir, store)
                commands_run.add(entry["command"])
            if not target.is_file():
                raise UserError(f"store {store}: files/{rel}: the stored command did not write it")
        else:
            source = store / layout.FILES / rel
            parts = packing.packed_files(source) if entry.get("packed") else [source]
            if not all(p.is_file() for p in parts) or sum(p.stat().st_size for p in parts) != entry["bytes"]:
                raise UserError(
                    f"store {store}: file {layout.FILES}/{rel} is missing or not the indexed size"
                )
            if entry.get("packed"):
                # an end state's time series, its run's segments' end to end (store-3)
                extra = [store / layout.FILES / seg for seg in entry.get("series_from", [])]
                for seg, path in zip(entry.get("series_from", []), extra, strict=True):
                    if not all(p.is_file() for p in packing.packed_files(path)):
                        raise UserError(
                            f"store {store}: files/{rel}: field series_from names {seg}, not stored"
                        )
                packing.unpack(source, target, extra)
            else:
                shutil.copyfile(source, target)
            if entry["kind"] == "curves":
                write_dataset(with_mean_curves(xr.load_dataset(target)), target)
        if entry.get("record"):
            records.write_record(
                workdir, f"{prefix}/{rel}", (store / layout.RECORDS / f"{rel}.json").read_bytes()
            )
        written.append(target)
    now = time.time_ns()
    for k, target in enumerate(written):
        stamp = now - (len(written) - k) * MTIME_STEP_NS
        os.utime(target, ns=(stamp, stamp))
    date_directories(results, written)
    log(f"store-import: {len(index['runs'])} runs, {len(written)} files from {store} -> {results}")
    return index
