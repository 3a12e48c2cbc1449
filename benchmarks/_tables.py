"""The benchmarks' tables: a CSV file in benchmarks/out/ and the same rows printed as markdown."""

from __future__ import annotations

import csv
import os
import platform
from pathlib import Path


def machine_line(what: str = "one thread") -> str:
    """The CPU model, cores and load average, for the line above a table."""
    model = ""
    try:
        with open("/proc/cpuinfo") as f:
            model = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    load = os.getloadavg()
    return (
        f"machine: {model or platform.processor()}, {os.cpu_count()} cores; load average "
        f"{load[0]:.2f} {load[1]:.2f} {load[2]:.2f}; {what}"
    )


def write_table(path: Path, rows: list[dict], title: str, cell=str, preface: str = "") -> None:
    """Rows (dicts with the same keys) to the CSV file `path` and to stdout as a markdown table
    under `### title` (and `preface`, e.g. the machine line); `cell` formats each value."""
    path.parent.mkdir(parents=True, exist_ok=True)
    keys = list(rows[0])
    with open(path, "w", newline="") as handle:
        w = csv.DictWriter(handle, keys)
        w.writeheader()
        w.writerows(rows)
    print(f"\n### {title}\n" + (f"\n{preface}\n" if preface else ""))
    print("| " + " | ".join(keys) + " |")
    print("|" + "---|" * len(keys))
    for r in rows:
        print("| " + " | ".join(cell(r[k]) for k in keys) + " |")
