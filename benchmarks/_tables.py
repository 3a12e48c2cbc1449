"""The benchmarks' tables: a CSV file in benchmarks/out/ and the same rows printed as markdown."""

from __future__ import annotations

import csv
from pathlib import Path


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
