"""Rule `join_segments`: a run's sim.nc from its strain segments (forcespace join-segments), and its
cost, the sum of the segments' benchmark files (CPU and wall seconds add, memory is the largest)."""

import csv
import os

from _common import logged, run_stage

with logged(snakemake):
    run_stage(["join-segments", *snakemake.input.segments, "--out", snakemake.output.sim])
    rows = []
    for path in snakemake.params.costs:
        if os.path.exists(path):  # each segment's job wrote it as it finished
            with open(path) as handle:
                rows.append(next(csv.DictReader(handle, delimiter="\t")))
        else:
            print(f"no benchmark file {path}: the run's cost leaves that segment out", flush=True)
    adds = ("s", "io_in", "io_out", "cpu_time")
    total = {}
    for key in rows[0] if rows else ["s", "cpu_time"]:
        values = [row[key] for row in rows]
        if key == "h:m:s":
            seconds = sum(float(row["s"]) for row in rows)
            total[key] = f"{int(seconds // 3600)}:{int(seconds % 3600 // 60):02d}:{seconds % 60:06.4f}"
            continue
        try:
            numbers = [float(v) for v in values]
        except ValueError:
            total[key] = "NA"
            continue
        total[key] = (sum(numbers) if key in adds else max(numbers)) if numbers else "NA"
    if isinstance(total.get("mean_load"), float) and total["s"]:  # CPU over wall time, in %
        total["mean_load"] = 100 * total["cpu_time"] / total["s"]
    with open(snakemake.output.cost, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(total), delimiter="\t")
        writer.writeheader()
        writer.writerow(total)
    print(f"cost of {len(rows)} segments: {total.get('cpu_time')} CPU s, {total.get('s')} s", flush=True)
