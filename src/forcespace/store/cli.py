"""The store's commands: store-export, store-import and store-size (docs/design.md "The study store")."""

from __future__ import annotations

import json
import sys

#: the store's size budget (docs/contracts.md "store"): per run at N = 2000, and the paper-size study
RUN_BUDGET_BYTES = 1_000_000
STUDY_BUDGET_BYTES = 100_000_000


def add_export_arguments(parser) -> None:
    parser.add_argument("--results", default="results", help="the study's results directory")
    parser.add_argument("--store", required=True, help="the store directory (its files are replaced)")
    parser.add_argument(
        "--workdir", default=None, help="the workflow directory (default: the parent of --results)"
    )


def run_export(args) -> int:
    """Export a study's results into a store (store-3): compact, versioned, with relative paths only,
    for git. Per run: the end state a continuation starts from, the time series, the stage files;
    each run's entry records the commit, its parameters and the simulator's fingerprint."""
    from forcespace.store.export import export_study

    export_study(args.results, args.store, args.workdir, log=lambda msg: print(msg, file=sys.stderr))
    return 0


def add_import_arguments(parser) -> None:
    parser.add_argument("--store", required=True, help="the store directory")
    parser.add_argument("--results", default="results", help="the results directory to write")
    parser.add_argument(
        "--workdir", default=None, help="the workflow directory (default: the parent of --results)"
    )
    parser.add_argument("--force", action="store_true", help="overwrite results files that exist")


def run_import(args) -> int:
    """Import a store into a workflow's results, as Snakemake sees a finished study: a dry run then
    schedules nothing the store holds. Refuses a store whose runs this simulator would not reproduce
    (the error names each run and the stored and current fingerprints). To continue the study, raise
    simulate.strain and run snakemake."""
    from forcespace.store.importing import import_study

    import_study(
        args.store, args.results, args.workdir, args.force, log=lambda msg: print(msg, file=sys.stderr)
    )
    return 0


def add_size_arguments(parser) -> None:
    parser.add_argument("--store", required=True, help="the store directory")
    parser.add_argument("--json", action="store_true", help="print the sizes as JSON")


def run_size(args) -> int:
    """The store's size: in total, per run and for the study-level files, against its budget
    (1 MB a run at N = 2000, 100 MB the paper-size study). Exit code 1 when over budget."""
    from forcespace.store.layout import read_index, store_size

    size = store_size(args.store)
    # the budget is a run's at N = 2000, the paper's largest; a smaller run is held to it too
    over = [key for key, b in size["per_run"].items() if b > RUN_BUDGET_BYTES]
    if args.json:
        print(json.dumps(size, indent=1, sort_keys=True))
    else:
        runs = read_index(args.store)["runs"]
        for key, b in sorted(size["per_run"].items()):
            n = runs[key]["parameters"].get("n", "?")
            print(f"{key} (N = {n}): {b / 1e6:.3f} MB (budget {RUN_BUDGET_BYTES / 1e6:g} MB)")
        for kind, b in sorted(size["per_kind"].items()):
            print(f"runs' {kind} files: {b / 1e6:.3f} MB")
        print(f"figures' snapshots (Figs. 4 and 8, apart from their runs): {size['figures'] / 1e6:.3f} MB")
        print(f"study-level files: {size['study'] / 1e6:.3f} MB; records {size['records'] / 1e6:.3f} MB")
        print(f"total: {size['total'] / 1e6:.3f} MB (budget {STUDY_BUDGET_BYTES / 1e6:g} MB)")
    # and the whole store against the paper-size study's budget (runs, MD and study-level files)
    over += ["the study"] if size["total"] > STUDY_BUDGET_BYTES else []
    if over:
        print(f"store-size: over budget: {', '.join(over)}", file=sys.stderr)
        return 1
    return 0


COMMANDS = {
    "store-export": (add_export_arguments, run_export),
    "store-import": (add_import_arguments, run_import),
    "store-size": (add_size_arguments, run_size),
}
