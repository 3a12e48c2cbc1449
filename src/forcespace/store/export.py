"""store-export: a study's results/ into the store (docs/design.md "The study store").

Every results file becomes what its path's kind says (forcespace.store.layout.KINDS). Per run the
store keeps the end state a continuation starts from (the last full segment's: a raised strain
reruns a last segment that stopped short of its length, from the one before), its segments' time
series with their snapshots counted, its sim.nc's time series, its stage files whole, and the
checkpoint of a segment stopped midway (the segment resumes from it after an import). Each run's
entry records the commit, its parameters and the simulator's fingerprint; each file its
Snakemake record and its place in the order of modification times.
"""

from __future__ import annotations

import hashlib
import json
import re
import shutil
import subprocess
from pathlib import Path

import xarray as xr

from forcespace.errors import UserError
from forcespace.io import is_placeholder
from forcespace.store import layout, packing, records
from forcespace.store.fingerprint import simulator_fingerprint
from forcespace.store.reductions import counts_of, curves_of, start_state_of
from forcespace.store.segments import drawn_in_file, keep_snapshots, stored_segment, time_series

SEGMENT = re.compile(rf"sim/seg(\d+)/({layout.KEY})\.end\.nc")
#: two segment ends are the same strain to this (segment_ends rounds to 1e-12)
STRAIN_TOLERANCE = 1e-9


def commit_of(workdir) -> str:
    """The workflow's git commit ("unknown" outside a git checkout), "+dirty" if it has changes."""
    try:
        head = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=workdir, capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=workdir,
            capture_output=True,
            text=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head + ("+dirty" if dirty else "")


def _sha256(paths: list[Path]) -> str:
    digest = hashlib.sha256()
    for path in paths:
        with open(path, "rb") as handle:
            for block in iter(lambda: handle.read(1 << 20), b""):
                digest.update(block)
    return digest.hexdigest()


def continuation_start(ends: list[float]) -> int:
    """Index of the segment whose end state a continuation starts from, given the segments' end
    strains: the last one when it ran its full length (or is the only one), else the one before. `ends`
    (segment,) in strain units (dimensionless, gammadot0 t)."""
    n = len(ends)
    if n == 1 or abs(ends[-1] - n * ends[0]) < STRAIN_TOLERANCE:
        return n - 1
    return n - 2


def runs_of(results: Path) -> dict:
    """{key: {"segments": [end state paths relative to results/, in order], "ends": [end strains]}}. End
    strains dimensionless (gammadot0 t), from each segment's sim.nc (docs/contracts.md "sim.nc")."""
    found: dict = {}
    for path in sorted(results.glob("sim/seg*/*.end.nc")):
        match = SEGMENT.fullmatch(path.relative_to(results).as_posix())
        if match:
            found.setdefault(match.group(2), {})[int(match.group(1))] = path
    runs = {}
    for key, segments in found.items():
        if sorted(segments) != list(range(len(segments))):
            raise UserError(
                f"{results}/sim: run {key} has segments {sorted(segments)}, not 0..{len(segments) - 1}"
            )
        ends = []
        for k in range(len(segments)):
            with xr.open_dataset(results / f"sim/seg{k}/{key}.nc") as ds:
                ends.append(float(ds.attrs["segment_end_strain"]))
        runs[key] = {"ends": ends}
    return runs


#: the workflow's list of the runs whose tiling a figure draws, and the snapshot each draws
#: (rule figure_runs), written whether or not the figures are made yet
FIGURE_RUNS = "figure_runs.json"


def run_outcome(results: Path, key: str, run: dict) -> str:
    """A run's outcome so far, from its last segment's attributes (docs/contracts.md "sim.nc"):
    "jammed", "flowed" (its whole strain, not jammed) or "growing". `run` as runs_of gives it."""
    with xr.open_dataset(results / f"sim/seg{len(run['ends']) - 1}/{key}.nc") as ds:
        if int(ds.attrs["jammed"]):
            return "jammed"
        strain = float(json.loads(ds.attrs["parameters"])["strain"])
        done = float(ds.attrs["final_strain"]) >= strain - STRAIN_TOLERANCE and not int(ds.attrs["truncated"])
        return "flowed" if done else "growing"


def drawable(figure: dict, outcomes: dict[str, str]) -> list[str]:
    """The runs of `figure` (an entry of FIGURE_RUNS) it may still draw. A figure that picks its stress
    from the runs (`pick`: Fig. 8, the highest stress at which every run of `phis` flows) draws none
    of a stress where one jammed, nor one below the highest where all have flowed their whole strain;
    the others draw all their `runs`. `outcomes`: run key -> run_outcome (a run not yet started has
    none)."""
    if not figure.get("pick"):
        return list(figure["runs"])
    by_sigma: dict[str, list[str]] = {}
    for key in figure["runs"]:
        by_sigma.setdefault(key.split("_sigma", 1)[1], []).append(key)
    stresses = sorted(by_sigma, key=float)
    open_ = [s for s in stresses if not any(outcomes.get(k) == "jammed" for k in by_sigma[s])]
    flowed = [s for s in open_ if all(outcomes.get(k) == "flowed" for k in by_sigma[s])]
    floor = float(flowed[-1]) if flowed else -1.0
    return [k for s in open_ if float(s) >= floor for k in by_sigma[s]]


def figure_snapshots(results: Path, outcomes: dict[str, str], log=print) -> dict[tuple[str, str], list[int]]:
    """{(stage, run key): the snapshots a figure draws of the run's files of that stage (sim, tiles,
    coarse; indices into the joined run, negative from its end)} from `results`/FIGURE_RUNS, of the
    runs each figure may still draw (`drawable`; `outcomes` as it takes them); {} when the workflow
    has not written it: the store then keeps no figure's snapshot."""
    path = results / FIGURE_RUNS
    if not path.is_file():
        log(f"store-export: no {path}: the store keeps no figure's snapshot (Figs. 4 and 8)")
        return {}
    drawn: dict[tuple[str, str], set[int]] = {}
    for figure in json.loads(path.read_text()).values():
        for stage in figure["reads"]:
            for key in drawable(figure, outcomes):
                drawn.setdefault((stage, key), set()).add(int(figure["snapshot"]))
    return {run: sorted(ks) for run, ks in drawn.items()}


#: a run's per-snapshot files of which a figure's run keeps the drawn snapshots (kind figure)
FIGURE_FILES = re.compile(rf"(tiles/(seg\d+/)?|sim/){layout.KEY}\.nc")
#: a per-segment file's segment
SEGMENT_OF = re.compile(r"[^/]+/seg(\d+)/")


def figure_kept(path: Path, rel: str, drawn: list[int], runs: dict) -> list[int]:
    """The snapshots of the results file `rel` (a figure's run's sim.nc, tiles.nc or coarse_segment.nc, the
    run's or a segment's) that hold the run's `drawn` ones ([] for none): `drawn_in_file`, the run's last
    segment (from `runs`, runs_of) being where its negative indices fall."""
    segment = SEGMENT_OF.match(rel)
    last = segment is None or int(segment.group(1)) == len(runs[layout.run_key(rel)]["ends"]) - 1
    with xr.open_dataset(path) as ds:
        return drawn_in_file(ds, drawn, last)


#: an MD file the store keeps whatever reads it: a potential's LAMMPS inputs, a replica's state
#: diagram (the claims' and Fig. 10's input) and a bisection's boundary (its result, and what keeps
#: the bisection's directory, the md_bisect output, in place)
MD_KEPT = re.compile(r"md/[^/]+/(in\.lmp|pair\.table|seed\d+/state\.nc|seed\d+/rho[^/]+/boundary\.nc)")


def figure_md_inputs(results: Path, workdir: Path, prefix: str) -> set[str]:
    """The MD run files Fig. 10 draws its snapshots from (paths below `results`), from its Snakemake
    record: the run files it names, and in a bisection's directory the files its params name (all
    the directory's run files when they name none)."""
    kept = set()
    for path in results.glob("figures/*"):
        record = records.read_record(workdir, f"{prefix}/{path.relative_to(results).as_posix()}")
        entry = json.loads(record) if record else {}
        params = " ".join(map(str, entry.get("params", [])))
        for name in entry.get("input", []):
            if not name.startswith(f"{prefix}/md/"):
                continue
            rel = name[len(prefix) + 1 :]
            if (results / rel).is_dir():
                runs = sorted((results / rel).glob("T*.nc"))
                named = [p for p in runs if p.name in params]
                kept.update(p.relative_to(results).as_posix() for p in named or runs)
            else:
                kept.add(rel)
    return kept


#: a seed replica's MD run file (a grid run, a slow-anneal run, a bisection's directory): what its
#: state.nc is made from, frame by frame
MD_REPLICA_RUN = re.compile(r"(md/[^/]+/seed\d+)/(?!state\.nc$).+")


def md_replicas_done(results: Path) -> set[str]:
    """The seed replicas (md/<potential>/seed<k>, below `results`) whose state.nc is made."""
    return {p.parent.relative_to(results).as_posix() for p in results.glob("md/*/seed*/state.nc")}


def md_kind(rel: str, figure_md: set[str], replicas_done: set[str]) -> str:
    """What an MD file becomes in the store: whole where the claims, Fig. 10 or a rerun of the MD's
    analysis inputs read it (MD_KEPT, `figure_md_inputs`), a placeholder for every other run file
    (the state diagram holds their labels; each is 0.2-1.2 MB, some 370 MB at the paper's size),
    not kept for the LAMMPS logs and in-flight files. A replica's runs before its state.nc is made
    are "left_out", not kept at all: the state diagram reads their frames, which a placeholder lacks, so an
    import runs them again rather than holding runs no state.nc can be made from."""
    replica = MD_REPLICA_RUN.fullmatch(rel)
    if replica and replica.group(1) not in replicas_done:
        return "left_out"
    if MD_KEPT.fullmatch(rel) or rel in figure_md:
        return "whole"
    return "dropped" if rel.endswith(".nc") and not rel.rsplit("/", 1)[-1].startswith(".") else "skipped"


def step_up_starts(results: Path) -> set[str]:
    """The end states (paths below `results`) a step-up start reads: every run's segment-0 end state.
    A run of the next stresses starts from the highest lower stress of its phi that flowed in its
    first segment (simulate.initial_file.step_up_source: each lower one's attributes read, the
    chosen one whole), and a continuation of it reads that start again. A run still pending at the
    export reads them when it starts, so the store keeps them all whole, not only those read so far
    (31 kB each at N = 2000). A placeholder (an imported study's dropped file) has nothing to keep."""
    starts = set()
    for path in sorted(results.glob("sim/seg0/*.end.nc")):
        if not is_placeholder(path):
            starts.add(path.relative_to(results).as_posix())
    return starts


def series_from(end: xr.Dataset, results: Path, rel: str) -> tuple[list[str], list[str]] | None:
    """(the segment files, the time series) of an end state whose time series are its run's
    segments' end to end, value for value (the end state of segment k is the run's checkpoint: every
    sample from strain 0), which the store then keeps once, in the segments; None when they differ
    or a segment is missing. `end` is an end state's dataset (the time series on `sample`,
    docs/contracts.md "sim.nc"); the kinds as docs/contracts.md "store" lists them."""
    import numpy as np

    match = SEGMENT.fullmatch(rel)
    names = [name for name, var in end.data_vars.items() if var.dims == ("sample",)]
    if match is None or not names:
        return None
    segments = [f"sim/seg{k}/{match.group(2)}.nc" for k in range(int(match.group(1)) + 1)]
    if not all((results / segment).is_file() for segment in segments):
        return None
    parts = [packing.read_raw(results / segment) for segment in segments]
    for name in names:
        if not all(name in seg and _attrs(seg[name]) == _attrs(end[name]) for seg in parts):
            return None
        joined = np.concatenate([seg[name].values for seg in parts])
        if joined.dtype != end[name].dtype or not np.array_equal(joined, end[name].values, equal_nan=True):
            return None
    return segments, names


def _attrs(var) -> str:
    return json.dumps({k: packing._jsonable(v) for k, v in var.attrs.items()}, sort_keys=True)


#: the stages whose outputs the import makes again from the stored files, by running the command
#: each output records (deterministic, and cheap next to the segments' analysis), with the kind of
#: stored file all their inputs must be: a run's potential-run from its segments' counts, its
#: sim.nc (the time series, again) from its segments
REBUILT_STAGES = {"potential-run": "counts", "join-segments": "segment"}


def rebuilt_command(path: Path, results: Path, prefix: str) -> list[str] | None:
    """The `python -m forcespace` arguments that made the results file `path`, when the import can
    run them again from the store: a REBUILT_STAGES command whose inputs are all segments' counts
    of this results directory (kind counts, stored whole or reduced). Paths stay relative to the
    workflow directory, as recorded."""
    if path.suffix != ".nc":
        return None
    with xr.open_dataset(path) as ds:
        command = ds.attrs.get("command")
    if not command:
        return None
    argv = json.loads(command)[3:]  # python -m forcespace STAGE ...
    if not argv or argv[0] not in REBUILT_STAGES:
        return None
    options = [k for k, a in enumerate(argv) if a.startswith("--")]
    inputs = argv[1 : options[0] if options else len(argv)]
    for name in inputs or [None]:
        rel = name[len(prefix) + 1 :] if name and name.startswith(f"{prefix}/") else None
        if rel is None or layout.kind_of(rel) != REBUILT_STAGES[argv[0]] or not (results / rel).is_file():
            return None
    return argv


def export_study(results, store, workdir=None, log=print) -> dict:
    """Write the store of `results` at `store` (replacing its files); returns the index. The index and the
    layout: docs/contracts.md "store"."""
    results, store = Path(results), Path(store)
    workdir = Path(workdir) if workdir is not None else results.parent
    if not results.is_dir():
        raise UserError(f"--results {results}: no such directory")
    prefix = results.resolve().relative_to(workdir.resolve()).as_posix()
    for sub in (layout.FILES, layout.RECORDS):
        shutil.rmtree(store / sub, ignore_errors=True)
    commit = commit_of(workdir)
    runs = runs_of(results)
    start_states = {f"sim/seg{continuation_start(r['ends'])}/{key}.end.nc" for key, r in runs.items()}
    step_ups = step_up_starts(results) - start_states  # read as a start only (kind start_state)
    outcomes = {key: run_outcome(results, key, run) for key, run in runs.items()}
    figure_runs = figure_snapshots(results, outcomes, log)
    figure_md = figure_md_inputs(results, workdir, prefix)
    replicas_done = md_replicas_done(results)
    left_out, paused = set(), {}
    files, commands = {}, {}
    paths = sorted(p for p in results.rglob("*") if p.is_file())
    order = sorted(paths, key=lambda p: p.stat().st_mtime_ns)
    rank = {p: k for k, p in enumerate(order)}
    for path in paths:
        rel = path.relative_to(results).as_posix()
        kind = layout.kind_of(rel)
        if kind == "whole" and rel.startswith("md/"):
            kind = md_kind(rel, figure_md, replicas_done)
        if kind == "left_out":
            left_out.add(MD_REPLICA_RUN.fullmatch(rel).group(1))
            continue
        if kind == "skipped":
            continue
        if kind == "end_state" and rel in step_ups:
            kind = "start_state"
        elif kind == "end_state" and rel not in start_states:
            kind = "dropped"
        stage = layout.joined_from(rel)
        if stage and (results / stage / "seg0" / f"{layout.run_key(rel)}.nc").is_file():
            kind = "joined"  # the import joins the stored per-segment reductions again
        drawn = figure_runs.get((rel.split("/", 1)[0], layout.run_key(rel)))
        kept = figure_kept(path, rel, drawn, runs) if drawn and FIGURE_FILES.fullmatch(rel) else []
        rebuildable = kind in ("whole", "joined") or (kind == "series" and not kept)
        command = rebuilt_command(path, results, prefix) if rebuildable else None
        if command is not None:
            kind = "rebuilt"  # the import runs its command again on the stored counts
        if kind in ("dropped", "series") and kept:
            kind = "figure"  # a figure's run: its tiling and sim.nc at the snapshots drawn
        if kind == "counts" and drawn and figure_kept(path, rel, drawn, runs):
            kind = "whole"  # Fig. 8 draws the coarse-grained points of the segment's snapshot
        target = store / layout.FILES / rel
        entry = {"kind": kind, "order": rank[path]}
        if kind == "figure" or (kind == "whole" and drawn and rel.startswith("coarse/seg")):
            entry["drawn"] = True  # kept for a figure's snapshot (store_size counts it apart)
        if kind == "rebuilt":
            # each command once in the index, named by the first of its outputs
            entry["command"] = commands.setdefault(tuple(command), rel)
        elif kind == "joined":
            pass
        elif kind != "dropped" and path.suffix == ".nc":  # netCDF: packed (forcespace.store.packing)
            ds = packing.read_raw(path)
            if kind == "checkpoint":  # a segment stopped midway, at this strain
                paused[layout.run_key(rel)] = float(ds.attrs["ckpt_strain"])
            pack = {
                "segment": stored_segment,
                "series": time_series,
                "figure": lambda ds, kept=kept: keep_snapshots(ds, kept),
                "curves": curves_of,
                "counts": counts_of,
                "start_state": start_state_of,
            }.get(kind, lambda ds: ds)
            series = series_from(ds, results, rel) if kind == "end_state" else None
            if series is not None:  # the segment's file holds the same time series (store-3)
                ds = ds.drop_vars(series[1])
                entry["series_from"] = series[0]
            packing.pack(pack(ds), target)
            stored = packing.packed_files(target)
            entry["packed"] = True
        elif kind != "dropped":
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(path, target)
            stored = [target]
        if kind not in ("dropped", "joined", "rebuilt"):
            entry.update(bytes=sum(p.stat().st_size for p in stored), sha256=_sha256(stored))
        record = records.read_record(workdir, f"{prefix}/{rel}")
        if record is not None:
            (store / layout.RECORDS / f"{rel}.json").parent.mkdir(parents=True, exist_ok=True)
            (store / layout.RECORDS / f"{rel}.json").write_bytes(record)
            entry["record"] = True
        files[rel] = entry
    index_runs = {}
    for key, run in runs.items():
        start = continuation_start(run["ends"])
        with xr.open_dataset(results / f"sim/seg{start}/{key}.end.nc") as ds:
            parameters = json.loads(ds.attrs["ckpt_params"])
            start_strain = float(ds.attrs["ckpt_strain"])
        # the last segment's own file: a finished run's last end state starts nothing, so an
        # imported study holds it as a placeholder
        with xr.open_dataset(results / f"sim/seg{len(run['ends']) - 1}/{key}.nc") as ds:
            final = {k: ds.attrs[k] for k in ("final_strain", "stop_reason", "jammed", "truncated")}
        index_runs[key] = {
            "commit": commit,
            "parameters": parameters,
            "fingerprint": simulator_fingerprint(parameters),
            "segment_ends": run["ends"],
            "continues_from": f"sim/seg{start}/{key}.end.nc",
            "continues_from_strain": start_strain,
            "final_strain": float(final["final_strain"]),
            "stop_reason": str(final["stop_reason"]),
            "jammed": int(final["jammed"]),
            "truncated": int(final["truncated"]),
        }
    index = {
        "format": layout.STORE_VERSION,
        "commit": commit,
        "results": prefix,
        "runs": index_runs,
        "files": files,
        "commands": {name: list(argv) for argv, name in commands.items()},
    }
    layout.write_index(store, index)
    size = layout.store_size(store)
    log(
        f"store-export: {len(index_runs)} runs, {len(files)} files "
        f"({sum(e['kind'] == 'dropped' for e in files.values())} dropped, "
        f"{sum(e['kind'] == 'joined' for e in files.values())} joined on import) -> {store}, "
        f"{size['total'] / 1e6:.2f} MB"
    )
    if paused:
        where = ", ".join(f"{key} at strain {strain:.4f}" for key, strain in sorted(paused.items()))
        log(f"store-export: kept the checkpoints of the segments stopped midway (each resumes from it "
            f"after an import): {where}")  # fmt: skip
    if left_out:
        log("store-export: left out the MD runs of the seed replicas without a state.nc yet (an import "
            f"runs them again): {', '.join(sorted(left_out))}")  # fmt: skip
    return index
