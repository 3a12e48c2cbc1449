"""The study store's bytes per kind, per snapshot and per run, and the paper-size study against the
budget (benchmarks/README.md "Study store"; docs/design.md "The study store").

From a results directory of segment-0 runs analysed in the segment layout and its store-2 export:
each stored kind of each run split into a part per file and a part per snapshot (the file packed
with its first snapshot and with all of them: per snapshot = the difference over the snapshots
between), the time series per unit strain, then a run of the paper's protocol (sweeps/paper.yaml:
strain 11, transient 1, a snapshot every 0.1, segments of 2) and the whole study.

    python benchmarks/store_budget.py --results RESULTS --store STORE
"""

from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

import numpy as np
import xarray as xr

from forcespace.store import layout, packing
from forcespace.store.reductions import counts_of, curves_of, start_state_of
from forcespace.store.segments import stored_segment

#: the paper's protocol (sweeps/paper.yaml) and the study (3 seeds x 40 runs at N = 2000)
STRAIN, TRANSIENT, SNAPSHOT, SEGMENT = 11.0, 1.0, 0.1, 2.0
RUNS_2000, SIGMAS = 3 * 40, 8


def packed_bytes(ds: xr.Dataset) -> int:
    with tempfile.TemporaryDirectory() as tmp:
        target = Path(tmp) / "x.nc"
        packing.pack(ds, target)
        return sum(p.stat().st_size for p in packing.packed_files(target))


def split(ds: xr.Dataset) -> tuple[float, float]:
    """(bytes per file, bytes per snapshot) of a reduced per-snapshot file."""
    n = ds.sizes["snapshot"]
    whole, one = packed_bytes(ds), packed_bytes(ds.isel(snapshot=slice(0, 1)))
    per = (whole - one) / (n - 1)
    return one - per, per


def paths(key: str) -> dict:
    """The stored files of a run's segment 0, by kind."""
    return {
        "curves": f"clusters/seg0/{key}.nc",
        "counts": f"coarse/seg0/{key}.nc",
        "segment": f"sim/seg0/{key}.nc",
        "end_state": f"sim/seg0/{key}.end.nc",
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", required=True)
    parser.add_argument("--store", required=True)
    args = parser.parse_args(argv)
    results, index = Path(args.results), layout.read_index(args.store)
    rows = {"curves": [], "counts": [], "series": [], "end_state": [], "start_state": []}
    for key in sorted(index["runs"]):
        c = curves_of(packing.read_raw(results / f"clusters/seg0/{key}.nc"))
        rows["curves"].append(split(c))
        rows["counts"].append(split(counts_of(packing.read_raw(results / f"coarse/seg0/{key}.nc"))))
        seg = packing.read_raw(results / f"sim/seg0/{key}.nc")
        strain = float(seg.attrs["segment_end_strain"]) - float(seg.attrs.get("segment_start_strain", 0.0))
        rows["series"].append((0.0, packed_bytes(stored_segment(seg)) / strain))
        rows["end_state"].append((index["files"][f"sim/seg0/{key}.end.nc"]["bytes"], 0.0))
        end = packing.read_raw(results / f"sim/seg0/{key}.end.nc")
        rows["start_state"].append((packed_bytes(start_state_of(end)), 0.0))
        stored = {k: index["files"][rel]["bytes"] for k, rel in paths(key).items()}
        print(f"{key}: {c.sizes['snapshot']} snapshots; stored bytes {stored}")
    mean = {k: np.mean(v, axis=0) for k, v in rows.items()}
    snapshots = round((STRAIN - TRANSIENT) / SNAPSHOT) + 1
    segments = math.ceil(STRAIN / SEGMENT - 1e-9)
    # end states: the continuation's start and, for all but a phi's highest stress, the step-up start
    step_ups = (SIGMAS - 1) / SIGMAS
    print("kind: per file, per snapshot (per unit strain for the time series), bytes (mean over runs)")
    for k, (fixed, per) in mean.items():
        print(f"  {k}: {fixed:.0f}, {per:.0f}")
    run = {
        "curves": segments * mean["curves"][0] + snapshots * mean["curves"][1],
        "counts": segments * mean["counts"][0] + snapshots * mean["counts"][1],
        "segment time series": STRAIN * mean["series"][1],
        "end state (the continuation's start)": mean["end_state"][0],
        f"step-up start ({step_ups:g} a run)": step_ups * mean["start_state"][0],
    }
    total = sum(run.values())
    reductions = run["curves"] + run["counts"]
    print(f"a run of the paper's protocol ({snapshots} snapshots, {segments} segments):")
    for k, b in run.items():
        print(f"  {k}: {b / 1e6:.3f} MB")
    print(f"  the run: {total / 1e6:.3f} MB (its reductions {reductions / 1e6:.3f} MB; budget 1 MB)")
    print(
        f"{RUNS_2000} runs at N = 2000: {RUNS_2000 * total / 1e6:.1f} MB (budget 100 MB with N = 500 and MD)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
